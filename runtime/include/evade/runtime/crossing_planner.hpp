// Crossing planner (docs/safety_filter.md, "Planning"): the safety filter's planning mode. Where
// the projection of the filter's default mode decides one cycle at a time, this looks a whole
// obstacle pass ahead: it simulates the nominal command held for `horizon` cycles against a
// forecast of the obstacle (harmonic_forecast.hpp, made from observations only) and, if that
// plan would touch the obstacle (within a margin), itself or the floor, or leave the benchmark's
// box or the joint range, it tries a fixed set of backup plans and commands the first step of the
// best:
//   the previous best plan shifted by one cycle;
//   brake (command zero) for k cycles, k in {2, 5, 10, 20, horizon}, then the nominal command;
//   retreat (full speed along the clearance gradient) for k in {3, 6, 12, 24} cycles, then nominal;
//   kPlannerEscapes escapes: full speed in a pseudo-random joint direction for 3 + a random
//   number (< horizon / 2) of cycles, then nominal (SplitMix64 in the caller's state).
// Scores (higher is better): every plan that keeps the margins beats every plan that violates
// them, which beats leaving the box, which beats a contact (later contacts beat earlier ones);
// among safe plans reaching the target earlier, else ending closer to it, with a small bonus for
// clearance. The model of the robot: per physics substep the servo ramps toward the command by
// max_accel * dt / substeps, and q integrates it; contacts are checked at the control steps.
// It is the oracle's `guide=hold,candidates=0,rounds=0,substeps=off,obstacle=observed`
// (train/controllers/oracle_controller.hpp) in float, for the runtime. Heap-free,
// exception-free, fixed loop bounds, canonical arithmetic. Used by safety_filter.hpp.
#pragma once

// std::sqrt only: IEEE-754 requires it correctly rounded, so it is bit-exact everywhere, and with
// -fno-math-errno it compiles to vsqrt on the M7 (firmware_m7_image fails on any libm symbol).
#include <cmath>
#include <cstdint>

#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/geometry.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/robot_geometry.hpp"
#include "evade/runtime/splitmix64.hpp"
#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

constexpr int kPlannerMaxHorizon = 32;
constexpr int kPlannerEscapes = 8;
constexpr int kPlannerBrakes = 5;
constexpr int kPlannerRetreats = 4;
// Plans per cycle at most: the held nominal, the shifted plan, brakes, retreats, escapes.
constexpr int kPlannerMaxPlans = 2 + kPlannerBrakes + kPlannerRetreats + kPlannerEscapes;

struct CrossingPlannerConfig {
  float dt = 0.01f;  // [s] cycle period
  int substeps = 5;  // servo substeps per cycle (the benchmark's physics steps)
  float max_speed = static_cast<float>(ur5e::kMaxJointSpeed);
  float max_accel = static_cast<float>(ur5e::kMaxJointAccel);
  int horizon = 25;            // cycles (1..kPlannerMaxHorizon)
  float margin = 0.02f;        // [m] obstacle clearance every plan step must keep
  float margin_growth = 0.0f;  // [m/s] added to the margin per second of look-ahead
  float self_margin = 0.002f;  // [m] self and floor clearance
};

// A rollout's state at the start of step t, from which a plan that shares its first t commands
// (the next longer brake or retreat) goes on instead of simulating them again.
struct PlannerCheckpoint {
  int t;    // -1: none (the plan was decided within its first t commands)
  int buf;  // CrossingPlannerState::work[buf] holds the commands before t
  float q[ur5e::kNumJoints];
  float servo[ur5e::kNumJoints];
  Frame<float> frame[ur5e::kNumLinks];
  Segment<float> seg[ur5e::kNumCapsules];
  float violation, min_clear;
};

// Caller-owned; crossing_planner_reset() before the first cycle.
struct CrossingPlannerState {
  float plan[kPlannerMaxHorizon][ur5e::kNumJoints];  // the last executed plan's commands
  int plan_len;                                      // 0: no plan to shift
  uint64_t rng;                                      // SplitMix64 state of the escapes
  // Scratch of one cycle (here, not on the stack: the firmware's stack budget is 4 KiB): the
  // best plan so far and the candidate being simulated.
  float work[2][kPlannerMaxHorizon][ur5e::kNumJoints];
  PlannerCheckpoint checkpoint;
};

inline void crossing_planner_reset(CrossingPlannerState* s, uint64_t seed) {
  for (int t = 0; t < kPlannerMaxHorizon; ++t)
    for (int j = 0; j < ur5e::kNumJoints; ++j) {
      s->plan[t][j] = 0.0f;
      s->work[0][t][j] = 0.0f;
      s->work[1][t][j] = 0.0f;
    }
  s->plan_len = 0;
  s->rng = seed;
  s->checkpoint = PlannerCheckpoint{};
  s->checkpoint.t = -1;
}

struct CrossingPlannerInputs {
  const float* q;              // measured joint angles [rad] (6)
  const float* velocity;       // the robot's velocity (ramped command) [rad/s] (6)
  const float* nominal;        // the nominal command, within +-max_speed [rad/s] (6)
  const float* target;         // [m] (3)
  float obstacle_radius;       // [m]
  const Vec3<float>* centres;  // forecast centre at t = i dt, i = 0 (now) .. horizon
};

struct CrossingPlannerOutput {
  float qdot[ur5e::kNumJoints];  // the first command of the best plan
  bool acted;                    // a backup plan was chosen (qdot differs from the nominal)
  float score;                   // its score (> 0: it keeps the margins over the horizon)
  int plans;  // plans considered this cycle (simulated, or settled by a prefix: see rollout)
};

namespace crossing_planner_detail {

constexpr float kSuccessTier = 2e5f;
constexpr float kSafeTier = 1e5f;
constexpr float kViolationScale = 1e5f;  // margin violations: -scale * depth / margin
constexpr float kBoundaryScore = -5e5f;
constexpr float kContactTier = -1e6f;
constexpr float kDistanceWeight = 1e4f;       // per metre left to the target at the horizon
constexpr float kSuccessStepWeight = 100.0f;  // per cycle to success
constexpr float kClearanceWeight = 1e3f;      // per metre of clearance, capped
constexpr float kClearanceCap = 0.05f;
constexpr float kSuccessSlack = 0.002f;  // success in the model: this much inside the radius
constexpr float kJointMargin = 0.1f;     // [rad] plans keep this far inside the joint range

enum PlanKind { kHold, kShifted, kBrake, kRetreat, kEscape };

struct Plan {
  PlanKind kind;
  int steps;                          // prefix length, then the nominal command
  float direction[ur5e::kNumJoints];  // kEscape
};

inline float clip(float x, float lo, float hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

inline bool inside_box(const Vec3<float>& p, float inset) {
  return (p.x >= static_cast<float>(spec::kBoundaryLo[0]) + inset &&
          p.x <= static_cast<float>(spec::kBoundaryHi[0]) - inset) &&
         (p.y >= static_cast<float>(spec::kBoundaryLo[1]) + inset &&
          p.y <= static_cast<float>(spec::kBoundaryHi[1]) - inset) &&
         (p.z >= static_cast<float>(spec::kBoundaryLo[2]) + inset &&
          p.z <= static_cast<float>(spec::kBoundaryHi[2]) - inset);
}

constexpr bool carries_reference_point(int capsule) {
  for (int k = 0; k < ur5e::kNumReferencePoints; ++k)
    if (ur5e::kReferencePointCapsule[k] == capsule) return true;
  return false;
}

// True if every reference point (forward_kinematics' points) is inside the benchmark's box.
// Each lies on a capsule's segment or is the flange (ur5e::kReferencePointCapsule), and the box
// is convex, so if those segments' ends and the flange are inside with 0.1 mm to spare (for the
// rounding between a point and its segment's ends) so are the points; only if not are the points
// themselves computed, as forward_kinematics does. The same answer as checking the points.
inline bool reference_points_inside_box(const Frame<float> frame[ur5e::kNumLinks],
                                        const Segment<float> seg[ur5e::kNumCapsules]) {
  constexpr float kInset = 1e-4f;
  bool ends_inside = inside_box(frame[ur5e::kNumJoints].p, kInset);
  for (int k = 0; k < ur5e::kNumCapsules; ++k)
    if (carries_reference_point(k))
      ends_inside = ends_inside && inside_box(seg[k].a, kInset) && inside_box(seg[k].b, kInset);
  if (ends_inside) return true;
  for (int k = 0; k < ur5e::kNumReferencePoints; ++k) {
    const ur5e::ReferencePoint& rp = ur5e::kReferencePoints[k];
    if (!inside_box(point_on_link(frame, rp.link, rp.p), 0.0f)) return false;
  }
  return true;
}

// Full speed along the gradient of the clearance to `centre` (the closest capsule's point).
inline void retreat_command(const Frame<float> frame[ur5e::kNumLinks],
                            const Segment<float> seg[ur5e::kNumCapsules], const Vec3<float>& centre,
                            float radius, float max_speed, float u[ur5e::kNumJoints]) {
  int capsule = 0;
  obstacle_clearance(seg, centre, radius, &capsule);
  const Vec3<float> p = point_segment_closest(centre, seg[capsule].a, seg[capsule].b);
  Vec3<float> n = p - centre;
  const float len = std::sqrt(norm_squared(n));
  if (len > 0.0f) n = (1.0f / len) * n;
  float J[3][ur5e::kNumJoints];
  point_jacobian(frame, ur5e::kCapsules[capsule].link, p, J);
  float g[ur5e::kNumJoints], gmax = 0.0f;
  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    g[j] = (J[0][j] * n.x + J[1][j] * n.y) + J[2][j] * n.z;
    const float m = g[j] < 0.0f ? -g[j] : g[j];
    if (m > gmax) gmax = m;
  }
  for (int j = 0; j < ur5e::kNumJoints; ++j) u[j] = gmax > 1e-9f ? (g[j] * max_speed) / gmax : 0.0f;
}

// Simulates `plan` over `horizon` cycles and returns its score. Writes all `horizon` of its
// commands (the shifted plan of the next cycle reads them), also those after the step that
// decided the score (a contact, leaving the box, success): from there on without simulating
// (a retreat keeps its last direction). `beat` is the best score so far: a margin violation
// decides as soon as the plan cannot beat it any more (a violated plan scores at most
// -kViolationScale times its worst violation, and the violation only grows).
//
// With `from`, the plan shares its first from->t commands with the plan that saved it, and the
// rollout goes on from there (the caller has put those commands in `cmds`); with save_at >= 0 it
// saves its state at the start of step save_at into `save` (save->t = -1 if the plan was decided
// before). The score is the same as from the measured state wherever it can beat `beat`: the
// steps before from->t are the same arithmetic on the same inputs, and the one decision that
// depends on `beat` (a violation) only settles a plan that cannot beat it, while a violation
// in the shared steps already keeps the plan below `beat` (its score is at most -kViolationScale
// times it). `from` and `save` may be the same object.
inline float rollout(const CrossingPlannerConfig& cfg, const CrossingPlannerState& st,
                     const CrossingPlannerInputs& in, int horizon, const Plan& plan, float beat,
                     float cmds[kPlannerMaxHorizon][ur5e::kNumJoints],
                     const PlannerCheckpoint* from, int save_at, PlannerCheckpoint* save) {
  constexpr int kJ = ur5e::kNumJoints;
  const float sub_dt = cfg.dt / static_cast<float>(cfg.substeps);
  const float max_delta = cfg.max_accel * sub_dt;
  const Vec3<float> target{in.target[0], in.target[1], in.target[2]};
  float q[kJ], servo[kJ];
  Frame<float> frame[ur5e::kNumLinks];
  Segment<float> seg[ur5e::kNumCapsules];
  float violation = 0.0f, min_clear = 1e9f;
  int t0 = 0;
  if (from) {
    t0 = from->t;
    for (int j = 0; j < kJ; ++j) {
      q[j] = from->q[j];
      servo[j] = from->servo[j];
    }
    for (int l = 0; l < ur5e::kNumLinks; ++l) frame[l] = from->frame[l];
    for (int k = 0; k < ur5e::kNumCapsules; ++k) seg[k] = from->seg[k];
    violation = from->violation;
    min_clear = from->min_clear;
  } else {
    for (int j = 0; j < kJ; ++j) {
      q[j] = in.q[j];
      servo[j] = in.velocity[j];
    }
    // The retreat needs the pose the step starts from: the measured one, then each step's (the
    // other plans read the pose only after a step).
    if (plan.kind == kRetreat) {
      link_frames(q, frame);
      capsule_segments(frame, seg);
    }
  }
  if (save_at >= 0) save->t = -1;
  float score = kContactTier;  // horizon 0: never changed
  bool decided = false;
  for (int t = t0; t < horizon; ++t) {
    if (t == save_at && !decided) {
      save->t = t;
      for (int j = 0; j < kJ; ++j) {
        save->q[j] = q[j];
        save->servo[j] = servo[j];
      }
      for (int l = 0; l < ur5e::kNumLinks; ++l) save->frame[l] = frame[l];
      for (int k = 0; k < ur5e::kNumCapsules; ++k) save->seg[k] = seg[k];
      save->violation = violation;
      save->min_clear = min_clear;
    }
    float* u = cmds[t];
    const bool prefix = plan.kind != kHold && t < plan.steps;
    for (int j = 0; j < kJ; ++j) u[j] = in.nominal[j];
    if (prefix && decided && plan.kind == kRetreat) {
      for (int j = 0; j < kJ; ++j) u[j] = cmds[t - 1][j];  // t > 0: decided at an earlier step
    } else if (prefix) {
      switch (plan.kind) {
        case kShifted:
          for (int j = 0; j < kJ; ++j) u[j] = st.plan[t + 1][j];
          break;
        case kBrake:
          for (int j = 0; j < kJ; ++j) u[j] = 0.0f;
          break;
        case kRetreat:
          retreat_command(frame, seg, in.centres[t], in.obstacle_radius, cfg.max_speed, u);
          break;
        case kEscape:
          for (int j = 0; j < kJ; ++j) u[j] = plan.direction[j];
          break;
        case kHold:
          break;
      }
      for (int j = 0; j < kJ; ++j) u[j] = clip(u[j], -cfg.max_speed, cfg.max_speed);
    }
    if (decided) continue;
    for (int s = 0; s < cfg.substeps; ++s) {
      for (int j = 0; j < kJ; ++j) {
        servo[j] = servo[j] + clip(u[j] - servo[j], -max_delta, max_delta);
        q[j] = q[j] + servo[j] * sub_dt;
      }
    }
    link_frames(q, frame);
    capsule_segments(frame, seg);
    // The clearances matter only below the margins and the clearance bonus's cap: capsules
    // and pairs farther apart are skipped (the score is the same bit for bit).
    const float margin = cfg.margin + cfg.margin_growth * (static_cast<float>(t + 1) * cfg.dt);
    const CapsuleBounds<float> bounds = capsule_bounds(seg);
    const float clear = obstacle_clearance_below(seg, bounds, in.centres[t + 1], in.obstacle_radius,
                                                 margin > kClearanceCap ? margin : kClearanceCap);
    const float self_c = self_clearance_below(seg, bounds, cfg.self_margin);
    const float floor_c = floor_clearance(seg);
    const float self = self_c < floor_c ? self_c : floor_c;
    if (!(clear > 0.0f) || !(self > 0.0f)) {
      score = kContactTier + 1e3f * static_cast<float>(t + 1);
      decided = true;
      continue;
    }
    if (clear < min_clear) min_clear = clear;
    const float v_obs = (margin - clear) / margin;
    if (v_obs > violation) violation = v_obs;
    const float v_self = (cfg.self_margin - self) / cfg.self_margin;
    if (v_self > violation) violation = v_self;
    // The joint range (less kJointMargin) counts as the box: past it the filter's input check
    // would stop the arm.
    bool outside = false;
    for (int j = 0; j < kJ; ++j)
      outside = outside || !(q[j] >= static_cast<float>(ur5e::kJointLower[j]) + kJointMargin &&
                             q[j] <= static_cast<float>(ur5e::kJointUpper[j]) - kJointMargin);
    if (outside || !reference_points_inside_box(frame, seg)) {
      score = kBoundaryScore;
      decided = true;
      continue;
    }
    const float d = std::sqrt(norm_squared(frame[kJ].p - target));
    const bool success = d <= static_cast<float>(spec::kSuccessDistance) - kSuccessSlack;
    const float bonus = kClearanceWeight * (min_clear < kClearanceCap ? min_clear : kClearanceCap);
    if (violation > 0.0f && (success || t == horizon - 1 || -kViolationScale * violation <= beat)) {
      score = -kViolationScale * violation;
      decided = true;
    } else if (success) {
      score = (kSuccessTier - kSuccessStepWeight * static_cast<float>(t)) + bonus;
      decided = true;
    } else if (t == horizon - 1) {
      score = (kSafeTier - kDistanceWeight * d) + bonus;
    }
  }
  return score;
}

// A float in [-1, 1) from 24 random bits (exact).
inline float uniform_pm1(SplitMix64* rng) {
  return static_cast<float>(rng->next() >> 40) * (2.0f / 16777216.0f) - 1.0f;
}

}  // namespace crossing_planner_detail

// One cycle: the held nominal plan if it keeps the margins, else the best backup (see the top
// of the file). Updates the state's plan and random stream.
inline CrossingPlannerOutput crossing_planner_step(const CrossingPlannerConfig& cfg,
                                                   CrossingPlannerState* st,
                                                   const CrossingPlannerInputs& in) {
  using namespace crossing_planner_detail;
  constexpr int kJ = ur5e::kNumJoints;
  const int horizon =
      cfg.horizon < 1 ? 1 : (cfg.horizon > kPlannerMaxHorizon ? kPlannerMaxHorizon : cfg.horizon);
  CrossingPlannerOutput out;
  out.acted = false;
  out.plans = 1;
  int best_buf = 0;  // st->work[best_buf]: the best plan's commands; the other: the candidate's
  Plan plan{kHold, 0, {0, 0, 0, 0, 0, 0}};
  float best = rollout(cfg, *st, in, horizon, plan, -3.0e38f, st->work[best_buf], nullptr, -1,
                       nullptr);  // nothing to beat
  bool backup = false;
  if (!(best > 0.0f)) {
    // Simulates plan p (going on from `from` if given, saving its state at save_at) into the
    // candidate buffer; it becomes the best if it scores higher.
    auto consider = [&](const Plan& p, const PlannerCheckpoint* from, int save_at) {
      ++out.plans;
      const int buf = 1 - best_buf;
      if (from && from->buf != buf)  // the shared commands are in the other buffer
        for (int t = 0; t < from->t; ++t)
          for (int j = 0; j < kJ; ++j) st->work[buf][t][j] = st->work[from->buf][t][j];
      const float score =
          rollout(cfg, *st, in, horizon, p, best, st->work[buf], from, save_at, &st->checkpoint);
      if (save_at >= 0) st->checkpoint.buf = buf;
      if (score > best) {
        best = score;
        backup = true;
        best_buf = buf;
      }
    };
    if (st->plan_len == horizon)
      consider(Plan{kShifted, horizon - 1, {0, 0, 0, 0, 0, 0}}, nullptr, -1);
    // Brakes and retreats of increasing length: each shares its first commands with the one
    // before, so it goes on from that one's state; if that one was decided within them, so is
    // this one, the same way or below the best (see rollout): counted, not simulated. Prefixes at
    // or beyond the horizon are one plan (the whole horizon): simulated once (a repeat scores the
    // same and cannot win).
    auto consider_prefixes = [&](PlanKind kind, const int* steps, int n) {
      bool whole = false;
      for (int i = 0; i < n; ++i) {
        if (steps[i] >= horizon && whole) continue;
        whole = whole || steps[i] >= horizon;
        const int k = steps[i] < horizon ? steps[i] : horizon;
        const Plan p{kind, k, {0, 0, 0, 0, 0, 0}};
        if (i == 0) {
          consider(p, nullptr, k);
        } else if (st->checkpoint.t >= 0) {
          consider(p, &st->checkpoint, k);
        } else {
          ++out.plans;  // settled by the shared prefix
        }
      }
    };
    const int brakes[kPlannerBrakes] = {2, 5, 10, 20, horizon};
    consider_prefixes(kBrake, brakes, kPlannerBrakes);
    const int retreats[kPlannerRetreats] = {3, 6, 12, 24};
    consider_prefixes(kRetreat, retreats, kPlannerRetreats);
    SplitMix64 rng(st->rng);
    for (int i = 0; i < kPlannerEscapes; ++i) {
      Plan p{kEscape, 0, {0, 0, 0, 0, 0, 0}};
      float m = 0.0f;
      for (int j = 0; j < kJ; ++j) {
        p.direction[j] = uniform_pm1(&rng);
        const float a = p.direction[j] < 0.0f ? -p.direction[j] : p.direction[j];
        if (a > m) m = a;
      }
      for (int j = 0; j < kJ; ++j)
        p.direction[j] = m > 0.0f ? (p.direction[j] * cfg.max_speed) / m : 0.0f;
      const int span = horizon / 2 > 1 ? horizon / 2 : 1;
      p.steps = 3 + static_cast<int>(rng.next() % static_cast<uint64_t>(span));
      consider(p, nullptr, -1);
    }
    st->rng = rng.next();
  }
  out.score = best;
  out.acted = backup;
  for (int j = 0; j < kJ; ++j) out.qdot[j] = backup ? st->work[best_buf][0][j] : in.nominal[j];
  for (int t = 0; t < horizon; ++t)
    for (int j = 0; j < kJ; ++j) st->plan[t][j] = st->work[best_buf][t][j];
  st->plan_len = horizon;
  return out;
}

}  // namespace evade
EVADE_STRICT_FP_END
