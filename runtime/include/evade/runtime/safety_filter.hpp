// Predictive safety filter (docs/safety_filter.md): between the policy's joint velocity command
// and the robot, it changes the command as little as possible so that, under a prediction of the
// observed obstacle and the robot's acceleration ramp, every collision capsule keeps a margin at
// each of a few prediction times t_i (a discrete-time barrier over a short horizon, with credit
// for the escape the robot can still make after this cycle):
//   minimise sum_j (u_j - r_j)^2  subject to, per capsule k, its binding t_i:
//     h_k(t_i) + g_k . v min(t_i, lag) + g_k . u (t_i - lag) + escape credit >= margin
// over the velocities the robot can reach this cycle (r = the nominal command clipped to them).
//
// Steps, in this order every cycle:
//   1. a velocity model in the caller's state that is non-finite or beyond max_speed
//      (corrupt memory) is reset to zero                                           (state-reset)
//   2. joint angles non-finite or outside the UR5e limits, obstacle centre/radius
//      non-finite or implausible, nominal command missing or non-finite: forget the
//      obstacle history and ramp to a stop                                         (stop)
//      A finite nominal beyond +-max_speed is clipped to it, as the robot would (nominal-clipped)
//   3. fewer than recovery_cycles good cycles since a stop: ramp to a stop while
//      the velocity estimator refills                                              (recovering)
//   4. the obstacle now: observed centre + least-squares slope (obs_update_velocity),
//      or with predictor 1 a least-squares quadratic over fit_window samples (position,
//      velocity, acceleration); speed limited to max_obstacle_speed (obstacle-speed-cut) centres
//      c_i predicted at t_i = i horizon_step, i = 1..horizons: constant velocity (0) or constant
//      turn rate and path acceleration (1)
//   5. the reachable box lo_j..hi_j = [v_j - max_accel dt, v_j + max_accel dt] within
//      +-max_speed (v = the robot's velocity model); r = nominal clipped to it
//   6. per capsule k (moving links only) and t_i: closest point p_k to c_i at the
//      measured pose, h_k = |p_k - c_i| - r_k - r, n_k = (p_k - c_i) / |p_k - c_i|,
//      g_k = J_k(p_k)^T n_k; if h_k < activation_distance the row
//        g_k . u >= (margin - h_k - g_k . v min(t_i, lag) - credit) / (t_i - lag),
//        credit = escape * max_accel * |g_k|_1 * (t_i - dt)^2 / 2 (t_i > dt),
//      one row per capsule: the t_i that r violates most                         (active)
//   7. if r satisfies every row, the output is the (clipped) nominal command, bit for
//      bit (pass); otherwise `sweeps` sweeps of Hildreth's dual coordinate ascent
//      (duals in [0, max_dual]: soft constraints, an infeasible case gives the best
//      escape the box allows) with exact projection onto the box               (acted, infeasible)
//   8. non-finite output guard, velocity model update v <- the output clipped to
//      the box
// With planner 1 (the planning mode), steps 4-7 are instead: the harmonic forecast of the
// observed centres (harmonic_forecast.hpp) over plan_horizon cycles, and the crossing planner
// (crossing_planner.hpp): the nominal command if, held, it keeps plan_margin over the horizon
// (bit for bit), else the first command of the best backup plan                (acted)
// While the forecast holds fewer than plan_warmup samples (the start, before the obstacle's
// track is known) the plans start from a zero command instead of the nominal one (acted)
// In this mode an implausible target (needed to score plans) also stops            (target-invalid)
// Heap-free, exception-free, float, fixed iteration counts; canonical arithmetic
// (docs/arithmetic.md: + - * / sqrt, det_sin_cos). The output is finite for any input bits.
#pragma once

// std::sqrt only: IEEE-754 requires it correctly rounded, so it is bit-exact everywhere, and with
// -fno-math-errno it compiles to vsqrt on the M7 (firmware_m7_image fails on any libm symbol, and
// the M7 check image runs this filter).
#include <cmath>
#include <cstdint>

#include "evade/runtime/crossing_planner.hpp"
#include "evade/runtime/finite.hpp"
#include "evade/runtime/geometry.hpp"
#include "evade/runtime/harmonic_forecast.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/observation.hpp"
#include "evade/runtime/robot_geometry.hpp"
#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

constexpr int kSafetyFilterMaxRows = ur5e::kNumCapsules;
constexpr int kSafetyFilterMaxSweeps = 64;
constexpr int kSafetyFilterMaxHorizons = 8;
constexpr int kSafetyFilterMinFitWindow = 4;  // samples of the smallest quadratic fit

enum SafetyFilterFlag : uint32_t {
  kSfStateReset = 1u << 0,        // step 1
  kSfJointInvalid = 1u << 1,      // step 2
  kSfObstacleInvalid = 1u << 2,   // step 2
  kSfNominalInvalid = 1u << 3,    // step 2
  kSfRecovering = 1u << 4,        // step 3
  kSfObstacleSpeedCut = 1u << 5,  // step 4: the velocity estimate was limited
  kSfActive = 1u << 6,            // step 5: at least one constraint row
  kSfActed = 1u << 7,             // step 7: the command was changed
  kSfInfeasible = 1u << 8,        // step 7: a row still violated after the solve
  kSfStop = 1u << 9,              // steps 2-3: the output is a ramp to a stop
  kSfNominalClipped = 1u << 10,   // step 2: a nominal joint beyond max_speed was clipped
  kSfTargetInvalid = 1u << 11,    // step 2 (planner 1): target non-finite or implausible
};
constexpr int kNumSafetyFilterFlags = 12;

inline const char* safety_filter_flag_name(int bit) {
  constexpr const char* kNames[kNumSafetyFilterFlags] = {"state-reset",      "joint-invalid",
                                                         "obstacle-invalid", "nominal-invalid",
                                                         "recovering",       "obstacle-speed-cut",
                                                         "active",           "acted",
                                                         "infeasible",       "stop",
                                                         "nominal-clipped",  "target-invalid"};
  return bit >= 0 && bit < kNumSafetyFilterFlags ? kNames[bit] : "unknown";
}

// Defaults = the tuned models/safety_filter.json (docs/safety_filter.md).
struct SafetyFilterConfig {
  float dt = 0.01f;                                            // [s] cycle period
  float max_speed = static_cast<float>(ur5e::kMaxJointSpeed);  // [rad/s]
  float max_accel = static_cast<float>(ur5e::kMaxJointAccel);  // [rad/s^2] the robot's ramp
  float activation_distance = 0.15f;  // [m] rows for capsules with a predicted h below this
  float margin = 0.02f;               // [m] predicted clearance every horizon must keep
  float lag = 0.005f;                 // [s] the command takes effect after this (ramp, half)
  float horizon_step = 0.01f;         // [s] predictions at t_i = i * horizon_step, i = 1..horizons
  int horizons = 2;                   // (clamped to 1..kSafetyFilterMaxHorizons)
  float escape = 0.0f;      // share of the full escape acceleration credited from the next cycle on
  int predictor = 1;        // obstacle prediction: 0 constant velocity, 1 constant turn rate
  int fit_window = 8;       // predictor 1: samples of the quadratic fit (4..kVelocityWindow)
  float max_dual = 100.0f;  // soft-constraint bound on each dual variable
  int sweeps = 20;          // Hildreth sweeps (clamped to 1..kSafetyFilterMaxSweeps)
  int recovery_cycles = 3;  // good cycles after a stop before filtering resumes
  float max_obstacle_coordinate = 50.0f;  // [m] |centre_i| beyond this is implausible
  float max_obstacle_radius = 1.0f;       // [m] radius in [0, this]
  float max_obstacle_speed = 10.0f;       // [m/s] the velocity estimate is limited to this
  float max_turn_rate = 40.0f;            // [rad/s] the fitted turn rate is limited to this
  // The planning mode (steps 4-7 replaced; docs/safety_filter.md, "Planning").
  int planner = 0;                  // 0 projection (steps 4-7), 1 crossing planner
  int plan_horizon = 15;            // [cycles] (1..kPlannerMaxHorizon)
  float plan_margin = 0.04f;        // [m] obstacle clearance a plan keeps
  float plan_margin_growth = 0.0f;  // [m/s] added to plan_margin per second of look-ahead
  int plan_warmup = 0;       // [samples] the plans hold zero, not the nominal, until the forecast
                             // holds this many (0: off)
  int forecast_window = 40;  // samples of the harmonic fit (8..kHarmonicMaxWindow)
  float forecast_rate_step = 1.0f;  // [rad/s] grid of the harmonic fit's rate
  int forecast_refine = 8;          // golden-section fits after the grid (below 2: none)
  int forecast_grid_every = 1;      // the rate grid at one arrival in this many (else warm start)
  float forecast_fold = 0.0f;       // [m] a line forecast through the target folded back at
                                    // this half-length or more (0: off)
  float forecast_centre_weight = 0.0f;  // [samples] the harmonic's centre drawn to the target
                                        // (0: off)
  float forecast_axial_ratio = 0.0f;    // the harmonic's axial rate / its rate (0: off)
  int forecast_min_backtest = 3;        // [arrivals] the back-test's shallowest fallback (1..3)
  float forecast_line_span = 0.0f;      // [s] the line over the samples this close to the newest
                                        // (0: off, the newest 8)
};

// The planner's seed of its escape directions (safety_filter_reset).
constexpr uint64_t kSafetyFilterPlannerSeed = 0x0AC1Eull;

// Caller-owned; safety_filter_reset() before the first cycle.
struct SafetyFilterState {
  float velocity[ur5e::kNumJoints];  // model of the robot's velocity (its ramped command) [rad/s]
  ObsState obs;                      // obstacle velocity estimator
  int good_cycles;                   // consecutive cycles without an input fault
  HarmonicForecastState forecast;    // planner 1: the observed centres
  CrossingPlannerState planner;      // planner 1: the last plan, the escapes' random stream
  Vec3<float> centres[kPlannerMaxHorizon + 1];  // planner 1: this cycle's forecast (scratch)
};

inline void safety_filter_reset(SafetyFilterState* s, const SafetyFilterConfig& config) {
  for (int j = 0; j < ur5e::kNumJoints; ++j) s->velocity[j] = 0.0f;
  obs_state_reset(&s->obs);
  s->good_cycles = config.recovery_cycles;  // no fault before the first cycle
  harmonic_forecast_reset(&s->forecast);
  crossing_planner_reset(&s->planner, kSafetyFilterPlannerSeed);
  for (int i = 0; i <= kPlannerMaxHorizon; ++i) s->centres[i] = Vec3<float>{0.0f, 0.0f, 0.0f};
}

struct SafetyFilterInputs {
  RawInputs raw;              // joints, target (planner 1 only), observed obstacle
  const float* qdot_nominal;  // the policy's command [rad/s] (6), nullptr if none
};

struct SafetyFilterOutput {
  float qdot[ur5e::kNumJoints];  // the command to send [rad/s], always finite
  uint32_t flags;                // SafetyFilterFlag bits
  bool acted;                    // the command differs from the nominal one
  int active_constraints;        // constraint rows this cycle
  float min_clearance;           // [m] smallest h_k to the predicted centre (1e9 if not computed)
  float max_violation;           // [m/s] largest row violation after the solve (0 if none)
};

namespace safety_filter_detail {

inline bool finite(float x) {
  return is_finite(x);
}

inline float clip(float x, float lo, float hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

// Least-squares quadratic through the newest n samples at times (i - (n - 1)) dt, i = 0 (oldest)
// .. n - 1 (newest): x(t) = c0 + c1 u + c2 u^2 with u = t / dt. Weights computed in double at
// compile time (the normal equations' inverse by cofactors), rounded once to float.
struct QuadFitWeights {
  float c0[kVelocityWindow], c1[kVelocityWindow], c2[kVelocityWindow];
};

constexpr QuadFitWeights quad_fit_weights(int n) {
  double m[5] = {0, 0, 0, 0, 0};  // sums of u^k
  for (int i = 0; i < n; ++i) {
    const double u = static_cast<double>(i - (n - 1));
    double pk = 1.0;
    for (int k = 0; k < 5; ++k) {
      m[k] += pk;
      pk *= u;
    }
  }
  const double a = m[0], b = m[1], c = m[2], e = m[3], f = m[4];  // [[a b c] [b c e] [c e f]]
  const double det = a * (c * f - e * e) - b * (b * f - c * e) + c * (b * e - c * c);
  const double inv[3][3] = {{(c * f - e * e) / det, (c * e - b * f) / det, (b * e - c * c) / det},
                            {(c * e - b * f) / det, (a * f - c * c) / det, (b * c - a * e) / det},
                            {(b * e - c * c) / det, (b * c - a * e) / det, (a * c - b * b) / det}};
  QuadFitWeights w{};
  for (int i = 0; i < n; ++i) {
    const double u = static_cast<double>(i - (n - 1));
    const double basis[3] = {1.0, u, u * u};
    double r[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int l = 0; l < 3; ++l) r[k] += inv[k][l] * basis[l];
    w.c0[i] = static_cast<float>(r[0]);
    w.c1[i] = static_cast<float>(r[1]);
    w.c2[i] = static_cast<float>(r[2]);
  }
  return w;
}

// Index n - kSafetyFilterMinFitWindow: the weights for a window of n samples.
constexpr QuadFitWeights kQuadFitWeights[kVelocityWindow - kSafetyFilterMinFitWindow + 1] = {
    quad_fit_weights(4), quad_fit_weights(5), quad_fit_weights(6), quad_fit_weights(7),
    quad_fit_weights(8)};
static_assert(kVelocityWindow == 8, "kQuadFitWeights lists windows 4..8");

// The obstacle now (step 4): with predictor 1 and fit_window samples the quadratic fit's position,
// velocity and acceleration at the newest sample; otherwise the observed centre, the estimator's
// slope `slope` and no acceleration.
inline void fit_obstacle(const ObsState& obs, const float centre[3], const float slope[3],
                         const SafetyFilterConfig& cfg, float pos[3], float vel[3], float acc[3]) {
  const int n = cfg.fit_window < kSafetyFilterMinFitWindow
                    ? kSafetyFilterMinFitWindow
                    : (cfg.fit_window > kVelocityWindow ? kVelocityWindow : cfg.fit_window);
  if (cfg.predictor != 1 || obs.history_len < n) {
    for (int a = 0; a < 3; ++a) {
      pos[a] = centre[a];
      vel[a] = slope[a];
      acc[a] = 0.0f;
    }
    return;
  }
  const QuadFitWeights& kW = kQuadFitWeights[n - kSafetyFilterMinFitWindow];
  for (int a = 0; a < 3; ++a) {
    float c0 = 0.0f, c1 = 0.0f, c2 = 0.0f;
    for (int i = 0; i < n; ++i) {
      const int idx = (obs.history_head - (n - 1) + i + kVelocityWindow) % kVelocityWindow;
      const float x = obs.centre_history[idx][a];
      c0 = c0 + kW.c0[i] * x;
      c1 = c1 + kW.c1[i] * x;
      c2 = c2 + kW.c2[i] * x;
    }
    pos[a] = c0;
    vel[a] = c1 / cfg.dt;
    acc[a] = (2.0f * c2) / (cfg.dt * cfg.dt);
  }
}

// Predicted centres at t_i = (i + 1) horizon_step (step 4). Predictor 0: pos + vel t. Predictor 1:
// constant speed change along the path and constant turn rate w = |a_normal| / |v| (at most
// max_turn_rate) in the plane of v and a: the arc pos + |v| (sin(w t) e_v + (1 - cos(w t)) e_n) / w
// + a_t t^2 / 2 e_v, sin and cos from det_sin_cos.
inline void predict_obstacle(const float pos[3], const float vel[3], const float acc[3],
                             const SafetyFilterConfig& cfg, int horizons, Vec3<float>* centres) {
  const Vec3<float> p{pos[0], pos[1], pos[2]}, v{vel[0], vel[1], vel[2]};
  const Vec3<float> a{acc[0], acc[1], acc[2]};
  const float speed = std::sqrt(norm_squared(v));
  Vec3<float> ev{0.0f, 0.0f, 0.0f}, en{0.0f, 0.0f, 0.0f};
  float at = 0.0f, w = 0.0f;
  if (speed > 1e-3f) {
    ev = (1.0f / speed) * v;
    at = dot(a, ev);
    const Vec3<float> an = a - at * ev;
    const float an_norm = std::sqrt(norm_squared(an));
    if (an_norm > 1e-6f) en = (1.0f / an_norm) * an;
    w = an_norm / speed;
    if (!(w <= cfg.max_turn_rate)) w = cfg.max_turn_rate;
  }
  for (int i = 0; i < horizons; ++i) {
    const float t = static_cast<float>(i + 1) * cfg.horizon_step;
    if (cfg.predictor != 1) {
      centres[i] = p + t * v;
      continue;
    }
    if (!(speed > 1e-3f)) {
      centres[i] = p + (0.5f * (t * t)) * a;
      continue;
    }
    float along = speed * t, side = 0.0f;
    if (w > 1e-3f) {
      float sh, ch;
      det_sin_cos(0.5f * (w * t), &sh, &ch);
      along = (speed * (2.0f * (sh * ch))) / w;
      side = (speed * (2.0f * (sh * sh))) / w;
    }
    centres[i] = (p + (along + 0.5f * (at * (t * t))) * ev) + side * en;
  }
}

// Rows a_i . u >= b_i (a_i in a[i][0..6)). The QP:
//   min 0.5 |u - r|^2 + max_dual sum_i max(0, b_i - a_i . u)  s.t.  lo <= u <= hi
// by Hildreth's dual coordinate ascent: u = clip(r + sum_i lambda_i a_i) (the box multipliers
// solved exactly after every row update), lambda_i in [0, max_dual]. Fixed `sweeps` sweeps over
// rows 0..n-1 in order. r must lie in the box. Returns the largest violation b_i - a_i . u (>= 0).
inline float solve_qp(int n, const float a[][ur5e::kNumJoints], const float* b, const float* r,
                      const float* lo, const float* hi, int sweeps, float max_dual,
                      float* u) noexcept {
  constexpr int kJ = ur5e::kNumJoints;
  float s[kJ];
  float lambda[kSafetyFilterMaxRows];
  float inv_norm2[kSafetyFilterMaxRows];
  for (int j = 0; j < kJ; ++j) {
    s[j] = r[j];
    u[j] = r[j];
  }
  for (int i = 0; i < n; ++i) {
    lambda[i] = 0.0f;
    float n2 = 0.0f;
    for (int j = 0; j < kJ; ++j) n2 = n2 + a[i][j] * a[i][j];
    inv_norm2[i] = 1.0f / (n2 + 1e-12f);
  }
  for (int it = 0; it < sweeps; ++it) {
    for (int i = 0; i < n; ++i) {
      float au = 0.0f;
      for (int j = 0; j < kJ; ++j) au = au + a[i][j] * u[j];
      const float next = clip(lambda[i] + (b[i] - au) * inv_norm2[i], 0.0f, max_dual);
      const float d = next - lambda[i];
      lambda[i] = next;
      for (int j = 0; j < kJ; ++j) {
        s[j] = s[j] + d * a[i][j];
        u[j] = clip(s[j], lo[j], hi[j]);
      }
    }
  }
  float worst = 0.0f;
  for (int i = 0; i < n; ++i) {
    float au = 0.0f;
    for (int j = 0; j < kJ; ++j) au = au + a[i][j] * u[j];
    const float v = b[i] - au;
    if (v > worst) worst = v;
  }
  return worst;
}

// The planning mode's forecast settings.
inline HarmonicForecastConfig forecast_config(const SafetyFilterConfig& cfg) {
  HarmonicForecastConfig fc;
  fc.window = cfg.forecast_window;
  fc.rate_step = cfg.forecast_rate_step;
  fc.refine = cfg.forecast_refine;
  fc.grid_every = cfg.forecast_grid_every;
  fc.fold_min = cfg.forecast_fold;
  fc.centre_weight = cfg.forecast_centre_weight;
  fc.axial_ratio = cfg.forecast_axial_ratio;
  fc.min_backtest = cfg.forecast_min_backtest;
  fc.line_span = cfg.forecast_line_span;
  return fc;
}

// The planning mode's steps 4-7: forecast, then the crossing planner.
inline void plan(const SafetyFilterConfig& cfg, SafetyFilterState* st, const RawInputs& raw,
                 const float nominal[ur5e::kNumJoints], SafetyFilterOutput* out) {
  CrossingPlannerConfig pc;
  pc.dt = cfg.dt;
  pc.max_speed = cfg.max_speed;
  pc.max_accel = cfg.max_accel;
  pc.horizon = cfg.plan_horizon < 1 ? 1
                                    : (cfg.plan_horizon > kPlannerMaxHorizon ? kPlannerMaxHorizon
                                                                             : cfg.plan_horizon);
  pc.margin = cfg.plan_margin;
  pc.margin_growth = cfg.plan_margin_growth;
  Vec3<float>* centres = st->centres;  // from now: the measurement may be older
  for (int i = 0; i <= pc.horizon; ++i) {
    float c[3];
    harmonic_forecast_at(st->forecast, static_cast<float>(i) * cfg.dt, c);
    centres[i] = Vec3<float>{c[0], c[1], c[2]};
  }
  // The warm-up: a forecast of a few samples (a line through noisy or late measurements) may be
  // far off, so until it holds plan_warmup the robot is brought to rest and waits (the planner
  // may still retreat or escape); the policy's command is planned from then on.
  const float zero[ur5e::kNumJoints] = {0, 0, 0, 0, 0, 0};
  const bool warming = st->forecast.count < cfg.plan_warmup;
  const CrossingPlannerInputs in{raw.q,      st->velocity,        warming ? zero : nominal,
                                 raw.target, raw.obstacle_radius, centres};
  const CrossingPlannerOutput po = crossing_planner_step(pc, &st->planner, in);
  bool changed = po.acted;  // without the warm-up po.qdot is the nominal unless po.acted
  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    out->qdot[j] = po.qdot[j];
    changed = changed || !(po.qdot[j] == nominal[j]);
  }
  out->active_constraints = po.plans - 1;  // backup plans tried
  if (po.plans > 1) out->flags |= kSfActive;
  if (changed) {
    out->flags |= kSfActed;
    out->acted = true;
  }
}

// Steps 4-7 of the projection mode: the rows at the predicted centres and the QP (see the top of
// the file). `vo` is the estimator's slope of this cycle.
inline void project(const SafetyFilterConfig& cfg, const SafetyFilterState* st,
                    const RawInputs& raw, const float vo[3], const float nominal[ur5e::kNumJoints],
                    SafetyFilterOutput* out) {
  constexpr int kJ = ur5e::kNumJoints;
  const float max_delta = cfg.max_accel * cfg.dt;
  // Step 4: position, velocity and acceleration of the obstacle now.
  float pos[3], vel[3], acc[3];
  fit_obstacle(st->obs, raw.obstacle_centre, vo, cfg, pos, vel, acc);
  const float speed2 = (vel[0] * vel[0] + vel[1] * vel[1]) + vel[2] * vel[2];
  const float max2 = cfg.max_obstacle_speed * cfg.max_obstacle_speed;
  if (!(speed2 <= max2)) {
    const float scale = cfg.max_obstacle_speed / std::sqrt(speed2);
    for (int a = 0; a < 3; ++a) vel[a] = vel[a] * scale;
    out->flags |= kSfObstacleSpeedCut;
  }
  const int horizons =
      cfg.horizons < 1
          ? 1
          : (cfg.horizons > kSafetyFilterMaxHorizons ? kSafetyFilterMaxHorizons : cfg.horizons);
  Vec3<float> centres[kSafetyFilterMaxHorizons];
  predict_obstacle(pos, vel, acc, cfg, horizons, centres);

  // Step 5 (before the rows: r selects each capsule's binding horizon).
  float lo[kJ], hi[kJ], r[kJ];
  for (int j = 0; j < kJ; ++j) {
    const float v = st->velocity[j];
    lo[j] = v - max_delta;
    hi[j] = v + max_delta;
    if (lo[j] < -cfg.max_speed) lo[j] = -cfg.max_speed;
    if (hi[j] > cfg.max_speed) hi[j] = cfg.max_speed;
    if (lo[j] > hi[j]) lo[j] = hi[j];  // only with a velocity model beyond max_speed
    r[j] = clip(nominal[j], lo[j], hi[j]);
  }

  // Step 6.
  Frame<float> frame[ur5e::kNumLinks];
  link_frames(raw.q, frame);
  Segment<float> segs[ur5e::kNumCapsules];
  capsule_segments(frame, segs);  // all at once: the unrolled float path (robot_geometry.hpp)
  float rows[kSafetyFilterMaxRows][kJ];
  float bounds[kSafetyFilterMaxRows];
  int n = 0;
  for (int k = 0; k < ur5e::kNumCapsules; ++k) {
    const ur5e::Capsule& cap = ur5e::kCapsules[k];
    if (cap.link == 0) continue;  // the base cannot move away
    const Segment<float>& seg = segs[k];
    const Vec3<float> ab = seg.b - seg.a;
    const float len2 = norm_squared(ab);
    bool have = false;
    float worst = 0.0f;
    for (int i = 0; i < horizons; ++i) {
      const Vec3<float>& c = centres[i];
      float t = 0.0f;
      if (len2 > 0.0f) t = clamp01(dot(c - seg.a, ab) / len2);
      const Vec3<float> p = seg.a + t * ab;
      const Vec3<float> d = p - c;
      const float dist = std::sqrt(norm_squared(d));
      const float h = (dist - static_cast<float>(cap.radius)) - raw.obstacle_radius;
      if (h < out->min_clearance) out->min_clearance = h;
      if (!(h < cfg.activation_distance)) continue;
      // Centre on the axis: no direction is better than another, push up.
      const Vec3<float> nrm = dist > 1e-6f ? (1.0f / dist) * d : Vec3<float>{0.0f, 0.0f, 1.0f};
      float g[kJ];
      float g1 = 0.0f, gv = 0.0f, gr = 0.0f;
      for (int j = 0; j < kJ; ++j) {
        g[j] = 0.0f;
        if (j < cap.link) g[j] = dot(nrm, cross(axis(frame[j], 2), p - frame[j].p));
        g1 = g1 + (g[j] < 0.0f ? -g[j] : g[j]);
        gv = gv + g[j] * st->velocity[j];
        gr = gr + g[j] * r[j];
      }
      // h(t) = h + g.v min(t, lag) + g.u (t - lag) + escape credit >= margin
      const float ti = static_cast<float>(i + 1) * cfg.horizon_step;
      const float held = ti > cfg.lag ? ti - cfg.lag : 1e-4f;
      const float moved = ti < cfg.lag ? ti : cfg.lag;
      const float late = ti > cfg.dt ? ti - cfg.dt : 0.0f;
      const float credit = ((0.5f * cfg.escape) * (cfg.max_accel * g1)) * (late * late);
      const float bound = (((cfg.margin - h) - gv * moved) - credit) / held;
      const float violation = bound - gr;
      if (have && !(violation > worst)) continue;
      have = true;
      worst = violation;
      for (int j = 0; j < kJ; ++j) rows[n][j] = g[j];
      bounds[n] = bound;
    }
    if (have) ++n;
  }
  out->active_constraints = n;
  if (n > 0) out->flags |= kSfActive;

  bool violated = false;
  for (int i = 0; i < n; ++i) {
    float ar = 0.0f;
    for (int j = 0; j < kJ; ++j) ar = ar + rows[i][j] * r[j];
    violated = violated || ar < bounds[i];
  }
  for (int j = 0; j < kJ; ++j) out->qdot[j] = nominal[j];
  if (violated) {  // Step 7.
    const int sweeps =
        cfg.sweeps < 1
            ? 1
            : (cfg.sweeps > kSafetyFilterMaxSweeps ? kSafetyFilterMaxSweeps : cfg.sweeps);
    out->max_violation = solve_qp(n, rows, bounds, r, lo, hi, sweeps, cfg.max_dual, out->qdot);
    if (out->max_violation > 1e-3f) out->flags |= kSfInfeasible;
    out->flags |= kSfActed;
    out->acted = true;
  }
}

}  // namespace safety_filter_detail

// One cycle. Never fails; see the steps at the top of the file.
inline SafetyFilterOutput safety_filter_step(const SafetyFilterConfig& cfg, SafetyFilterState* st,
                                             const SafetyFilterInputs& in) {
  using safety_filter_detail::clip;
  using safety_filter_detail::finite;
  constexpr int kJ = ur5e::kNumJoints;
  SafetyFilterOutput out;
  out.flags = 0;
  out.acted = false;
  out.active_constraints = 0;
  out.min_clearance = 1e9f;
  out.max_violation = 0.0f;
  const float max_delta = cfg.max_accel * cfg.dt;

  // Step 1.
  for (int j = 0; j < kJ; ++j) {
    if (!(st->velocity[j] >= -cfg.max_speed && st->velocity[j] <= cfg.max_speed)) {
      for (int k = 0; k < kJ; ++k) st->velocity[k] = 0.0f;
      out.flags |= kSfStateReset;
      break;
    }
  }

  // Step 2.
  const RawInputs& raw = in.raw;
  for (int j = 0; j < kJ; ++j)
    if (!(raw.q[j] >= static_cast<float>(ur5e::kJointLower[j]) &&
          raw.q[j] <= static_cast<float>(ur5e::kJointUpper[j])))
      out.flags |= kSfJointInvalid;  // NaN fails both comparisons
  for (int a = 0; a < 3; ++a)
    if (!(raw.obstacle_centre[a] >= -cfg.max_obstacle_coordinate &&
          raw.obstacle_centre[a] <= cfg.max_obstacle_coordinate))
      out.flags |= kSfObstacleInvalid;
  if (!(raw.obstacle_radius >= 0.0f && raw.obstacle_radius <= cfg.max_obstacle_radius))
    out.flags |= kSfObstacleInvalid;
  if (cfg.planner != 0)
    for (int a = 0; a < 3; ++a)
      if (!(raw.target[a] >= -cfg.max_obstacle_coordinate &&
            raw.target[a] <= cfg.max_obstacle_coordinate))
        out.flags |= kSfTargetInvalid;
  float nominal[kJ] = {0, 0, 0, 0, 0, 0};
  if (!in.qdot_nominal) {
    out.flags |= kSfNominalInvalid;
  } else {
    for (int j = 0; j < kJ; ++j) {
      nominal[j] = in.qdot_nominal[j];
      if (!finite(nominal[j])) {
        out.flags |= kSfNominalInvalid;
      } else if (nominal[j] > cfg.max_speed || nominal[j] < -cfg.max_speed) {
        nominal[j] = clip(nominal[j], -cfg.max_speed, cfg.max_speed);
        out.flags |= kSfNominalClipped;
      }
    }
  }

  bool stop = false;
  if (out.flags & (kSfJointInvalid | kSfObstacleInvalid | kSfNominalInvalid | kSfTargetInvalid)) {
    stop = true;
    st->good_cycles = 0;
    obs_state_reset(&st->obs);  // a slope across the fault would be wrong
    harmonic_forecast_reset(&st->forecast);
    st->planner.plan_len = 0;
  } else {
    // Step 4 (before step 3, so the estimator refills while recovering).
    float vo[3];
    obs_update_velocity(&st->obs, raw.obstacle_centre, vo);
    if (cfg.planner != 0)  // at its capture time: the measurement is obstacle_age old
      harmonic_forecast_add(safety_filter_detail::forecast_config(cfg), &st->forecast,
                            raw.obstacle_centre, cfg.dt, raw.obstacle_age, raw.obstacle_new != 0,
                            raw.target);
    if (st->good_cycles < cfg.recovery_cycles) {  // Step 3.
      ++st->good_cycles;
      out.flags |= kSfRecovering;
      stop = true;
    } else if (cfg.planner == 1) {  // Steps 4-7 of the planning mode.
      safety_filter_detail::plan(cfg, st, raw, nominal, &out);
    } else {  // Steps 4-7.
      safety_filter_detail::project(cfg, st, raw, vo, nominal, &out);
    }
  }

  if (stop) {  // a ramp to a stop from the velocity model
    out.flags |= kSfStop;
    out.acted = true;
    for (int j = 0; j < kJ; ++j) {
      const float v = st->velocity[j];
      out.qdot[j] = v - clip(v, -max_delta, max_delta);
    }
  }

  // Step 8.
  for (int j = 0; j < kJ; ++j) {
    if (!finite(out.qdot[j])) out.qdot[j] = 0.0f;  // unreachable with a finite config
    const float v = st->velocity[j];
    float next = clip(out.qdot[j], v - max_delta, v + max_delta);
    next = clip(next, -cfg.max_speed, cfg.max_speed);
    st->velocity[j] = finite(next) ? next : 0.0f;
  }
  return out;
}

}  // namespace evade
EVADE_STRICT_FP_END
