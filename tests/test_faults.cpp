// The supervisor changes nothing unless a rule fires, and the fault injection of
// `evade eval --faults` (eval/fault_injection.hpp) that shows what it is for (issue 14, item 4).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "controllers/apf_supervised_controller.hpp"
#include "controllers/controller.hpp"
#include "eval/evaluator.hpp"
#include "eval/fault_injection.hpp"

namespace {

using namespace evade;

const std::string kModel = std::string(EVADE_SOURCE_DIR) + "/models/policy.safetensors";
const std::string kApf = std::string(EVADE_SOURCE_DIR) + "/models/apf_combined.json";

std::shared_ptr<const SimModel> model() {
  static auto m = SimModel::load();
  return m;
}

EvalReport run(const std::string& controller, Dataset dataset, int episodes,
               const std::string& faults = "", int threads = 2) {
  EvalOptions o;
  o.dataset = dataset;
  o.seeds = 1;
  o.episodes = episodes;
  o.threads = threads;
  if (!faults.empty()) o.faults = parse_faults(faults);
  return evaluate(make_controller_factory(controller), o, model());
}

void expect_same_episodes(const EvalReport& a, const EvalReport& b) {
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (size_t i = 0; i < a.episodes.size(); ++i) {
    EXPECT_EQ(a.episodes[i].outcome, b.episodes[i].outcome) << i;
    EXPECT_EQ(a.episodes[i].steps, b.episodes[i].steps) << i;
    EXPECT_EQ(a.episodes[i].episode_return, b.episodes[i].episode_return) << i;
    EXPECT_EQ(a.episodes[i].min_clearance, b.episodes[i].min_clearance) << i;
  }
}

// With no fault no rule fires, and the supervisor passes the policy's command unchanged (no
// second ramp): the same episodes, bit for bit, as the raw policy.
TEST(SupervisedController, NoFaultMeansThePolicyEpisodeForEpisode) {
  const EvalReport raw = run("policy:" + kModel, Dataset::kCombined, 60);
  const EvalReport supervised = run("policy+apf:" + kModel + "," + kApf, Dataset::kCombined, 60);
  expect_same_episodes(raw, supervised);
}

TEST(FaultInjection, ParsesKindsRatesAndBurstLengths) {
  const std::vector<FaultSpec> f = parse_faults("policy-nan,obstacle-stale:2.5,joints-frozen:1:7");
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].kind, FaultKind::kPolicyNan);
  EXPECT_EQ(f[0].rate, 1.0);
  EXPECT_EQ(f[0].cycles, 20);
  EXPECT_EQ(f[1].kind, FaultKind::kObstacleStale);
  EXPECT_EQ(f[1].rate, 2.5);
  EXPECT_EQ(f[2].kind, FaultKind::kJointsFrozen);
  EXPECT_EQ(f[2].cycles, 7);
  for (const char* bad : {"", "policy-nan:", "policy-nan:-1", "policy-nan:1:0", "policy-nan:1:2:3",
                          "policy-nan:abc", "obstacle-lost"})
    EXPECT_THROW(parse_faults(bad), std::invalid_argument) << bad;
}

// Bursts come from the episode's own stream: the same schedule whatever the thread count.
TEST(FaultInjection, SameFaultsForAnyThreadCount) {
  const std::string spec = "policy+apf:" + kModel + "," + kApf;
  const EvalReport one = run(spec, Dataset::k2d, 30, "policy-range,joints-stale", 1);
  const EvalReport two = run(spec, Dataset::k2d, 30, "policy-range,joints-stale", 2);
  expect_same_episodes(one, two);
  for (int k = 0; k < kNumFaultKinds; ++k) EXPECT_EQ(one.fault_cycles[k], two.fault_cycles[k]);
  EXPECT_GT(one.fault_cycles[static_cast<int>(FaultKind::kPolicyRange)], 0);
}

// A stale input repeats the last one with its stamp, so the supervisor's watchdog (rule 2) can
// tell; a frozen one repeats the value stamped fresh. Inputs here carry their cycle number, so
// a stale value must match its stamp's cycle.
TEST(FaultInjection, StaleHoldsStampsFrozenHoldsValues) {
  FaultInjector f(parse_faults("obstacle-stale:30:5,joints-frozen:30:5"));
  EpisodeSpec e;
  e.noise_seed = 7;
  f.reset(e);
  int stale = 0, frozen = 0;
  for (int cycle = 0; cycle < 300; ++cycle) {
    RawInputs in = {};
    const float value = static_cast<float>(cycle);
    for (float& q : in.q) q = value;
    for (float& c : in.obstacle_centre) c = value;
    f.begin_cycle(&in);
    const SensorStamps& s = f.stamps();
    EXPECT_EQ(s.now_us, static_cast<uint32_t>(cycle) * 10000u);
    EXPECT_EQ(in.obstacle_centre[0], static_cast<float>(s.obstacle_us / 10000u)) << cycle;
    stale += s.obstacle_us != s.now_us;
    EXPECT_EQ(s.joint_us, s.now_us);  // frozen joints are stamped fresh
    EXPECT_LE(in.q[0], value);
    frozen += in.q[0] != value;
  }
  std::printf("stale %d, frozen %d of 300 cycles\n", stale, frozen);  // measured 177, 174
  // 30 bursts/s x 5 cycles: a burst starts 0.3 x per idle cycle, most cycles are in one.
  EXPECT_GT(stale, 100);
  EXPECT_GT(frozen, 100);
  const long long* active = f.active_cycles();
  EXPECT_EQ(active[static_cast<int>(FaultKind::kObstacleStale)], stale);
}

// Policy faults: NaN bursts and out-of-range commands reach the robot without a supervisor (the
// servo holds its command on NaN, clamps the range) and the APF with one, which collides less.
TEST(FaultInjection, TheSupervisorCutsCollisionsUnderPolicyFaults) {
  const std::string faults = "policy-range:3:20";
  const EvalReport raw = run("policy:" + kModel, Dataset::kCombined, 100, faults);
  const EvalReport supervised =
      run("policy+apf:" + kModel + "," + kApf, Dataset::kCombined, 100, faults);
  std::printf("policy-range: raw %.0f %%, supervised %.0f %% collisions\n", raw.collision.mean,
              supervised.collision.mean);
  EXPECT_GT(raw.collision.mean, supervised.collision.mean + 10.0);  // measured 34 vs 10 (EPYC)
  for (const EpisodeResult& e : raw.episodes) EXPECT_TRUE(std::isfinite(e.episode_return));
}

}  // namespace
