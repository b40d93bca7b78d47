// Runs the canonical arithmetic of the filter, so strict FP for the whole file.
#include "evade/runtime/strict_fp.hpp"
EVADE_STRICT_FP_FILE

#include "controllers/filter_controller.hpp"

#include <cstdio>
#include <stdexcept>

#include "evade/codegen/safety_filter_params.hpp"
#include "eval/fault_injection.hpp"

namespace evade {

void SafetyFilterUsage::add(const SafetyFilterOutput& out) {
  ++cycles;
  if (out.acted) ++acted;
  active_constraints += out.active_constraints;
  for (int b = 0; b < kNumSafetyFilterFlags; ++b)
    if (out.flags & (1u << b)) ++flag[b];
}

nlohmann::json SafetyFilterUsage::to_json() const {
  const long long n = cycles.load();
  auto pct = [n](long long c) {
    return n > 0 ? 100.0 * static_cast<double>(c) / static_cast<double>(n) : 0.0;
  };
  nlohmann::json j;
  j["cycles"] = n;
  j["acted"] = {{"cycles", acted.load()}, {"percent", pct(acted.load())}};
  j["mean_active_constraints"] =
      n > 0 ? static_cast<double>(active_constraints.load()) / static_cast<double>(n) : 0.0;
  j["flags"] = nlohmann::json::object();
  for (int b = 0; b < kNumSafetyFilterFlags; ++b)
    if (flag[b].load() > 0)
      j["flags"][safety_filter_flag_name(b)] = {{"cycles", flag[b].load()},
                                                {"percent", pct(flag[b].load())}};
  return j;
}

std::string SafetyFilterUsage::format() const {
  const long long n = cycles.load();
  auto pct = [n](long long c) {
    return n > 0 ? 100.0 * static_cast<double>(c) / static_cast<double>(n) : 0.0;
  };
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "  Safety filter: acted on %.2f %% of %lld cycles (rows on %.2f %%, infeasible "
                "%.2f %%, stop %.2f %%)\n",
                pct(acted.load()), n, pct(flag[6].load()), pct(flag[8].load()),
                pct(flag[9].load()));
  return buf;
}

FilterController::FilterController(std::unique_ptr<Controller> primary,
                                   const SafetyFilterConfig& config,
                                   std::shared_ptr<SafetyFilterUsage> usage)
    : primary_(std::move(primary)), config_(config), usage_(std::move(usage)) {
  safety_filter_reset(&state_, config_);
}

void FilterController::reset() {
  primary_->reset();
  safety_filter_reset(&state_, config_);
}

bool FilterController::attach_faults(FaultInjector* faults) {
  // A supervising primary applies the command faults itself; otherwise they enter here,
  // between the primary and the filter.
  faults_ = primary_->attach_faults(faults) ? nullptr : faults;
  return true;
}

void FilterController::step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) {
  double primary[ur5e::kNumJoints];
  primary_->step(in, primary);
  if (faults_) faults_->corrupt_command(primary);
  float nominal[ur5e::kNumJoints];
  for (int j = 0; j < ur5e::kNumJoints; ++j) nominal[j] = static_cast<float>(primary[j]);
  SafetyFilterInputs fi;
  fi.raw = in;
  fi.qdot_nominal = nominal;
  last_ = safety_filter_step(config_, &state_, fi);
  for (int j = 0; j < ur5e::kNumJoints; ++j) qdot_cmd[j] = last_.qdot[j];
  if (usage_) usage_->add(last_);
}

bool parse_filter_spec(const std::string& spec, FilterSpec* out) {
  std::string rest, prefix, kind;
  if (spec.rfind("policy+filter:", 0) == 0) {
    prefix = "policy:";
    kind = "policy+filter";
    rest = spec.substr(14);
  } else if (spec.rfind("filter:", 0) == 0) {
    kind = "filter";
    rest = spec.substr(7);
  } else {
    return false;
  }
  FilterSpec s;
  const size_t comma = rest.rfind(',');
  const auto ends_with_json = [](const std::string& t) {
    return t.size() >= 5 && t.compare(t.size() - 5, 5, ".json") == 0;
  };
  if (comma != std::string::npos && ends_with_json(rest.substr(comma + 1))) {
    s.params_file = rest.substr(comma + 1);
    rest = rest.substr(0, comma);
  }
  if (rest.empty())
    throw std::invalid_argument("controller '" + kind + "' needs " +
                                (prefix.empty() ? "KIND[:ARG]" : "MODEL.safetensors") +
                                "[,PARAMS.json], got '" + spec + "'");
  s.primary = prefix + rest;
  *out = s;
  return true;
}

ControllerFactory make_filter_factory(const FilterSpec& spec,
                                      std::shared_ptr<SafetyFilterUsage> usage) {
  const ControllerFactory primary = make_controller_factory(spec.primary);
  const SafetyFilterConfig config = spec.params_file.empty()
                                        ? SafetyFilterConfig{}
                                        : load_safety_filter_param_file(spec.params_file);
  return [primary, config, usage] {
    return std::make_unique<FilterController>(primary(), config, usage);
  };
}

}  // namespace evade
