// The safety supervisor (runtime/supervisor.hpp): every rule, NaN/Inf in every input field, the
// watchdog, recovery, hysteresis, the output limits, and finite output under random garbage.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/supervisor.hpp"

namespace {

using namespace evade;
constexpr int kJ = ur5e::kNumJoints;
const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();
const float kMaxDelta = 40.0f * 0.01f;

SupervisorConfig config() {
  SupervisorConfig c;
  c.apf = apf_hand_picked_params<float>();
  c.recovery_cycles = 3;
  return c;
}

// A valid cycle: start pose, a reachable target, the obstacle far away, fresh stamps.
struct Cycle {
  SupervisorInputs in;
  float policy[kJ] = {0.1f, -0.2f, 0.3f, 0.0f, 0.05f, -0.1f};
  explicit Cycle(uint32_t now = 1000000) {
    for (int j = 0; j < kJ; ++j) in.raw.q[j] = static_cast<float>(spec::kStartPose[j]);
    const float target[3] = {0.6f, -0.3f, 0.3f};
    const float centre[3] = {0.0f, 0.0f, -5.0f};
    for (int a = 0; a < 3; ++a) {
      in.raw.target[a] = target[a];
      in.raw.obstacle_centre[a] = centre[a];
    }
    in.raw.obstacle_radius = 0.06f;
    in.now_us = in.joint_stamp_us = in.obstacle_stamp_us = now;
    in.policy_qdot = policy;
  }
};

struct Harness {
  SupervisorConfig cfg = config();
  SupervisorState st;
  Harness() { supervisor_reset(&st, cfg); }
  SupervisorOutput step(Cycle& c) {
    c.in.policy_qdot = c.in.policy_qdot ? c.policy : nullptr;
    return supervisor_step(cfg, &st, c.in);
  }
};

// Finite and within the speed limit always; within the acceleration limit whenever the
// supervisor made the command itself (APF, stop) or ramps the policy too (ramp_policy).
void expect_finite_and_limited(const SupervisorOutput& out, const float prev[kJ],
                               const SupervisorConfig& cfg) {
  const bool ramped = out.source != SupervisorSource::kPolicy || cfg.ramp_policy;
  for (int j = 0; j < kJ; ++j) {
    ASSERT_TRUE(std::isfinite(out.qdot[j])) << j;
    EXPECT_LE(std::fabs(out.qdot[j]), cfg.max_speed) << j;
    if (ramped) {
      EXPECT_LE(std::fabs(out.qdot[j] - prev[j]), cfg.max_accel * cfg.dt * (1 + 1e-6f)) << j;
    }
  }
}

TEST(Supervisor, NominalPassesThePolicyThrough) {
  Harness h;
  Cycle c;
  const SupervisorOutput out = h.step(c);
  EXPECT_EQ(out.source, SupervisorSource::kPolicy);
  EXPECT_EQ(out.reason, SupervisorReason::kNominal);
  EXPECT_EQ(out.flags, 0u);
  for (int j = 0; j < kJ; ++j) EXPECT_EQ(out.qdot[j], c.policy[j]);
}

// Rules 1-4 for every input field and every non-finite value: a stop, the right reason and flag.
TEST(Supervisor, NonFiniteInEveryInputFieldStops) {
  struct Field {
    const char* name;
    float* (*get)(RawInputs&);
    SupervisorReason reason;
    uint32_t flag;
  };
  const Field fields[] = {
      {"q0", [](RawInputs& r) { return &r.q[0]; }, SupervisorReason::kJointsInvalid,
       kSupJointNonFinite},
      {"q1", [](RawInputs& r) { return &r.q[1]; }, SupervisorReason::kJointsInvalid,
       kSupJointNonFinite},
      {"q2", [](RawInputs& r) { return &r.q[2]; }, SupervisorReason::kJointsInvalid,
       kSupJointNonFinite},
      {"q3", [](RawInputs& r) { return &r.q[3]; }, SupervisorReason::kJointsInvalid,
       kSupJointNonFinite},
      {"q4", [](RawInputs& r) { return &r.q[4]; }, SupervisorReason::kJointsInvalid,
       kSupJointNonFinite},
      {"q5", [](RawInputs& r) { return &r.q[5]; }, SupervisorReason::kJointsInvalid,
       kSupJointNonFinite},
      {"target.x", [](RawInputs& r) { return &r.target[0]; }, SupervisorReason::kTargetInvalid,
       kSupTargetNonFinite},
      {"target.y", [](RawInputs& r) { return &r.target[1]; }, SupervisorReason::kTargetInvalid,
       kSupTargetNonFinite},
      {"target.z", [](RawInputs& r) { return &r.target[2]; }, SupervisorReason::kTargetInvalid,
       kSupTargetNonFinite},
      {"centre.x", [](RawInputs& r) { return &r.obstacle_centre[0]; },
       SupervisorReason::kObstacleInvalid, kSupObstacleNonFinite},
      {"centre.y", [](RawInputs& r) { return &r.obstacle_centre[1]; },
       SupervisorReason::kObstacleInvalid, kSupObstacleNonFinite},
      {"centre.z", [](RawInputs& r) { return &r.obstacle_centre[2]; },
       SupervisorReason::kObstacleInvalid, kSupObstacleNonFinite},
      {"radius", [](RawInputs& r) { return &r.obstacle_radius; },
       SupervisorReason::kObstacleInvalid, kSupObstacleNonFinite},
  };
  for (const Field& f : fields) {
    for (float bad : {kNaN, kInf, -kInf}) {
      Harness h;
      Cycle c;
      for (int k = 0; k < 5; ++k) h.step(c);  // moving at the policy's command
      float prev[kJ];
      std::memcpy(prev, h.st.prev_qdot, sizeof prev);
      *f.get(c.in.raw) = bad;
      const SupervisorOutput out = h.step(c);
      EXPECT_EQ(out.source, SupervisorSource::kStop) << f.name << " = " << bad;
      EXPECT_EQ(out.reason, f.reason) << f.name << " = " << bad;
      EXPECT_TRUE(out.flags & f.flag) << f.name << " = " << bad;
      expect_finite_and_limited(out, prev, h.cfg);
      for (int j = 0; j < kJ; ++j)
        EXPECT_LE(std::fabs(out.qdot[j]), std::fabs(prev[j])) << "stop ramps down";
    }
  }
}

TEST(Supervisor, OutOfRangeInputsStop) {
  auto check = [](void (*spoil)(Cycle&), SupervisorReason reason, uint32_t flag) {
    Harness h;
    Cycle c;
    spoil(c);
    const SupervisorOutput out = h.step(c);
    EXPECT_EQ(out.source, SupervisorSource::kStop);
    EXPECT_EQ(out.reason, reason);
    EXPECT_TRUE(out.flags & flag);
  };
  check([](Cycle& c) { c.in.raw.q[2] = 7.0f; }, SupervisorReason::kJointsInvalid,
        kSupJointOutOfRange);
  check([](Cycle& c) { c.in.raw.q[0] = -6.3f; }, SupervisorReason::kJointsInvalid,
        kSupJointOutOfRange);
  check([](Cycle& c) { c.in.raw.target[0] = 1.5f; }, SupervisorReason::kTargetInvalid,
        kSupTargetOutOfRange);
  check([](Cycle& c) { c.in.raw.target[2] = -0.3f; }, SupervisorReason::kTargetInvalid,
        kSupTargetOutOfRange);
  check([](Cycle& c) { c.in.raw.obstacle_centre[1] = 80.0f; }, SupervisorReason::kObstacleInvalid,
        kSupObstacleOutOfRange);
  check([](Cycle& c) { c.in.raw.obstacle_radius = -0.01f; }, SupervisorReason::kObstacleInvalid,
        kSupObstacleOutOfRange);
  check([](Cycle& c) { c.in.raw.obstacle_radius = 2.0f; }, SupervisorReason::kObstacleInvalid,
        kSupObstacleOutOfRange);
  // The first rule in order decides; every rule that fired is flagged.
  Harness h;
  Cycle c;
  c.in.raw.q[1] = kNaN;
  c.in.raw.target[1] = kInf;
  c.in.joint_stamp_us -= 100000;
  const SupervisorOutput out = h.step(c);
  EXPECT_EQ(out.reason, SupervisorReason::kJointsInvalid);
  EXPECT_TRUE(out.flags & kSupJointNonFinite);
  EXPECT_TRUE(out.flags & kSupTargetNonFinite);
  EXPECT_TRUE(out.flags & kSupJointStale);
}

TEST(Supervisor, WatchdogStopsOnStaleOrFutureStamps) {
  for (int which = 0; which < 2; ++which) {
    Harness h;
    Cycle c;
    uint32_t& stamp = which == 0 ? c.in.joint_stamp_us : c.in.obstacle_stamp_us;
    stamp = c.in.now_us - h.cfg.max_input_age_us;  // exactly the maximum age: still fresh
    EXPECT_EQ(h.step(c).source, SupervisorSource::kPolicy);
    stamp = c.in.now_us - h.cfg.max_input_age_us - 1;
    SupervisorOutput out = h.step(c);
    EXPECT_EQ(out.source, SupervisorSource::kStop);
    EXPECT_EQ(out.reason, SupervisorReason::kInputStale);
    EXPECT_TRUE(out.flags & (which == 0 ? kSupJointStale : kSupObstacleStale));
    stamp = c.in.now_us + 5000;  // from the future: a broken clock is not fresh
    EXPECT_EQ(h.step(c).reason, SupervisorReason::kInputStale);
  }
  // Across the uint32 wrap-around the age is still right.
  Harness h;
  Cycle c(5);
  c.in.joint_stamp_us = c.in.obstacle_stamp_us = 0xFFFFFFF0u;  // 21 us ago
  EXPECT_EQ(h.step(c).source, SupervisorSource::kPolicy);
}

TEST(Supervisor, RecoversOnlyAfterConsecutiveGoodCycles) {
  Harness h;
  Cycle c;
  c.in.raw.obstacle_centre[0] = kNaN;
  EXPECT_EQ(h.step(c).source, SupervisorSource::kStop);
  c.in.raw.obstacle_centre[0] = 0.0f;
  for (int k = 0; k < h.cfg.recovery_cycles; ++k) {
    const SupervisorOutput out = h.step(c);
    EXPECT_EQ(out.source, SupervisorSource::kStop) << k;
    EXPECT_EQ(out.reason, SupervisorReason::kRecovering);
    EXPECT_TRUE(out.flags & kSupRecovering);
  }
  EXPECT_EQ(h.step(c).source, SupervisorSource::kPolicy);
  // A fault during recovery starts the count again.
  c.in.raw.q[3] = kInf;
  h.step(c);
  c.in.raw.q[3] = static_cast<float>(spec::kStartPose[3]);
  h.step(c);
  c.in.raw.q[3] = kNaN;
  h.step(c);
  c.in.raw.q[3] = static_cast<float>(spec::kStartPose[3]);
  for (int k = 0; k < h.cfg.recovery_cycles; ++k)
    EXPECT_EQ(h.step(c).reason, SupervisorReason::kRecovering);
  EXPECT_EQ(h.step(c).source, SupervisorSource::kPolicy);
}

TEST(Supervisor, BadPolicyOutputFallsBackToTheApf) {
  {
    Harness h;
    Cycle c;
    c.in.policy_qdot = nullptr;
    const SupervisorOutput out = h.step(c);
    EXPECT_EQ(out.source, SupervisorSource::kApf);
    EXPECT_EQ(out.reason, SupervisorReason::kPolicyMissing);
    EXPECT_TRUE(out.flags & kSupPolicyMissing);
  }
  for (int j = 0; j < kJ; ++j) {
    for (float bad : {kNaN, kInf, -kInf}) {
      Harness h;
      Cycle c;
      c.policy[j] = bad;
      const SupervisorOutput out = h.step(c);
      EXPECT_EQ(out.source, SupervisorSource::kApf) << j;
      EXPECT_EQ(out.reason, SupervisorReason::kPolicyNonFinite) << j;
      float zero[kJ] = {};
      expect_finite_and_limited(out, zero, h.cfg);
    }
    Harness h;
    Cycle c;
    c.policy[j] = -4.0f;  // beyond pi rad/s
    const SupervisorOutput out = h.step(c);
    EXPECT_EQ(out.source, SupervisorSource::kApf) << j;
    EXPECT_EQ(out.reason, SupervisorReason::kPolicyOutOfRange) << j;
  }
  // The APF command is what the runtime APF computes (first cycle: from rest, so rate limited).
  Harness h;
  Cycle c;
  c.in.policy_qdot = nullptr;
  const SupervisorOutput out = h.step(c);
  float vel[3] = {0, 0, 0}, apf[kJ];
  apf_joint_velocity(h.cfg.apf, c.in.raw.q, c.in.raw.target, c.in.raw.obstacle_centre,
                     c.in.raw.obstacle_radius, vel, apf);
  for (int j = 0; j < kJ; ++j)
    EXPECT_EQ(out.qdot[j], std::fmax(-kMaxDelta, std::fmin(kMaxDelta, apf[j])));
}

TEST(Supervisor, ClearanceRuleHandsOverToTheApfWithHysteresis) {
  Harness h;
  h.cfg.apf_clearance = 0.05f;
  h.cfg.apf_hold_cycles = 4;
  Cycle c;
  EXPECT_EQ(h.step(c).source, SupervisorSource::kPolicy);  // obstacle far away
  FkResult<float> fk;
  forward_kinematics(c.in.raw.q, &fk);
  c.in.raw.obstacle_centre[0] = fk.points[4].x;  // above the forearm: clearance ~0.025 m
  c.in.raw.obstacle_centre[1] = fk.points[4].y;
  c.in.raw.obstacle_centre[2] = fk.points[4].z + 0.13f;
  SupervisorOutput out = h.step(c);
  EXPECT_EQ(out.source, SupervisorSource::kApf);
  EXPECT_EQ(out.reason, SupervisorReason::kClearanceLow);
  EXPECT_TRUE(out.flags & kSupClearanceLow);
  EXPECT_LT(out.clearance, 0.05f);
  c.in.raw.obstacle_centre[2] = -5.0f;
  for (int k = 0; k < 4; ++k) {
    out = h.step(c);
    EXPECT_EQ(out.source, SupervisorSource::kApf) << k;
    EXPECT_EQ(out.reason, SupervisorReason::kClearanceHold) << k;
  }
  EXPECT_EQ(h.step(c).source, SupervisorSource::kPolicy);
  // Disabled (the default): the policy keeps control however close the obstacle is.
  Harness off;
  c.in.raw.obstacle_centre[2] = fk.points[4].z + 0.13f;
  out = off.step(c);
  EXPECT_EQ(out.source, SupervisorSource::kPolicy);
  EXPECT_EQ(out.clearance, 1e9f);
}

TEST(Supervisor, LimitsSpeedAndAccelerationAndRampsToAStop) {
  // Nominal cycles pass the policy's command unchanged: the robot ramps it itself.
  {
    Harness h;
    Cycle c;
    for (int j = 0; j < kJ; ++j) c.policy[j] = j % 2 ? -3.0f : 3.0f;
    const SupervisorOutput out = h.step(c);
    EXPECT_EQ(out.source, SupervisorSource::kPolicy);
    EXPECT_FALSE(out.flags & kSupAccelLimited);
    for (int j = 0; j < kJ; ++j) EXPECT_EQ(out.qdot[j], c.policy[j]);
  }
  // ramp_policy: the policy's command is ramped at max_accel too.
  Harness h;
  h.cfg.ramp_policy = true;
  Cycle c;
  for (int j = 0; j < kJ; ++j) c.policy[j] = j % 2 ? -3.0f : 3.0f;
  SupervisorOutput out = h.step(c);
  EXPECT_TRUE(out.flags & kSupAccelLimited);
  EXPECT_EQ(out.source, SupervisorSource::kPolicy);
  for (int j = 0; j < kJ; ++j) EXPECT_FLOAT_EQ(out.qdot[j], j % 2 ? -kMaxDelta : kMaxDelta);
  for (int k = 0; k < 8; ++k) out = h.step(c);
  for (int j = 0; j < kJ; ++j)
    EXPECT_FLOAT_EQ(out.qdot[j], c.policy[j]);  // reached after 3 / 0.4 cycles
  EXPECT_FALSE(out.flags & kSupAccelLimited);
  // Within the policy tolerance but above pi: clamped to pi.
  c.policy[0] = static_cast<float>(ur5e::kMaxJointSpeed) * (1 + 5e-5f);
  out = h.step(c);
  EXPECT_EQ(out.source, SupervisorSource::kPolicy);
  EXPECT_TRUE(out.flags & kSupSpeedLimited);
  EXPECT_EQ(out.qdot[0], h.cfg.max_speed);
  // Stop: down at 40 rad/s^2, then zero.
  c.in.raw.q[0] = kNaN;
  float prev = out.qdot[0];
  for (int k = 0; k < 12; ++k) {
    out = h.step(c);
    EXPECT_EQ(out.source, SupervisorSource::kStop);
    EXPECT_NEAR(out.qdot[0], std::fmax(0.0f, prev - kMaxDelta), 1e-6f);
    prev = out.qdot[0];
  }
  for (int j = 0; j < kJ; ++j) EXPECT_EQ(out.qdot[j], 0.0f);
}

TEST(Supervisor, CorruptStateAndBrokenApfStillGiveFiniteOutput) {
  Harness h;
  Cycle c;
  h.st.prev_qdot[2] = kNaN;
  SupervisorOutput out = h.step(c);
  EXPECT_TRUE(out.flags & kSupStateReset);
  float zero[kJ] = {};
  expect_finite_and_limited(out, zero, h.cfg);
  // A non-finite APF command (impossible with admissible parameters) ends in a stop.
  Harness b;
  b.cfg.apf.k_att = kNaN;
  c.in.policy_qdot = nullptr;
  out = b.step(c);
  EXPECT_EQ(out.source, SupervisorSource::kStop);
  EXPECT_EQ(out.reason, SupervisorReason::kApfInvalid);
  EXPECT_TRUE(out.flags & kSupApfNonFinite);
  for (int j = 0; j < kJ; ++j) EXPECT_EQ(out.qdot[j], 0.0f);
}

TEST(Supervisor, RandomGarbageNeverGivesNonFiniteOrUnlimitedOutput) {
  std::mt19937 gen(42);
  auto garbage = [&]() -> float {
    switch (gen() % 6) {
      case 0:
        return kNaN;
      case 1:
        return gen() % 2 ? kInf : -kInf;
      case 2: {
        const uint32_t bits = static_cast<uint32_t>(gen());
        float f;
        std::memcpy(&f, &bits, sizeof f);
        return f;
      }
      default:
        return std::uniform_real_distribution<float>(-2.0f, 2.0f)(gen);
    }
  };
  Harness h;
  h.cfg.apf_clearance = 0.05f;
  for (int k = 0; k < 20000; ++k) {
    Cycle c(static_cast<uint32_t>(k) * 10000u);
    const int mode = static_cast<int>(gen() % 4);  // mostly valid cycles with one spoiled field
    float* fields[kJ + 7];
    for (int j = 0; j < kJ; ++j) fields[j] = &c.in.raw.q[j];
    for (int a = 0; a < 3; ++a) {
      fields[kJ + a] = &c.in.raw.target[a];
      fields[kJ + 3 + a] = &c.in.raw.obstacle_centre[a];
    }
    fields[kJ + 6] = &c.in.raw.obstacle_radius;
    if (mode == 0) {
      for (float* f : fields) *f = garbage();
    } else if (mode == 1) {
      *fields[gen() % (kJ + 7)] = garbage();
    }
    for (int j = 0; j < kJ; ++j)
      c.policy[j] = gen() % 3 ? std::uniform_real_distribution<float>(-3.5f, 3.5f)(gen) : garbage();
    if (gen() % 7 == 0) c.in.joint_stamp_us = static_cast<uint32_t>(gen());
    if (gen() % 11 == 0) c.in.policy_qdot = nullptr;
    float prev[kJ];
    std::memcpy(prev, h.st.prev_qdot, sizeof prev);
    const SupervisorOutput out = h.step(c);
    expect_finite_and_limited(out, prev, h.cfg);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

}  // namespace
