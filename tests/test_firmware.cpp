// The firmware application on the host build (firmware/): the cycle through a scripted HAL,
// cycle statistics, and bad input: every HAL input field NaN / +Inf / -Inf / out of range /
// stale, each in turn. The firmware must keep running, command something safe (a stop ramp
// within the speed and acceleration limits), report why, and recover when the input is good.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "evade/firmware/firmware.hpp"
#include "evade/runtime/apf.hpp"

namespace {

using namespace evade;
using namespace evade::firmware;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kJ = ur5e::kNumJoints;

// A HAL whose inputs the test sets; fresh stamps unless the test overrides them.
struct TestHal {
  CycleInputs in;
  uint32_t ticks = 0, tick_step = 5;
  std::vector<std::vector<float>> commands;

  TestHal() {
    const float q[kJ] = {2.54f, -1.57f, 1.57f, -1.57f, -1.57f, 0.0f};
    for (int j = 0; j < kJ; ++j) in.joints.q[j] = q[j];
    in.target[0] = 0.5f;
    in.target[1] = -0.3f;
    in.target[2] = 0.4f;
    in.obstacle.centre[0] = 0.9f;  // well clear of the arm
    in.obstacle.centre[1] = 0.4f;
    in.obstacle.centre[2] = 1.0f;
    in.obstacle.radius = 0.05f;
    set_time(1000000);
  }
  void set_time(uint32_t now) { in.now_us = in.joints.stamp_us = in.obstacle.stamp_us = now; }

  uint32_t now_us() { return in.now_us; }
  uint32_t timer_ticks() { return ticks += tick_step; }
  void read_joints(JointSample* s) { *s = in.joints; }
  void read_target(float t[3]) {
    for (int a = 0; a < 3; ++a) t[a] = in.target[a];
  }
  void read_obstacle(ObstacleSample* s) { *s = in.obstacle; }
  void write_command(const float qdot[kJ]) { commands.emplace_back(qdot, qdot + kJ); }
};

// The HAL contract below checks every command against the acceleration limit, so these rigs
// ramp the policy's command too (ramp_policy, for a HAL whose robot does not ramp itself); the
// default, where the robot's speedj ramps, is checked in NominalCommandIsThePolicysOwn.
FirmwareConfig test_config() {
  FirmwareConfig c;
  c.supervisor.apf = apf_hand_picked_params<float>();
  c.supervisor.ramp_policy = true;
  return c;
}

struct Rig {
  FirmwareConfig config = test_config();
  std::unique_ptr<FirmwareState> state = std::make_unique<FirmwareState>();
  TestHal hal;
  uint32_t now = 1000000;

  Rig() { firmware_reset(config, state.get()); }
  // One cycle 10 ms after the last; `fault` edits the inputs of this cycle only.
  template <class Fault>
  const CycleOutput& cycle(Fault fault) {
    now += 10000;
    TestHal saved = hal;
    hal.set_time(now);
    fault(&hal.in);
    const CycleOutput& out = firmware_cycle(config, state.get(), hal);
    saved.commands = hal.commands;
    saved.ticks = hal.ticks;
    hal = saved;
    return out;
  }
  const CycleOutput& cycle() {
    return cycle([](CycleInputs*) {});
  }
};

// The safety contract on the commands actually written to the HAL.
void expect_safe(const TestHal& hal, const std::string& what) {
  const float max_speed = static_cast<float>(ur5e::kMaxJointSpeed);
  const float max_delta = static_cast<float>(ur5e::kMaxJointAccel) * 0.01f;
  std::vector<float> prev(kJ, 0.0f);
  for (size_t k = 0; k < hal.commands.size(); ++k) {
    for (int j = 0; j < kJ; ++j) {
      const float v = hal.commands[k][static_cast<size_t>(j)];
      ASSERT_TRUE(std::isfinite(v)) << what << " cycle " << k << " joint " << j;
      ASSERT_LE(std::fabs(v), max_speed) << what << " cycle " << k << " joint " << j;
      ASSERT_LE(std::fabs(v - prev[static_cast<size_t>(j)]), max_delta * (1 + 1e-5f))
          << what << " cycle " << k << " joint " << j;
    }
    prev = hal.commands[k];
  }
}

float max_abs(const float* v) {
  float m = 0;
  for (int j = 0; j < kJ; ++j) m = std::fmax(m, std::fabs(v[j]));
  return m;
}

struct BadInput {
  std::string name;
  void (*apply)(CycleInputs*, float value);
  float value;
  SupervisorReason reason;
  uint32_t flag;
};

std::vector<BadInput> bad_inputs() {
  std::vector<BadInput> cases;
  const float values[] = {kNaN, kInf, -kInf};
  const char* value_names[] = {"NaN", "+Inf", "-Inf"};
  using R = SupervisorReason;
  // Each field with a setter; the out-of-range value for it.
  struct Field {
    std::string name;
    void (*apply)(CycleInputs*, float);
    float out_of_range;
    R reason;
    uint32_t non_finite_flag, range_flag;
  };
  std::vector<Field> fields;
  static void (*const joint_setters[kJ])(CycleInputs*, float) = {
      [](CycleInputs* in, float v) { in->joints.q[0] = v; },
      [](CycleInputs* in, float v) { in->joints.q[1] = v; },
      [](CycleInputs* in, float v) { in->joints.q[2] = v; },
      [](CycleInputs* in, float v) { in->joints.q[3] = v; },
      [](CycleInputs* in, float v) { in->joints.q[4] = v; },
      [](CycleInputs* in, float v) { in->joints.q[5] = v; }};
  for (int j = 0; j < kJ; ++j)
    fields.push_back({"joints.q[" + std::to_string(j) + "]", joint_setters[j], 6.5f,
                      R::kJointsInvalid, kSupJointNonFinite, kSupJointOutOfRange});
  static void (*const target_setters[3])(CycleInputs*, float) = {
      [](CycleInputs* in, float v) { in->target[0] = v; },
      [](CycleInputs* in, float v) { in->target[1] = v; },
      [](CycleInputs* in, float v) { in->target[2] = v; }};
  static void (*const centre_setters[3])(CycleInputs*, float) = {
      [](CycleInputs* in, float v) { in->obstacle.centre[0] = v; },
      [](CycleInputs* in, float v) { in->obstacle.centre[1] = v; },
      [](CycleInputs* in, float v) { in->obstacle.centre[2] = v; }};
  for (int a = 0; a < 3; ++a) {
    fields.push_back({"target[" + std::to_string(a) + "]", target_setters[a],
                      static_cast<float>(spec::kBoundaryHi[a]) + 0.5f, R::kTargetInvalid,
                      kSupTargetNonFinite, kSupTargetOutOfRange});
    fields.push_back({"obstacle.centre[" + std::to_string(a) + "]", centre_setters[a], -80.0f,
                      R::kObstacleInvalid, kSupObstacleNonFinite, kSupObstacleOutOfRange});
  }
  fields.push_back({"obstacle.radius", [](CycleInputs* in, float v) { in->obstacle.radius = v; },
                    1.5f, R::kObstacleInvalid, kSupObstacleNonFinite, kSupObstacleOutOfRange});
  for (const Field& f : fields) {
    for (int v = 0; v < 3; ++v)
      cases.push_back(
          {f.name + " = " + value_names[v], f.apply, values[v], f.reason, f.non_finite_flag});
    cases.push_back({f.name + " out of range", f.apply, f.out_of_range, f.reason, f.range_flag});
  }
  cases.push_back({"obstacle.radius negative", fields.back().apply, -0.01f, R::kObstacleInvalid,
                   kSupObstacleOutOfRange});
  cases.push_back({"joint-0 below the lower limit", joint_setters[0], -6.5f, R::kJointsInvalid,
                   kSupJointOutOfRange});
  // Stale and future stamps: `value` is the age [us] (negative: from the future).
  cases.push_back({"joints.stamp_us stale (40 ms)",
                   [](CycleInputs* in, float age) {
                     in->joints.stamp_us = in->now_us - static_cast<uint32_t>(age);
                   },
                   40000.0f, R::kInputStale, kSupJointStale});
  cases.push_back({"joints.stamp_us from the future",
                   [](CycleInputs* in, float) { in->joints.stamp_us = in->now_us + 1; }, 0.0f,
                   R::kInputStale, kSupJointStale});
  cases.push_back({"obstacle.stamp_us stale (30.001 ms)",
                   [](CycleInputs* in, float) { in->obstacle.stamp_us = in->now_us - 30001; }, 0.0f,
                   R::kInputStale, kSupObstacleStale});
  cases.push_back({"obstacle.stamp_us from the future",
                   [](CycleInputs* in, float) { in->obstacle.stamp_us = in->now_us + 10000; }, 0.0f,
                   R::kInputStale, kSupObstacleStale});
  cases.push_back({"now_us frozen (clock stopped, stamps advance)",
                   [](CycleInputs* in, float) { in->now_us -= 10000; }, 0.0f, R::kInputStale,
                   kSupJointStale});
  return cases;
}

// A camera's measurement is late by design (issue 15): within max_obstacle_age_us it is fresh
// (the policy runs on it, held for several cycles), past the limit or from the future it is stale.
TEST(Firmware, ObstacleWatchdogOfASlowCamera) {
  Rig rig;
  rig.config.supervisor.max_obstacle_age_us = 140000;  // 40 ms latency + 3 periods at 30 Hz
  firmware_reset(rig.config, rig.state.get());
  uint32_t captured = rig.now - 40000;
  for (int k = 0; k < 30; ++k) {
    if (k % 3 == 0) captured = rig.now + 10000 - 40000;  // a new frame every third cycle
    const CycleOutput& out = rig.cycle([&](CycleInputs* in) { in->obstacle.stamp_us = captured; });
    if (k >= 5) {
      EXPECT_EQ(out.source, SupervisorSource::kPolicy) << k;
    }
    EXPECT_FALSE(out.flags & kSupObstacleStale) << k;
  }
  const CycleOutput& old = rig.cycle([](CycleInputs* in) { in->obstacle.stamp_us -= 140001; });
  EXPECT_EQ(old.reason, SupervisorReason::kInputStale);
  EXPECT_TRUE(old.flags & kSupObstacleStale);
  const CycleOutput& future = rig.cycle([](CycleInputs* in) { in->obstacle.stamp_us += 1; });
  EXPECT_EQ(future.reason, SupervisorReason::kInputStale);
  EXPECT_TRUE(future.flags & kSupObstacleStale);
}

TEST(Firmware, NominalCycleRunsThePolicyAndWritesItsCommand) {
  Rig rig;
  for (int k = 0; k < 30; ++k) {
    const CycleOutput& out = rig.cycle();
    ASSERT_EQ(out.source, SupervisorSource::kPolicy) << k;
    ASSERT_EQ(out.reason, SupervisorReason::kNominal) << k;
  }
  // The policy's proposal reaches the HAL once the acceleration ramp has caught up.
  const CycleOutput& out = rig.state->last;
  for (int j = 0; j < kJ; ++j) {
    EXPECT_EQ(rig.hal.commands.back()[static_cast<size_t>(j)], out.qdot[j]);
    EXPECT_TRUE(std::isfinite(out.policy_qdot[j]));
  }
  EXPECT_GT(max_abs(out.qdot), 0.05f);  // it moves (a stop would be all zero)
  EXPECT_EQ(rig.state->source_count[0], 30u);
  EXPECT_EQ(rig.state->reason_count[0], 30u);
  expect_safe(rig.hal, "nominal");
}

// By default (ramp_policy off) a nominal cycle writes the policy's proposal itself, from the
// first cycle on: no rule fired, so the supervisor changes nothing.
TEST(Firmware, NominalCommandIsThePolicysOwn) {
  Rig rig;
  rig.config.supervisor.ramp_policy = false;
  firmware_reset(rig.config, rig.state.get());
  bool jumped = false;
  for (int k = 0; k < 10; ++k) {
    const CycleOutput& out = rig.cycle();
    ASSERT_EQ(out.source, SupervisorSource::kPolicy) << k;
    for (int j = 0; j < kJ; ++j) {
      EXPECT_EQ(out.qdot[j], out.policy_qdot[j]) << k << " " << j;
      EXPECT_EQ(rig.hal.commands.back()[static_cast<size_t>(j)], out.policy_qdot[j]);
    }
    jumped = jumped || max_abs(out.qdot) > static_cast<float>(ur5e::kMaxJointAccel) * 0.01f;
  }
  EXPECT_TRUE(jumped);  // the shipped policy asks for more than one ramp step at once
}

TEST(Firmware, CycleStatisticsKeepMaxAndMean) {
  Rig rig;
  const uint32_t steps[] = {5, 9, 3, 7};
  for (uint32_t s : steps) {
    rig.hal.tick_step = s;  // the timer advances s per read: two reads per cycle
    rig.cycle();
  }
  EXPECT_EQ(rig.state->stats.cycles, 4u);
  EXPECT_EQ(rig.state->stats.max_ticks, 9u);
  EXPECT_EQ(rig.state->stats.total_ticks, 24u);
  EXPECT_EQ(cycle_stats_mean(rig.state->stats), 6u);
  EXPECT_EQ(rig.state->stats.last_ticks, 7u);
}

TEST(Firmware, EveryBadInputFieldStopsSafelyReportsWhyAndRecovers) {
  const std::vector<BadInput> cases = bad_inputs();
  EXPECT_EQ(cases.size(), 13u * 4u + 2u + 5u);
  for (const BadInput& c : cases) {
    SCOPED_TRACE(c.name);
    Rig rig;
    for (int k = 0; k < 40; ++k) rig.cycle();  // moving under the policy
    ASSERT_EQ(rig.state->last.source, SupervisorSource::kPolicy);
    const float moving = max_abs(rig.state->last.qdot);
    ASSERT_GT(moving, 0.05f);

    float prev = moving;
    for (int k = 0; k < 8; ++k) {  // the bad input persists
      const CycleOutput& out = rig.cycle([&](CycleInputs* in) { c.apply(in, c.value); });
      EXPECT_EQ(out.source, SupervisorSource::kStop) << "fault cycle " << k;
      EXPECT_EQ(out.reason, c.reason)
          << "fault cycle " << k << ": " << supervisor_reason_name(out.reason);
      EXPECT_NE(out.flags & c.flag, 0u) << "fault cycle " << k << " flags " << out.flags;
      EXPECT_LE(max_abs(out.qdot), prev) << "the stop ramps down";
      prev = max_abs(out.qdot);
    }
    EXPECT_EQ(prev, 0.0f) << "stopped after 8 cycles at the acceleration limit";
    EXPECT_EQ(rig.state->reason_count[static_cast<int>(c.reason)], 8u);
    EXPECT_EQ(rig.state->stats.cycles, 48u) << "kept running";

    // Good inputs again: recovery cycles (still stopped), then the policy.
    for (int k = 0; k < 5; ++k) {
      const CycleOutput& out = rig.cycle();
      EXPECT_EQ(out.source, SupervisorSource::kStop);
      EXPECT_EQ(out.reason, SupervisorReason::kRecovering);
    }
    const CycleOutput& out = rig.cycle();
    EXPECT_EQ(out.source, SupervisorSource::kPolicy);
    EXPECT_EQ(out.reason, SupervisorReason::kNominal);
    for (int j = 0; j < kJ; ++j) EXPECT_TRUE(std::isfinite(out.policy_qdot[j]));
    expect_safe(rig.hal, c.name);
  }
}

TEST(Firmware, ClockWrapAroundIsNotAFault) {
  Rig rig;
  rig.now = 0xFFFFFFFFu - 25000u;
  for (int k = 0; k < 6; ++k) {
    const CycleOutput& out = rig.cycle();
    EXPECT_EQ(out.reason, SupervisorReason::kNominal) << "now " << rig.now;
  }
}

TEST(Firmware, ObstacleCloseHandsOverToTheApfWithinLimits) {
  Rig rig;
  rig.config.supervisor.apf_clearance = 0.05f;
  firmware_reset(rig.config, rig.state.get());
  for (int k = 0; k < 20; ++k) rig.cycle();
  ASSERT_EQ(rig.state->last.source, SupervisorSource::kPolicy);
  // The obstacle on the flange: APF, clearance reported.
  const CycleOutput& out = rig.cycle([](CycleInputs* in) {
    FkResult<float> fk;
    forward_kinematics(in->joints.q, &fk);
    in->obstacle.centre[0] = fk.frame[kJ].p.x;
    in->obstacle.centre[1] = fk.frame[kJ].p.y;
    in->obstacle.centre[2] = fk.frame[kJ].p.z + 0.08f;
  });
  EXPECT_EQ(out.source, SupervisorSource::kApf);
  EXPECT_EQ(out.reason, SupervisorReason::kClearanceLow);
  EXPECT_LT(out.clearance, 0.05f);
  expect_safe(rig.hal, "apf");
}

TEST(Firmware, RandomGarbageInputsNeverGiveAnUnsafeCommand) {
  Rig rig;
  std::mt19937 rng(7);
  std::uniform_int_distribution<uint32_t> bits;
  std::uniform_int_distribution<int> pick(0, 3);
  for (int k = 0; k < 3000; ++k) {
    rig.cycle([&](CycleInputs* in) {
      float* fields[] = {&in->joints.q[0],        &in->joints.q[1],        &in->joints.q[2],
                         &in->joints.q[3],        &in->joints.q[4],        &in->joints.q[5],
                         &in->target[0],          &in->target[1],          &in->target[2],
                         &in->obstacle.centre[0], &in->obstacle.centre[1], &in->obstacle.centre[2],
                         &in->obstacle.radius};
      for (float* f : fields) {
        if (pick(rng) != 0) continue;  // most fields stay good
        const uint32_t b = bits(rng);
        std::memcpy(f, &b, sizeof b);
      }
      if (pick(rng) == 0) in->joints.stamp_us = bits(rng);
      if (pick(rng) == 0) in->obstacle.stamp_us = bits(rng);
    });
  }
  EXPECT_EQ(rig.state->stats.cycles, 3000u);
  expect_safe(rig.hal, "garbage");
  EXPECT_GT(rig.state->source_count[static_cast<int>(SupervisorSource::kStop)], 0u);
}

TEST(Firmware, ResetAfterAnInputFaultClearsThePolicyHistory) {
  // A NaN joint angle makes the policy's action NaN; the firmware must not keep that history.
  Rig rig;
  for (int k = 0; k < 5; ++k) rig.cycle();
  rig.cycle([](CycleInputs* in) { in->joints.q[3] = kNaN; });
  for (int j = 0; j < kJ; ++j) EXPECT_EQ(rig.state->policy.obs_state.prev_action[j], 0.0f);
}

}  // namespace

// The safety filter (FirmwareConfig::filter) is off by default: the supervisor gets the policy's
// own command and the cycle output says so.
TEST(FirmwareFilter, OffByDefault) {
  Rig rig;
  EXPECT_FALSE(rig.config.filter.enabled);
  for (int k = 0; k < 5; ++k) {
    const CycleOutput& out = rig.cycle();
    EXPECT_FALSE(out.filtered);
    EXPECT_EQ(out.filter_flags, 0u);
    EXPECT_EQ(std::memcmp(out.filter_qdot, out.policy_qdot, sizeof out.filter_qdot), 0);
  }
}

// Enabled, with an obstacle flying at the flange: the filter changes the policy's command and
// the supervisor limits what it is given; the commands stay safe.
TEST(FirmwareFilter, ActsBetweenThePolicyAndTheSupervisor) {
  Rig rig;
  rig.config.filter.enabled = true;
  firmware_reset(rig.config, rig.state.get());
  FkResult<float> fk;
  forward_kinematics(rig.hal.in.joints.q, &fk);
  const Vec3<float> flange = fk.frame[kJ].p;
  int acted = 0;
  for (int k = 0; k < 40; ++k) {
    const float s = 0.5f - 0.02f * static_cast<float>(k);  // 2 m/s along x
    const CycleOutput& out = rig.cycle([&](CycleInputs* in) {
      in->obstacle.centre[0] = flange.x + s;
      in->obstacle.centre[1] = flange.y;
      in->obstacle.centre[2] = flange.z;
    });
    EXPECT_TRUE(out.filtered);
    if ((out.filter_flags & kSfActed) && !(out.filter_flags & kSfStop)) {
      ++acted;
      EXPECT_NE(std::memcmp(out.filter_qdot, out.policy_qdot, sizeof out.filter_qdot), 0) << k;
    }
    for (int j = 0; j < kJ; ++j) EXPECT_TRUE(std::isfinite(out.filter_qdot[j]));
  }
  EXPECT_GT(acted, 0);
  expect_safe(rig.hal, "filter");
}

TEST(FirmwareFilter, RandomGarbageInputsNeverGiveAnUnsafeCommand) {
  Rig rig;
  rig.config.filter.enabled = true;
  firmware_reset(rig.config, rig.state.get());
  std::mt19937 rng(8);
  std::uniform_int_distribution<uint32_t> bits;
  std::uniform_int_distribution<int> pick(0, 3);
  for (int k = 0; k < 2000; ++k) {
    const CycleOutput& out = rig.cycle([&](CycleInputs* in) {
      float* fields[] = {&in->joints.q[0],        &in->joints.q[1],        &in->joints.q[2],
                         &in->joints.q[3],        &in->joints.q[4],        &in->joints.q[5],
                         &in->obstacle.centre[0], &in->obstacle.centre[1], &in->obstacle.centre[2],
                         &in->obstacle.radius};
      for (float* f : fields) {
        if (pick(rng) != 0) continue;
        const uint32_t b = bits(rng);
        std::memcpy(f, &b, sizeof b);
      }
    });
    for (int j = 0; j < kJ; ++j) ASSERT_TRUE(std::isfinite(out.filter_qdot[j])) << k;
  }
  expect_safe(rig.hal, "filter garbage");
}
