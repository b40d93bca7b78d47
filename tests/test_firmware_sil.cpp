// Host SIL (firmware/sil, train/controllers/firmware_controller.cpp): the firmware application in
// the MuJoCo benchmark must give, episode by episode, exactly the outcomes of policy+apf with the
// same model and APF parameters (the firmware runs the generated code, policy+apf the reference
// evaluator: bit-identical by docs/arithmetic.md), with the clearance rule on (APF cycles) and
// off. And `evade eval --controller firmware:...` works and refuses what it cannot run.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "controllers/apf_supervised_controller.hpp"
#include "controllers/firmware_controller.hpp"
#include "evade_cli_test_util.hpp"
#include "eval/evaluator.hpp"
#include "quiet_scene_inputs.hpp"
#include "sim/sim_model.hpp"

namespace {

using namespace evade;

const std::string kModel = std::string(EVADE_SOURCE_DIR) + "/models/policy.safetensors";
const std::string kApf = std::string(EVADE_SOURCE_DIR) + "/models/apf_combined.json";

std::shared_ptr<const SimModel> model() {
  static auto m = SimModel::load();
  return m;
}

using evade_test::CommandResult;

CommandResult run(const std::string& args) {
  return evade_test::run_evade(args);
}

// Evaluates firmware:ARGS and policy+apf:ARGS on `dataset`; every episode must be identical.
// With fw_extra (the firmware's filter option) the reference is supervised:policy+filter:ARGS.
// The reference evaluator runs in the arithmetic the firmware's policy was generated in.
void expect_same_episodes(const std::string& args, Dataset dataset, int episodes,
                          long long* apf_cycles, const std::string& fw_extra = "") {
  EvalOptions o;
  o.dataset = dataset;
  o.seeds = 1;
  o.episodes = episodes;
  o.threads = 2;
  const EvalReport fw =
      evaluate(make_controller_factory("firmware:" + args + fw_extra), o, model());
  SupervisedSpec spec;
  if (fw_extra.empty()) {
    ASSERT_TRUE(parse_supervised_spec("policy+apf:" + args, &spec));
  } else {
    ASSERT_TRUE(parse_supervised_spec("supervised:policy+filter:" + args, &spec));
  }
  spec.primary +=
      std::string(",arithmetic=") + policy_arithmetic_name(firmware::policy::kArithmetic);
  auto usage = std::make_shared<SupervisorUsage>();
  const EvalReport ref = evaluate(make_supervised_factory(spec, usage), o, model());
  *apf_cycles += usage->source[static_cast<int>(SupervisorSource::kApf)].load();
  ASSERT_EQ(fw.episodes.size(), ref.episodes.size());
  for (size_t i = 0; i < fw.episodes.size(); ++i) {
    const EpisodeResult &a = fw.episodes[i], &b = ref.episodes[i];
    SCOPED_TRACE("episode " + std::to_string(i));
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.outcome, b.outcome);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.min_clearance, b.min_clearance);  // exact: the same commands every step
    EXPECT_EQ(a.episode_return, b.episode_return);
  }
}

TEST(FirmwareSil, EpisodesEqualPolicyPlusApfWithClearanceRule) {
  long long apf_cycles = 0;
  for (Dataset d : {Dataset::k1d, Dataset::k2d, Dataset::k3d, Dataset::kCombined}) {
    SCOPED_TRACE(dataset_name(d));
    expect_same_episodes(kModel + "," + kApf + ",clearance=0.1,hold=5", d, 3, &apf_cycles);
  }
  EXPECT_GT(apf_cycles, 0) << "the comparison must include APF cycles";
}

TEST(FirmwareSil, EpisodesEqualPolicyPlusApfWithDefaults) {
  long long apf_cycles = 0;
  expect_same_episodes(kModel + "," + kApf, Dataset::k2d, 4, &apf_cycles);
}

// The safety filter between the policy and the supervisor: the host's composition of the same
// runtime code, supervised:policy+filter:, episode by episode (default parameters, and the file
// models/safety_filter.json that equals them).
TEST(FirmwareSil, WithTheFilterEpisodesEqualSupervisedPolicyPlusFilter) {
  long long apf_cycles = 0;
  const std::string filter_file = std::string(EVADE_SOURCE_DIR) + "/models/safety_filter.json";
  for (Dataset d : {Dataset::k1d, Dataset::k2d, Dataset::k3d}) {
    SCOPED_TRACE(dataset_name(d));
    expect_same_episodes(kModel + "," + kApf + ",clearance=0.1,hold=5", d, 3, &apf_cycles,
                         ",filter");
  }
  expect_same_episodes(kModel + "," + kApf, Dataset::k2d, 3, &apf_cycles, ",filter=" + filter_file);
}

// The firmware runs the fma arithmetic (the M7 images' profile), and that is not a detail the
// comparisons above could pass without: the strict reference commands other bits.
TEST(FirmwareSil, RunsTheFmaArithmeticWhichDiffersFromStrict) {
  ASSERT_EQ(firmware::policy::kArithmetic, PolicyArithmetic::kFma);
  FirmwareController fw(firmware_config(kApf, -1.0f, 10));
  SupervisedSpec spec;
  ASSERT_TRUE(parse_supervised_spec("policy+apf:" + kModel + "," + kApf, &spec));
  const std::unique_ptr<Controller> strict = make_supervised_factory(spec, nullptr)();
  spec.arithmetic = "fma";
  const std::unique_ptr<Controller> fma = make_supervised_factory(spec, nullptr)();
  RawInputs in = evade_test::quiet_scene_inputs();
  int differ_strict = 0, differ_fma = 0;
  for (int k = 0; k < 50; ++k) {
    in.q[k % 6] += 0.01f;  // a slowly changing pose, so the policy is not at a fixed point
    double a[6], b[6], c[6];
    fw.step(in, a);
    strict->step(in, b);
    fma->step(in, c);
    for (int j = 0; j < 6; ++j) {
      differ_strict += a[j] != b[j];
      differ_fma += a[j] != c[j];
    }
  }
  EXPECT_EQ(differ_fma, 0);
  EXPECT_GT(differ_strict, 0);
}

TEST(FirmwareSil, FilterOptionErrors) {
  CommandResult r = run("eval --controller firmware:" + kModel + "," + kApf +
                        ",filter=/nonexistent/filter.json --dataset 2d --seeds 1 --episodes 1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("/nonexistent/filter.json"), std::string::npos) << r.out;
  r = run("eval --controller firmware:" + kModel + "," + kApf +
          ",filter,filter --dataset 2d --seeds 1 --episodes 1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("filter given twice"), std::string::npos) << r.out;
}

TEST(FirmwareSil, KeepsCycleStatisticsAndReasons) {
  FirmwareController c(firmware_config(kApf, -1.0f, 10));
  const RawInputs in = evade_test::quiet_scene_inputs();
  double qdot[6];
  for (int k = 0; k < 10; ++k) c.step(in, qdot);
  EXPECT_EQ(c.state().stats.cycles, 10u);
  EXPECT_GT(c.state().stats.max_ticks, 0u);  // nanoseconds of host time
  EXPECT_GE(c.state().stats.max_ticks, firmware::cycle_stats_mean(c.state().stats));
  EXPECT_EQ(c.state().reason_count[static_cast<int>(SupervisorReason::kNominal)], 10u);
  c.reset();
  EXPECT_EQ(c.state().stats.cycles, 0u);
}

TEST(FirmwareSil, EvalCommandRunsTheFirmware) {
  const CommandResult r = run("eval --controller firmware:" + kModel + "," + kApf +
                              " --dataset 2d --seeds 1 --episodes 2 --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("uccess"), std::string::npos) << r.out;
}

TEST(FirmwareSil, EvalCommandRefusesWhatTheFirmwareCannotRun) {
  // Another model than the one compiled in: named, with both hashes.
  const std::string other = std::string(EVADE_BIN_DIR) + "/../firmware_sil_other.safetensors";
  ASSERT_EQ(std::system((std::string(EVADE_BIN_DIR) +
                         "/evade-model random --layout paper "
                         "--hidden 8 --seed 3 --out " +
                         other + " > /dev/null")
                            .c_str()),
            0);
  CommandResult r = run("eval --controller firmware:" + other + "," + kApf +
                        " --dataset 2d --seeds 1 --episodes 1");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("content hash"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(other), std::string::npos) << r.out;

  r = run("eval --controller firmware:" + kModel + " --dataset 2d --seeds 1 --episodes 1");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("'firmware' needs MODEL.safetensors,PARAMS.json"), std::string::npos)
      << r.out;

  r = run("eval --controller firmware:" + kModel +
          ",/nonexistent/apf.json --dataset 2d "
          "--seeds 1 --episodes 1");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("/nonexistent/apf.json"), std::string::npos) << r.out;

  r = run("eval --controller firmware:" + kModel + "," + kApf +
          ",clearance=-1 --dataset 2d "
          "--seeds 1 --episodes 1");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("clearance=-1"), std::string::npos) << r.out;

  // The arithmetic is compiled in: naming the other one is refused, naming it is accepted.
  r = run("eval --controller firmware:" + kModel + "," + kApf +
          ",arithmetic=strict --dataset 2d --seeds 1 --episodes 1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("built with the fma arithmetic"), std::string::npos) << r.out;
  r = run("eval --controller firmware:" + kModel + "," + kApf +
          ",arithmetic=fma --dataset 2d --seeds 1 --episodes 1");
  EXPECT_EQ(r.status, 0) << r.out;

  r = run("eval --controller firmware:/nonexistent/model.safetensors," + kApf +
          " --dataset 2d --seeds 1 --episodes 1");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("/nonexistent/model.safetensors"), std::string::npos) << r.out;
}

}  // namespace
