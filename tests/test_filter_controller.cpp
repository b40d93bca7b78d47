// The safety filter in the evaluator: controller specs, parameter files and their errors, and
// `evade eval` exiting 2 with file and key named for a bad parameter file.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>

#include "controllers/filter_controller.hpp"
#include "evade/codegen/safety_filter_params.hpp"
#include "evade_cli_test_util.hpp"

namespace evade {
namespace {

const char* kGoodParams = R"({"params": {"activation_distance": 0.1, "margin": 0.02,
  "lag": 0.005, "horizon_step": 0.01, "horizons": 3, "escape": 0.25, "predictor": 1,
  "fit_window": 6, "max_turn_rate": 40, "max_obstacle_speed": 10, "max_dual": 100,
  "sweeps": 20, "recovery_cycles": 3, "planner": 1, "plan_horizon": 20, "plan_margin": 0.03,
  "plan_margin_growth": 0.1, "forecast_window": 30, "forecast_rate_step": 0.5,
  "forecast_refine": 8}})";

class ScratchFile {
 public:
  explicit ScratchFile(const std::string& text) {
    const char* env = std::getenv("TEST_TMPDIR");
    std::string pattern =
        (env ? std::string(env) : std::filesystem::temp_directory_path().string()) +
        "/evade_filter_XXXXXX";
    dir_ = ::mkdtemp(pattern.data());
    path_ = dir_ + "/params.json";
    std::ofstream(path_) << text;
  }
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  std::string dir_, path_;
};

// The message of the std::invalid_argument that loading `text` throws ("" if none).
std::string load_error(const std::string& text) {
  ScratchFile f(text);
  try {
    load_safety_filter_param_file(f.path());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// kGoodParams with params[key] = value for each change, as JSON text.
std::string good_params_with(
    std::initializer_list<std::pair<const char*, nlohmann::json>> changes) {
  nlohmann::json j = nlohmann::json::parse(kGoodParams);
  for (const auto& [key, value] : changes) j["params"][key] = value;
  return j.dump();
}

// The configuration loaded from good_params_with(changes).
SafetyFilterConfig load_good_params_with(
    std::initializer_list<std::pair<const char*, nlohmann::json>> changes) {
  ScratchFile f(good_params_with(changes));
  return load_safety_filter_param_file(f.path());
}

TEST(FilterController, ParsesTheControllerSpecs) {
  FilterSpec s;
  EXPECT_FALSE(parse_filter_spec("policy:m.safetensors", &s));
  EXPECT_FALSE(parse_filter_spec("policy+apf:m.safetensors,p.json", &s));
  ASSERT_TRUE(parse_filter_spec("filter:scripted", &s));
  EXPECT_EQ(s.primary, "scripted");
  EXPECT_EQ(s.params_file, "");
  ASSERT_TRUE(parse_filter_spec("filter:apf:models/apf_2d.json,f.json", &s));
  EXPECT_EQ(s.primary, "apf:models/apf_2d.json");
  EXPECT_EQ(s.params_file, "f.json");
  ASSERT_TRUE(parse_filter_spec("policy+filter:m.safetensors,models/safety_filter.json", &s));
  EXPECT_EQ(s.primary, "policy:m.safetensors");
  EXPECT_EQ(s.params_file, "models/safety_filter.json");
  ASSERT_TRUE(parse_filter_spec("policy+filter:m.safetensors", &s));
  EXPECT_EQ(s.primary, "policy:m.safetensors");
  EXPECT_EQ(s.params_file, "");
  EXPECT_THROW(parse_filter_spec("filter:", &s), std::invalid_argument);
  EXPECT_THROW(parse_filter_spec("policy+filter:,f.json", &s), std::invalid_argument);
}

TEST(FilterController, ReadsAGoodParameterFile) {
  ScratchFile f(kGoodParams);
  const SafetyFilterConfig c = load_safety_filter_param_file(f.path());
  EXPECT_EQ(c.activation_distance, 0.1f);
  EXPECT_EQ(c.escape, 0.25f);
  EXPECT_EQ(c.horizons, 3);
  EXPECT_EQ(c.fit_window, 6);
  EXPECT_EQ(c.sweeps, 20);
  EXPECT_EQ(c.recovery_cycles, 3);
  EXPECT_EQ(c.planner, 1);
  EXPECT_EQ(c.plan_horizon, 20);
  EXPECT_EQ(c.plan_margin, 0.03f);
  EXPECT_EQ(c.plan_margin_growth, 0.1f);
  EXPECT_EQ(c.forecast_window, 30);
  EXPECT_EQ(c.forecast_rate_step, 0.5f);
  EXPECT_EQ(c.forecast_refine, 8);
  // forecast_grid_every is optional: a file written before it behaves as then (the grid at
  // every arrival).
  EXPECT_EQ(c.forecast_grid_every, 1);
  EXPECT_EQ(load_good_params_with({{"forecast_grid_every", 5}}).forecast_grid_every, 5);
  // So is forecast_fold (off without it).
  EXPECT_EQ(c.forecast_fold, 0.0f);
  EXPECT_EQ(load_good_params_with({{"forecast_fold", 0.125}}).forecast_fold, 0.125f);
  // And forecast_centre_weight (off without it).
  EXPECT_EQ(c.forecast_centre_weight, 0.0f);
  EXPECT_EQ(load_good_params_with({{"forecast_centre_weight", 4}}).forecast_centre_weight, 4.0f);
  // And the axial term and the back-test's fallback (off and 3 without them).
  EXPECT_EQ(c.forecast_axial_ratio, 0.0f);
  EXPECT_EQ(c.forecast_min_backtest, 3);
  const SafetyFilterConfig e =
      load_good_params_with({{"forecast_axial_ratio", 0.25}, {"forecast_min_backtest", 1}});
  EXPECT_EQ(e.forecast_axial_ratio, 0.25f);
  EXPECT_EQ(e.forecast_min_backtest, 1);
  // And the line's span (off without it).
  EXPECT_EQ(c.forecast_line_span, 0.0f);
  EXPECT_EQ(load_good_params_with({{"forecast_line_span", 0.075}}).forecast_line_span, 0.075f);
  // And the plans' warm-up (off without it).
  EXPECT_EQ(c.plan_warmup, 0);
  EXPECT_EQ(load_good_params_with({{"plan_warmup", 6}}).plan_warmup, 6);
  // Round trip through the writer.
  const nlohmann::json j = {{"params", safety_filter_params_to_json(c)}};
  ScratchFile g(j.dump());
  const SafetyFilterConfig d = load_safety_filter_param_file(g.path());
  EXPECT_EQ(d.activation_distance, c.activation_distance);
  EXPECT_EQ(d.max_dual, c.max_dual);
  EXPECT_EQ(d.fit_window, c.fit_window);
  EXPECT_EQ(d.sweeps, c.sweeps);
  EXPECT_EQ(d.planner, c.planner);
  EXPECT_EQ(d.forecast_rate_step, c.forecast_rate_step);
  EXPECT_EQ(d.forecast_grid_every, c.forecast_grid_every);
  EXPECT_EQ(d.forecast_fold, c.forecast_fold);
  EXPECT_EQ(d.forecast_centre_weight, c.forecast_centre_weight);
  EXPECT_EQ(d.forecast_axial_ratio, c.forecast_axial_ratio);
  EXPECT_EQ(d.forecast_min_backtest, c.forecast_min_backtest);
  EXPECT_EQ(d.forecast_line_span, c.forecast_line_span);
  EXPECT_EQ(d.plan_warmup, c.plan_warmup);
}

TEST(FilterController, TheShippedParameterFileLoads) {
  EXPECT_NO_THROW(
      load_safety_filter_param_file(std::string(EVADE_SOURCE_DIR) + "/models/safety_filter.json"));
  const SafetyFilterConfig planning = load_safety_filter_param_file(
      std::string(EVADE_SOURCE_DIR) + "/models/safety_filter_planning.json");
  EXPECT_EQ(planning.planner, 1);
  EXPECT_EQ(planning.forecast_fold, 0.125f);
  EXPECT_EQ(planning.forecast_centre_weight, 4.0f);
  EXPECT_EQ(planning.forecast_axial_ratio, 0.25f);
  EXPECT_EQ(planning.forecast_min_backtest, 1);
  EXPECT_EQ(planning.forecast_line_span, 0.075f);
  EXPECT_EQ(planning.plan_margin, 0.03f);
  EXPECT_EQ(planning.plan_horizon, 25);
  EXPECT_EQ(planning.plan_warmup, 10);
  // The camera file: the planning file with a shorter horizon and a longer warm-up, nothing else.
  SafetyFilterConfig camera = load_safety_filter_param_file(
      std::string(EVADE_SOURCE_DIR) + "/models/safety_filter_planning_camera.json");
  EXPECT_EQ(camera.plan_horizon, 20);
  EXPECT_EQ(camera.plan_warmup, 15);
  camera.plan_horizon = planning.plan_horizon;
  camera.plan_warmup = planning.plan_warmup;
  EXPECT_EQ(std::memcmp(&camera, &planning, sizeof camera), 0);
}

TEST(FilterController, BadParameterFilesNameFileAndKey) {
  struct Case {
    std::string text, message;
  };
  nlohmann::json good = nlohmann::json::parse(kGoodParams);
  auto with = [](const char* key, const nlohmann::json& v) { return good_params_with({{key, v}}); };
  auto without = [&](const char* key) {
    nlohmann::json j = good;
    j["params"].erase(key);
    return j.dump();
  };
  const Case cases[] = {
      {"{not json", "not valid JSON"},
      {"[1, 2]", "top level must be a JSON object"},
      {"{}", "missing key params"},
      {without("escape"), "missing key params.escape"},
      {without("sweeps"), "missing key params.sweeps"},
      {with("escape", -1.0), "params.escape = -1 is outside the admissible range"},
      {with("horizons", 9), "params.horizons = 9 is outside the admissible range"},
      {with("predictor", 2), "params.predictor = 2 is outside the admissible range"},
      {with("margin", 0.5), "params.margin = 0.5 is outside the admissible range"},
      {with("sweeps", 0), "params.sweeps = 0 is outside the admissible range"},
      {with("sweeps", 2.5), "params.sweeps = 2.5 must be an integer"},
      {with("lag", "0.01"), "params.lag must be a number"},
      {with("bogus", 1), "unknown key params.bogus"},
      {with("forecast_grid_every", 0),
       "params.forecast_grid_every = 0 is outside the admissible range [1, 100] arrivals"},
      {with("forecast_grid_every", 2.5), "params.forecast_grid_every = 2.5 must be an integer"},
      {with("forecast_fold", -0.5),
       "params.forecast_fold = -0.5 is outside the admissible range [0, 1] m"},
      {with("forecast_centre_weight", 101),
       "params.forecast_centre_weight = 101 is outside the admissible range [0, 100] samples"},
      {with("forecast_axial_ratio", 1.5),
       "params.forecast_axial_ratio = 1.5 is outside the admissible range [0, 1]"},
      {with("forecast_min_backtest", 4),
       "params.forecast_min_backtest = 4 is outside the admissible range [1, 3] arrivals"},
      {with("plan_warmup", 44),
       "params.plan_warmup = 44 is outside the admissible range [0, 43] samples"},
      {with("plan_warmup", 2.5), "params.plan_warmup = 2.5 must be an integer"},
      {with("forecast_line_span", -0.01),
       "params.forecast_line_span = -0.01 is outside the admissible range [0, 0.5] s"},
      {R"({"params": {"margin": 1e999}})", "not valid JSON"},
  };
  for (const Case& c : cases) {
    const std::string msg = load_error(c.text);
    EXPECT_NE(msg.find("safety filter params '"), std::string::npos) << c.text << " -> " << msg;
    EXPECT_NE(msg.find(c.message), std::string::npos) << c.text << " -> " << msg;
  }
  try {
    load_safety_filter_param_file("/nonexistent/f.json");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'/nonexistent/f.json': cannot open"), std::string::npos);
  }
}

TEST(FilterController, EvalExitsTwoNamingFileAndKey) {
  nlohmann::json j = nlohmann::json::parse(kGoodParams);
  j["params"]["activation_distance"] = 7.0;
  ScratchFile bad(j.dump());
  const evade_test::CommandResult r = evade_test::run_evade(
      "eval --controller filter:zero," + bad.path() + " --dataset 1d --seeds 1 --episodes 1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(bad.path()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("params.activation_distance"), std::string::npos) << r.out;
  ScratchFile not_json("garbage");
  const evade_test::CommandResult r2 = evade_test::run_evade(
      "eval --controller policy+filter:" + std::string(EVADE_SOURCE_DIR) +
      "/models/policy.safetensors," + not_json.path() + " --dataset 1d --seeds 1 --episodes 1");
  EXPECT_EQ(r2.status, 2) << r2.out;
  EXPECT_NE(r2.out.find(not_json.path()), std::string::npos) << r2.out;
  EXPECT_NE(r2.out.find("not valid JSON"), std::string::npos) << r2.out;
}

// Far from everything (obstacle parked), the filtered controller commands what the wrapped one
// does, bit for bit.
TEST(FilterController, WithoutObstacleItCommandsWhatTheWrappedControllerDoes) {
  const ControllerFactory plain = make_controller_factory("scripted");
  const ControllerFactory filtered = make_controller_factory("filter:scripted");
  auto a = plain();
  auto b = filtered();
  a->reset();
  b->reset();
  RawInputs in{};
  const float q[6] = {2.54f, -1.57f, 1.57f, -1.57f, -1.57f, 0.0f};
  for (int j = 0; j < 6; ++j) in.q[j] = q[j];
  in.target[0] = 0.5f, in.target[1] = -0.3f, in.target[2] = 0.3f;
  in.obstacle_centre[0] = in.obstacle_centre[1] = in.obstacle_centre[2] = 10.0f;
  in.obstacle_radius = 0.06f;
  for (int i = 0; i < 50; ++i) {
    double ua[6], ub[6];
    a->step(in, ua);
    b->step(in, ub);
    for (int j = 0; j < 6; ++j) EXPECT_EQ(static_cast<float>(ua[j]), static_cast<float>(ub[j]));
    for (int j = 0; j < 6; ++j) in.q[j] = in.q[j] + static_cast<float>(ua[j]) * 0.01f;
  }
}

}  // namespace
}  // namespace evade
