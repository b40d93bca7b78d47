// Generated code with the safety filter (evade-codegen --safety-filter, evade_add_policy(...
// SAFETY_FILTER)): the shipped model generated with models/safety_filter.json by the build
// (evade_shipped_policy_filtered) against the reference path (policy_controller_step, then
// safety_filter_step: what `evade eval --controller policy+filter:` runs), its golden vectors
// (with cycles where the filter's QP acts), its constant parameters, and the command line.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "codegen_test_util.hpp"
#include "evade/codegen/golden.hpp"
#include "evade/codegen/prepared_policy.hpp"
#include "evade/codegen/safety_filter_params.hpp"
#include "evade/model_file/policy_model.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "evade_shipped_policy.hpp"
#include "evade_shipped_policy_filtered.hpp"
#include "evade_shipped_policy_filtered_golden.hpp"
#include "evade_shipped_policy_planning.hpp"
#include "evade_shipped_policy_planning_golden.hpp"

namespace {

namespace filtered = evade_shipped_policy_filtered;
const std::string kModel = EVADE_SOURCE_DIR "/models/policy.safetensors";
const std::string kParams = EVADE_SOURCE_DIR "/models/safety_filter.json";

bool same_bits(const float* a, const float* b, int n) {
  return std::memcmp(a, b, sizeof(float) * n) == 0;
}

bool same_config(const evade::SafetyFilterConfig& a, const evade::SafetyFilterConfig& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;  // no padding: 32 four-byte fields
}

TEST(GeneratedFilter, ParametersAreTheFilesAndTheDefaults) {
  constexpr evade::SafetyFilterConfig generated = filtered::safety_filter_config();  // constexpr
  EXPECT_TRUE(same_config(generated, evade::load_safety_filter_param_file(kParams)));
  EXPECT_TRUE(same_config(generated, evade::SafetyFilterConfig{}));
}

// The planning mode (models/safety_filter_planning.json) in generated code: its parameters are
// the file's, it reproduces its golden vectors (made by the reference path, evade-codegen), and
// the golden approach makes the planner choose backups.
TEST(GeneratedFilter, PlanningModeIsTheFileAndReproducesItsGoldenVectors) {
  namespace planning = evade_shipped_policy_planning;
  constexpr evade::SafetyFilterConfig generated = planning::safety_filter_config();
  EXPECT_EQ(generated.planner, 1);
  EXPECT_TRUE(same_config(generated, evade::load_safety_filter_param_file(
                                         EVADE_SOURCE_DIR "/models/safety_filter_planning.json")));
  const auto r = planning::golden::check_all();
  namespace pg = planning::golden;
  EXPECT_EQ(r.compared, (pg::kNumPolicyCases + pg::kNumSteps) * planning::kActDim + pg::kNumSteps +
                            (pg::kNumApproachSteps + pg::kNumSweepSteps) * (planning::kActDim + 1));
  EXPECT_EQ(r.mismatches, 0);
  int acted = 0;  // by a backup plan (kSfActive), not only the warm-up's zero command
  for (int k = 0; k < planning::golden::kNumApproachSteps; ++k) {
    const uint32_t flags = planning::golden::kApproachFilterFlags[k];
    acted += (flags & evade::kSfActed) && (flags & evade::kSfActive) && !(flags & evade::kSfStop);
  }
  EXPECT_GE(acted, 3);
  // The sweep sequence's obstacle is folded: its forecast (the planner's, from the recorded
  // centres) folds the line on most cycles and reflects it within the plan's horizon on some.
  const evade::HarmonicForecastConfig fc = evade::safety_filter_detail::forecast_config(generated);
  evade::HarmonicForecastState forecast;
  evade::harmonic_forecast_reset(&forecast);
  int folded = 0, reflected = 0;
  for (int k = 0; k < planning::golden::kNumSweepSteps; ++k) {
    evade::RawInputs in{};
    std::memcpy(&in, planning::golden::kSweepInputs[k], sizeof in);
    evade::harmonic_forecast_add(fc, &forecast, in.obstacle_centre, generated.dt, in.obstacle_age,
                                 in.obstacle_new != 0, in.target);
    if (!forecast.fold.active) continue;
    ++folded;
    float with[3], without[3];
    const float tau = static_cast<float>(generated.plan_horizon) * generated.dt;
    evade::harmonic_forecast_at(forecast, tau, with);
    evade::harmonic_forecast_detail::eval(forecast.chosen, tau + forecast.chosen.age, without);
    reflected += std::memcmp(with, without, sizeof with) != 0;
  }
  EXPECT_GE(folded, 20);
  EXPECT_GE(reflected, 5);
}

TEST(GeneratedFilter, ReproducesItsGoldenVectors) {
  namespace g = filtered::golden;
  const auto r = g::check_all();
  EXPECT_EQ(r.compared, (g::kNumPolicyCases + g::kNumSteps) * filtered::kActDim + g::kNumSteps +
                            g::kNumApproachSteps * (filtered::kActDim + 1));
  EXPECT_EQ(r.mismatches, 0);
}

// The golden header is what the reference path computes now, and its approach sequence makes
// the filter's QP run (changed commands, infeasible cycles) and stop.
TEST(GeneratedFilter, GoldenVectorsAreTheReferencePathsAndTheFilterActs) {
  namespace g = filtered::golden;
  const evade::PreparedPolicy reference(evade::read_policy_model(kModel));
  const evade::SafetyFilterConfig config = evade::load_safety_filter_param_file(kParams);
  const evade::GoldenSet set = evade::make_golden_set(reference, &config);
  ASSERT_TRUE(set.has_filter);
  ASSERT_EQ(static_cast<int>(set.step_inputs.size()), g::kNumSteps);
  ASSERT_EQ(static_cast<int>(set.approach_inputs.size()), g::kNumApproachSteps);
  for (int k = 0; k < g::kNumSteps; ++k) {
    EXPECT_TRUE(std::memcmp(set.step_qdot[k].data(), g::kStepQdot[k], 6 * sizeof(float)) == 0);
    EXPECT_EQ(set.step_filter_flags[k], g::kStepFilterFlags[k]);
  }
  int qp = 0, infeasible = 0, stops = 0;
  for (int k = 0; k < g::kNumApproachSteps; ++k) {
    EXPECT_EQ(std::memcmp(&set.approach_inputs[k], g::kApproachInputs[k], sizeof(evade::RawInputs)),
              0);
    EXPECT_EQ(std::memcmp(set.approach_qdot[k].data(), g::kApproachQdot[k], 6 * sizeof(float)), 0);
    const uint32_t flags = g::kApproachFilterFlags[k];
    EXPECT_EQ(set.approach_filter_flags[k], flags);
    qp += (flags & evade::kSfActed) && !(flags & evade::kSfStop);
    infeasible += (flags & evade::kSfInfeasible) != 0;
    stops += (flags & evade::kSfStop) != 0;
  }
  EXPECT_GE(qp, 5);
  EXPECT_GE(infeasible, 1);
  EXPECT_GE(stops, 1);
}

// Random episodes with an obstacle that flies at the arm: the generated controller_step equals
// the reference path bit for bit (command, flags), and its policy part equals the unfiltered
// generated code.
TEST(GeneratedFilter, ControllerStepMatchesTheReferenceBitForBit) {
  const evade::PreparedPolicy reference(evade::read_policy_model(kModel));
  const evade::PolicyView& view = reference.view();
  const evade::SafetyFilterConfig config = filtered::safety_filter_config();
  std::vector<float> scratch(static_cast<size_t>(reference.scratch_floats()));
  std::vector<float> ref_obs(static_cast<size_t>(view.obs_dim));
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  auto* state = new filtered::State;  // a few KB: off the test's stack
  auto* plain = new evade_shipped_policy::State;
  int differing = 0, steps = 0, acted = 0;
  for (int episode = 0; episode < 8; ++episode) {
    evade::ObsState ref_obs_state;
    evade::obs_state_reset(&ref_obs_state);
    evade::SafetyFilterState ref_filter;
    evade::safety_filter_reset(&ref_filter, config);
    filtered::reset(state);
    evade_shipped_policy::reset(plain);
    evade::RawInputs in{};
    for (int j = 0; j < 6; ++j)
      in.q[j] = static_cast<float>(evade::spec::kStartPose[j]) + 0.2f * u(rng);
    evade::FkResult<float> fk;
    evade::forward_kinematics(in.q, &fk);
    const evade::Vec3<float> aim = fk.points[evade::ur5e::kNumReferencePoints - 1 - episode % 4];
    float dir[3];
    for (float& d : dir) d = u(rng);
    for (int a = 0; a < 3; ++a) in.target[a] = 0.5f * u(rng);
    in.obstacle_radius = 0.06f;
    for (int k = 0; k < 150; ++k, ++steps) {
      const float s = 0.6f - 0.015f * static_cast<float>(k);  // towards the aim point, 1.5 m/s
      const float aim_a[3] = {aim.x, aim.y, aim.z};
      for (int a = 0; a < 3; ++a) in.obstacle_centre[a] = aim_a[a] + s * dir[a] + 0.003f * u(rng);
      float expected[6], nominal[6], got[6], got_plain[6];
      evade::policy_controller_step(view, in, &ref_obs_state, ref_obs.data(), &fk, scratch.data(),
                                    nominal);
      evade::SafetyFilterInputs fi;
      fi.raw = in;
      fi.qdot_nominal = nominal;
      const evade::SafetyFilterOutput out = evade::safety_filter_step(config, &ref_filter, fi);
      std::memcpy(expected, out.qdot, sizeof expected);
      filtered::controller_step(in, state, got);
      evade_shipped_policy::controller_step(in, plain, got_plain);
      if (!same_bits(expected, got, 6) || out.flags != state->filter_out.flags ||
          !same_bits(nominal, state->qdot_policy, 6) || !same_bits(nominal, got_plain, 6))
        ++differing;
      acted += out.acted && !(out.flags & evade::kSfStop);
      // The arm follows the command, as the robot would.
      for (int j = 0; j < 6; ++j) in.q[j] = in.q[j] + got[j] * 0.01f;
    }
  }
  delete state;
  delete plain;
  EXPECT_EQ(differing, 0) << "of " << steps << " steps";
  EXPECT_GE(acted, 10) << "the filter should act when the obstacle flies at the arm";
}

// The command line: --safety-filter[-params] writes the filtered variant; a bad parameter file
// gives exit 2 naming the file and the key, and no files.
using codegen_test::RunResult;
using codegen_test::ScratchDir;
const std::string kTool = std::string(EVADE_BIN_DIR) + "/evade-codegen";

struct Workspace {
  ScratchDir dir;
  std::string model = dir.file("m.safetensors");
  std::string out = dir.file("out");
  Workspace() {
    codegen_test::write_bytes(model, codegen_test::bytes_of(codegen_test::small_file()));
    std::filesystem::create_directory(out);
  }
  RunResult codegen(const std::string& arguments) const {
    return codegen_test::run(kTool + " " + model + " --name p --out " + out + " " + arguments,
                             dir.file("log.txt"));
  }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = dir.file(name);
    codegen_test::write_bytes(path, std::vector<uint8_t>(text.begin(), text.end()));
    return path;
  }
};

TEST(GeneratedFilterCli, WritesTheFilteredVariant) {
  Workspace w;
  RunResult r = w.codegen("--safety-filter --safety-filter-params " + kParams);
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string header = codegen_test::read_text(w.out + "/p.hpp");
  EXPECT_NE(header.find("#include \"evade/runtime/safety_filter.hpp\""), std::string::npos);
  EXPECT_NE(header.find("parameters from \"safety_filter.json\""), std::string::npos);
  EXPECT_NE(header.find("constexpr evade::SafetyFilterConfig safety_filter_config() noexcept"),
            std::string::npos);
  EXPECT_NE(header.find("evade::SafetyFilterState filter;"), std::string::npos);
  const std::string source = codegen_test::read_text(w.out + "/p.cpp");
  EXPECT_NE(source.find("evade::safety_filter_step(kSafetyFilter, &state->filter, filter_in)"),
            std::string::npos);
  EXPECT_NE(codegen_test::read_text(w.out + "/p_golden.hpp").find("kApproachQdot"),
            std::string::npos);
  // Without a parameter file: the defaults, which give the same code but for the comments.
  ASSERT_EQ(w.codegen("--safety-filter").status, 0);
  EXPECT_NE(
      codegen_test::read_text(w.out + "/p.hpp").find("parameters from the runtime's defaults"),
      std::string::npos);
  // Without the flag nothing of the filter appears.
  ASSERT_EQ(w.codegen("").status, 0);
  for (const char* f : {"/p.hpp", "/p.cpp", "/p_golden.hpp"})
    EXPECT_EQ(codegen_test::read_text(w.out + f).find("afety"), std::string::npos) << f;
}

TEST(GeneratedFilterCli, RefusesBadParameterFiles) {
  struct Case {
    const char* what;
    std::string text;
    const char* message;
  };
  const std::string good = codegen_test::read_text(kParams);
  auto without = [&](const std::string& key) {
    std::string t = good;
    const size_t at = t.find("\"" + key + "\"");
    const size_t end = t.find_first_of(",}", at);
    return t.erase(at, end + 1 - at);
  };
  auto with_value = [&](const std::string& key, const std::string& value) {
    std::string t = good;
    const size_t at = t.find(':', t.find("\"" + key + "\"")) + 1;
    const size_t end = t.find_first_of(",}", at);
    return t.replace(at, end - at, " " + value);
  };
  const Case cases[] = {
      {"not JSON", "{\"params\": ", "not valid JSON"},
      {"no params", "{\"format\": 1}", "missing key params"},
      {"missing key", without("margin"), "missing key params.margin"},
      {"out of range", with_value("margin", "-1"), "params.margin = -1 is outside"},
      {"not an integer", with_value("sweeps", "2.5"), "params.sweeps = 2.5 must be an integer"},
      {"unknown key", with_value("margin", "0.02, \"margni\": 0.02"), "unknown key params.margni"},
  };
  for (const Case& c : cases) {
    Workspace w;
    const std::string path = w.write("bad.json", c.text);
    const RunResult r = w.codegen("--safety-filter --safety-filter-params " + path);
    EXPECT_EQ(r.status, 2) << c.what << "\n" << r.output;
    EXPECT_NE(r.output.find("evade-codegen: error: safety filter params '" + path + "'"),
              std::string::npos)
        << c.what << "\n"
        << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.what << "\n" << r.output;
    EXPECT_TRUE(w.dir.entries("out").empty()) << c.what << ": left files behind";
  }
  Workspace w;
  RunResult r = w.codegen("--safety-filter --safety-filter-params " + w.dir.file("none.json"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("none.json': cannot open the file"), std::string::npos) << r.output;
  r = w.codegen("--safety-filter-params " + kParams);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--safety-filter-params needs --safety-filter"), std::string::npos)
      << r.output;
  EXPECT_TRUE(w.dir.entries("out").empty());
}

}  // namespace
