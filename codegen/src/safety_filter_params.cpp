#include "evade/codegen/safety_filter_params.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "evade/codegen/ranged_param.hpp"

namespace evade {

const SafetyFilterParamInfo kSafetyFilterParamInfo[kSafetyFilterNumParams] = {
    {"activation_distance", 0.0, 1.0, "m", &SafetyFilterConfig::activation_distance, nullptr},
    {"margin", 0.0, 0.2, "m", &SafetyFilterConfig::margin, nullptr},
    {"lag", 0.0, 0.05, "s", &SafetyFilterConfig::lag, nullptr},
    {"horizon_step", 0.005, 0.05, "s", &SafetyFilterConfig::horizon_step, nullptr},
    {"horizons", 1, kSafetyFilterMaxHorizons, "predictions", nullptr,
     &SafetyFilterConfig::horizons},
    {"escape", 0.0, 1.0, "(share of the full escape acceleration)", &SafetyFilterConfig::escape,
     nullptr},
    {"predictor", 0, 1, "(0 constant velocity, 1 constant turn rate)", nullptr,
     &SafetyFilterConfig::predictor},
    {"fit_window", kSafetyFilterMinFitWindow, kVelocityWindow, "samples", nullptr,
     &SafetyFilterConfig::fit_window},
    {"max_turn_rate", 0.0, 200.0, "rad/s", &SafetyFilterConfig::max_turn_rate, nullptr},
    {"max_obstacle_speed", 0.1, 100.0, "m/s", &SafetyFilterConfig::max_obstacle_speed, nullptr},
    {"max_dual", 1e-3, 1e6, "(rad/s)/(m/rad)", &SafetyFilterConfig::max_dual, nullptr},
    {"sweeps", 1, kSafetyFilterMaxSweeps, "sweeps", nullptr, &SafetyFilterConfig::sweeps},
    {"recovery_cycles", 0, 100, "cycles", nullptr, &SafetyFilterConfig::recovery_cycles},
    {"planner", 0, 1, "(0 projection, 1 crossing planner)", nullptr, &SafetyFilterConfig::planner},
    {"plan_horizon", 1, kPlannerMaxHorizon, "cycles", nullptr, &SafetyFilterConfig::plan_horizon},
    {"plan_margin", 0.0, 0.2, "m", &SafetyFilterConfig::plan_margin, nullptr},
    {"plan_margin_growth", 0.0, 1.0, "m/s", &SafetyFilterConfig::plan_margin_growth, nullptr},
    {"plan_warmup", 0, kHarmonicHistory, "samples", nullptr, &SafetyFilterConfig::plan_warmup,
     true},
    {"forecast_window", kHarmonicMinWindow, kHarmonicMaxWindow, "samples", nullptr,
     &SafetyFilterConfig::forecast_window},
    {"forecast_rate_step", 0.01, 5.0, "rad/s", &SafetyFilterConfig::forecast_rate_step, nullptr},
    {"forecast_refine", 0, kHarmonicMaxRefine, "steps", nullptr,
     &SafetyFilterConfig::forecast_refine},
    {"forecast_grid_every", 1, 100, "arrivals", nullptr, &SafetyFilterConfig::forecast_grid_every,
     true},
    {"forecast_fold", 0.0, 1.0, "m", &SafetyFilterConfig::forecast_fold, nullptr, true},
    {"forecast_centre_weight", 0.0, 100.0, "samples", &SafetyFilterConfig::forecast_centre_weight,
     nullptr, true},
    {"forecast_axial_ratio", 0.0, 1.0, "(axial rate / rate)",
     &SafetyFilterConfig::forecast_axial_ratio, nullptr, true},
    {"forecast_min_backtest", 1, kHarmonicBacktest, "arrivals", nullptr,
     &SafetyFilterConfig::forecast_min_backtest, true},
    {"forecast_line_span", 0.0, 0.5, "s", &SafetyFilterConfig::forecast_line_span, nullptr, true},
};

SafetyFilterConfig safety_filter_params_from_json(const nlohmann::json& params,
                                                  const std::string& where) {
  const std::string prefix = where + ": ";
  if (!params.is_object())
    throw std::invalid_argument(prefix + "\"params\" must be an object, got " + params.dump());
  for (auto it = params.begin(); it != params.end(); ++it) {
    bool known = false;
    for (const SafetyFilterParamInfo& info : kSafetyFilterParamInfo)
      known = known || it.key() == info.name;
    if (!known) {
      std::string names;
      for (const SafetyFilterParamInfo& info : kSafetyFilterParamInfo)
        names += (names.empty() ? "" : ", ") + std::string(info.name);
      throw std::invalid_argument(prefix + "unknown key params." + it.key() + " (known: " + names +
                                  ")");
    }
  }
  SafetyFilterConfig c;
  for (int i = 0; i < kSafetyFilterNumParams; ++i) {
    const SafetyFilterParamInfo& info = kSafetyFilterParamInfo[i];
    if (info.optional && !params.contains(info.name)) continue;  // the config's default
    const double x =
        read_ranged_param(params, info.name, info.lower, info.upper, info.unit, prefix);
    if (info.integer && x != std::floor(x))
      throw std::invalid_argument(prefix + "params." + info.name + " = " + param_number_text(x) +
                                  " must be an integer");
    if (info.integer) {
      c.*info.integer = static_cast<int>(x);
    } else {
      c.*info.real = static_cast<float>(x);
    }
  }
  return c;
}

SafetyFilterConfig load_safety_filter_param_file(const std::string& path) {
  const std::string where = "safety filter params '" + path + "'";
  std::ifstream f(path);
  if (!f) throw std::invalid_argument(where + ": cannot open the file");
  std::stringstream text;
  text << f.rdbuf();
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {  // parse errors, number overflow
    throw std::invalid_argument(where + ": not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object())
    throw std::invalid_argument(where + ": the top level must be a JSON object");
  if (!doc.contains("params")) throw std::invalid_argument(where + ": missing key params");
  return safety_filter_params_from_json(doc.at("params"), where);
}

nlohmann::json safety_filter_params_to_json(const SafetyFilterConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  for (int i = 0; i < kSafetyFilterNumParams; ++i) {
    const SafetyFilterParamInfo& info = kSafetyFilterParamInfo[i];
    if (info.integer) {
      j[info.name] = c.*info.integer;
    } else {
      j[info.name] = static_cast<double>(c.*info.real);
    }
  }
  return j;
}

}  // namespace evade
