// The predictive safety filter (runtime/safety_filter.hpp, docs/safety_filter.md): pass-through,
// the barrier condition after the solve, the QP solution against brute force, a closed loop
// against an approaching obstacle, garbage inputs, determinism.
#include "evade/runtime/safety_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace evade {
namespace {

constexpr int kJ = ur5e::kNumJoints;
const float kHome[kJ] = {2.54f, -1.57f, 1.57f, -1.57f, -1.57f, 0.0f};

RawInputs inputs_at(const float q[kJ], float cx, float cy, float cz, float radius) {
  RawInputs raw{};
  for (int j = 0; j < kJ; ++j) raw.q[j] = q[j];
  raw.target[0] = 0.5f;
  raw.target[1] = -0.3f;
  raw.target[2] = 0.3f;
  raw.obstacle_centre[0] = cx;
  raw.obstacle_centre[1] = cy;
  raw.obstacle_centre[2] = cz;
  raw.obstacle_radius = radius;
  raw.obstacle_new = 1;  // a fresh measurement every cycle (ideal perception)
  return raw;
}

// Capsule k's closest point, normal and g = J^T n for obstacle centre c, in double (an
// independent computation of the filter's step 5).
struct RowD {
  double h, g[kJ], n[3];
};
RowD row_double(const float qf[kJ], int k, const double c[3], double radius) {
  double q[kJ];
  for (int j = 0; j < kJ; ++j) q[j] = qf[j];
  Frame<double> frame[ur5e::kNumLinks];
  link_frames(q, frame);
  const Segment<double> seg = capsule_segment(frame, k);
  const Vec3<double> ab = seg.b - seg.a, cc{c[0], c[1], c[2]};
  const double t = clamp01(dot(cc - seg.a, ab) / norm_squared(ab));
  const Vec3<double> p = seg.a + t * ab, d = p - cc;
  const double dist = std::sqrt(norm_squared(d));
  RowD r;
  r.h = dist - ur5e::kCapsules[k].radius - radius;
  const Vec3<double> n = (1.0 / dist) * d;
  r.n[0] = n.x, r.n[1] = n.y, r.n[2] = n.z;
  double J[3][kJ];
  point_jacobian(frame, ur5e::kCapsules[k].link, p, J);
  for (int j = 0; j < kJ; ++j) r.g[j] = n.x * J[0][j] + n.y * J[1][j] + n.z * J[2][j];
  return r;
}

SafetyFilterOutput run_steps(const SafetyFilterConfig& cfg, SafetyFilterState* st,
                             const RawInputs& raw, const float* nominal) {
  SafetyFilterInputs in{raw, nominal};
  return safety_filter_step(cfg, st, in);
}

TEST(SafetyFilter, FarAwayPassesTheNominalCommandBitForBit) {
  SafetyFilterConfig cfg;
  SafetyFilterState st;
  safety_filter_reset(&st, cfg);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> uq(-3.0f, 3.0f), uv(-3.14f, 3.14f);
  for (int i = 0; i < 2000; ++i) {
    float q[kJ], nominal[kJ];
    for (int j = 0; j < kJ; ++j) {
      q[j] = uq(rng);
      nominal[j] = uv(rng);
    }
    const RawInputs raw = inputs_at(q, 5.0f, 5.0f, 5.0f, 0.08f);  // > 4 m from any link
    const SafetyFilterOutput out = run_steps(cfg, &st, raw, nominal);
    ASSERT_EQ(std::memcmp(out.qdot, nominal, sizeof nominal), 0) << "cycle " << i;
    EXPECT_FALSE(out.acted);
    EXPECT_EQ(out.active_constraints, 0);
    EXPECT_EQ(out.flags & kSfActed, 0u);
    EXPECT_GT(out.min_clearance, 3.0f);
  }
}

// The planning mode: near the start pose, with a far obstacle and a command the held plan can
// follow (inside the benchmark's box, clear of itself), the nominal command bit for bit.
TEST(SafetyFilter, PlanningModeFarAwayPassesTheNominalCommandBitForBit) {
  SafetyFilterConfig cfg;
  cfg.planner = 1;
  SafetyFilterState st;
  safety_filter_reset(&st, cfg);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> uq(-0.2f, 0.2f), uv(-0.3f, 0.3f);
  for (int i = 0; i < 200; ++i) {
    float q[kJ], nominal[kJ];
    for (int j = 0; j < kJ; ++j) {
      q[j] = kHome[j] + uq(rng);
      nominal[j] = uv(rng);
    }
    const RawInputs raw = inputs_at(q, 5.0f, 5.0f, 5.0f, 0.08f);
    const SafetyFilterOutput out = run_steps(cfg, &st, raw, nominal);
    ASSERT_EQ(std::memcmp(out.qdot, nominal, sizeof nominal), 0) << "cycle " << i;
    EXPECT_FALSE(out.acted);
    EXPECT_EQ(out.active_constraints, 0);  // no backup plan tried
  }
}

// The planning mode's warm-up: until the forecast holds plan_warmup samples the plans start from
// a zero command, so with a far obstacle the output is zero (acted, since the nominal differs);
// from the plan_warmup-th measurement on it is the nominal command bit for bit. A cycle without
// a new measurement does not count.
TEST(SafetyFilter, PlanningModeWarmUpHoldsTheArmUntilTheForecastHasItsSamples) {
  SafetyFilterConfig cfg;
  cfg.planner = 1;
  cfg.plan_warmup = 6;
  SafetyFilterState st;
  safety_filter_reset(&st, cfg);
  const float nominal[kJ] = {0.2f, -0.1f, 0.15f, 0.1f, -0.2f, 0.25f};
  int measurements = 0;
  for (int i = 0; i < 12; ++i) {
    RawInputs raw = inputs_at(kHome, 5.0f, 5.0f, 5.0f, 0.08f);
    raw.obstacle_new = i == 3 ? 0 : 1;  // cycle 3 repeats cycle 2's measurement
    raw.obstacle_age = i == 3 ? 0.01f : 0.0f;
    measurements += raw.obstacle_new;
    const SafetyFilterOutput out = run_steps(cfg, &st, raw, nominal);
    if (measurements < cfg.plan_warmup) {
      for (int j = 0; j < kJ; ++j) EXPECT_EQ(out.qdot[j], 0.0f) << "cycle " << i;
      EXPECT_TRUE(out.acted) << "cycle " << i;
      EXPECT_NE(out.flags & kSfActed, 0u) << "cycle " << i;
    } else {
      EXPECT_EQ(std::memcmp(out.qdot, nominal, sizeof nominal), 0) << "cycle " << i;
      EXPECT_FALSE(out.acted) << "cycle " << i;
    }
  }
  EXPECT_EQ(measurements, 11);
}

// A link moving away from a near obstacle needs no change: rows exist but r satisfies them.
TEST(SafetyFilter, NearButMovingAwayPassesBitForBit) {
  SafetyFilterConfig cfg;
  SafetyFilterState st;
  safety_filter_reset(&st, cfg);
  // The forearm's closest point, then an obstacle 4 cm off its surface along -z.
  Frame<float> frame[ur5e::kNumLinks];
  link_frames(kHome, frame);
  const Segment<float> seg = capsule_segment(frame, 4);
  const Vec3<float> mid = 0.5f * (seg.a + seg.b);
  const float r = 0.05f, gap = 0.04f;
  const float cz = mid.z - static_cast<float>(ur5e::kCapsules[4].radius) - r - gap;
  const RawInputs raw = inputs_at(kHome, mid.x, mid.y, cz, r);
  const double c[3] = {mid.x, mid.y, cz};
  const RowD row = row_double(kHome, 4, c, r);
  // Nominal: move the forearm away (along +g), within the reachable box from rest.
  float nominal[kJ];
  double gn = 0;
  for (int j = 0; j < kJ; ++j) gn += row.g[j] * row.g[j];
  for (int j = 0; j < kJ; ++j) nominal[j] = static_cast<float>(0.3 * row.g[j] / std::sqrt(gn));
  const SafetyFilterOutput out = run_steps(cfg, &st, raw, nominal);
  EXPECT_GT(out.active_constraints, 0);
  EXPECT_FALSE(out.acted);
  EXPECT_EQ(std::memcmp(out.qdot, nominal, sizeof nominal), 0);
}

// Head-on: an obstacle approaching the forearm at constant speed (exact samples, so both
// predictors give the same straight-line prediction) while the nominal command drives the forearm
// into it. After every feasible solve the command meets each row of step 6, recomputed in double:
// the predicted clearance at every t_i within the activation distance stays >= margin.
TEST(SafetyFilter, HeadOnApproachMeetsTheBarrierConditionAfterTheSolve) {
  SafetyFilterConfig cfg;
  cfg.sweeps = kSafetyFilterMaxSweeps;
  cfg.horizons = 3;
  cfg.escape = 0.5f;
  SafetyFilterState st;
  safety_filter_reset(&st, cfg);
  Frame<float> frame[ur5e::kNumLinks];
  link_frames(kHome, frame);
  const Segment<float> seg = capsule_segment(frame, 4);
  const Vec3<float> mid = 0.5f * (seg.a + seg.b);
  const float r = 0.05f, speed = 0.3f;  // approaches from below along +z
  float nominal[kJ];
  {
    const double c[3] = {mid.x, mid.y, mid.z - 0.3};
    const RowD row = row_double(kHome, 4, c, r);  // n points from the obstacle to the arm: +z
    double gn = 0;
    for (int j = 0; j < kJ; ++j) gn += row.g[j] * row.g[j];
    for (int j = 0; j < kJ; ++j) nominal[j] = static_cast<float>(-0.3 * row.g[j] / std::sqrt(gn));
  }
  float q[kJ];
  for (int j = 0; j < kJ; ++j) q[j] = kHome[j];
  int solved = 0, checked = 0;
  for (int i = 0; i < 90; ++i) {
    const float cz = (mid.z - 0.3f) + speed * cfg.dt * static_cast<float>(i);
    const float v_before[kJ] = {st.velocity[0], st.velocity[1], st.velocity[2],
                                st.velocity[3], st.velocity[4], st.velocity[5]};
    const RawInputs raw = inputs_at(q, mid.x, mid.y, cz, r);
    const SafetyFilterOutput out = run_steps(cfg, &st, raw, nominal);
    float q_before[kJ];
    for (int j = 0; j < kJ; ++j) {
      q_before[j] = q[j];
      q[j] = q[j] + st.velocity[j] * cfg.dt;  // the robot follows the velocity model
    }
    if (!out.acted || (out.flags & kSfInfeasible) || i < kVelocityWindow) continue;
    ++solved;
    for (int k = 1; k < ur5e::kNumCapsules; ++k) {
      for (int h = 1; h <= cfg.horizons; ++h) {
        const double t = h * double(cfg.horizon_step);
        const double c[3] = {mid.x, mid.y, cz + speed * t};
        const RowD row = row_double(q_before, k, c, r);
        if (row.h >= cfg.activation_distance) continue;
        double gv = 0, gu = 0, g1 = 0;
        for (int j = 0; j < kJ; ++j) {
          gv += row.g[j] * v_before[j];
          gu += row.g[j] * out.qdot[j];
          g1 += std::fabs(row.g[j]);
        }
        const double late = t > cfg.dt ? t - cfg.dt : 0.0;
        const double credit = 0.5 * cfg.escape * cfg.max_accel * g1 * late * late;
        const double predicted =
            row.h + gv * std::min(t, double(cfg.lag)) + gu * (t - cfg.lag) + credit;
        // Only the binding t_i of each capsule is a row; the others hold with the solution too
        // here (a straight approach), within float rounding.
        EXPECT_GE(predicted, cfg.margin - 1e-4) << "cycle " << i << " capsule " << k << " t " << t;
        ++checked;
      }
    }
  }
  EXPECT_GT(solved, 5);  // the case really exercised the solver
  EXPECT_GT(checked, 10);
}

// Closed loop on the velocity model: a zero nominal command, an obstacle sweeping into the
// forearm at 0.6 m/s. Unfiltered the arm is hit; filtered it keeps clear.
TEST(SafetyFilter, ClosedLoopKeepsAnApproachingObstacleOff) {
  for (const int mode : {-1, 0, 1}) {  // unfiltered, projection, planning
    const bool filtered = mode >= 0;
    SafetyFilterConfig cfg;
    cfg.planner = mode > 0 ? 1 : 0;
    SafetyFilterState st;
    safety_filter_reset(&st, cfg);
    float q[kJ];
    for (int j = 0; j < kJ; ++j) q[j] = kHome[j];
    Frame<float> frame[ur5e::kNumLinks];
    link_frames(q, frame);
    const Segment<float> seg = capsule_segment(frame, 4);
    const Vec3<float> mid = 0.5f * (seg.a + seg.b);
    const float r = 0.06f;
    const float nominal[kJ] = {0, 0, 0, 0, 0, 0};
    double min_h = 1e9;
    for (int i = 0; i < 80; ++i) {
      const float cz = (mid.z - 0.3f) + 0.6f * cfg.dt * static_cast<float>(i);
      const RawInputs raw = inputs_at(q, mid.x, mid.y, cz, r);
      float u[kJ] = {0, 0, 0, 0, 0, 0};
      if (filtered) {
        const SafetyFilterOutput out = run_steps(cfg, &st, raw, nominal);
        for (int j = 0; j < kJ; ++j) u[j] = st.velocity[j];
        (void)out;
      }
      for (int j = 0; j < kJ; ++j) q[j] = q[j] + u[j] * cfg.dt;
      const double c[3] = {mid.x, mid.y, cz + 0.6 * cfg.dt};
      for (int k = 1; k < ur5e::kNumCapsules; ++k) {
        const double h = row_double(q, k, c, r).h;
        if (h < min_h) min_h = h;
      }
    }
    if (filtered) {
      EXPECT_GT(min_h, 0.0);
    } else {
      EXPECT_LT(min_h, 0.0);
    }
  }
}

// Brute force: the QP optimum is one of the candidates "rows in S tight, joints in F at a
// bound, the rest free"; the best primal-feasible candidate is the optimum.
bool solve_small(int n, double* m, double* rhs) {  // Gaussian elimination, n <= 3
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::fabs(m[r * n + c]) > std::fabs(m[p * n + c])) p = r;
    if (std::fabs(m[p * n + c]) < 1e-12) return false;
    for (int k = 0; k < n; ++k) std::swap(m[c * n + k], m[p * n + k]);
    std::swap(rhs[c], rhs[p]);
    for (int r = 0; r < n; ++r) {
      if (r == c) continue;
      const double f = m[r * n + c] / m[c * n + c];
      for (int k = 0; k < n; ++k) m[r * n + k] -= f * m[c * n + k];
      rhs[r] -= f * rhs[c];
    }
  }
  for (int c = 0; c < n; ++c) rhs[c] /= m[c * n + c];
  return true;
}

double brute_force(int n, const float a[][kJ], const float* b, const float* r, const float* lo,
                   const float* hi, double u_best[kJ]) {
  double best = 1e300;
  int box_states = 1;
  for (int j = 0; j < kJ; ++j) box_states *= 3;
  for (int set = 0; set < (1 << n); ++set) {
    int rows[3], m = 0;
    for (int i = 0; i < n; ++i)
      if (set & (1 << i)) rows[m++] = i;
    for (int bs = 0; bs < box_states; ++bs) {
      int state[kJ], code = bs;
      for (int j = 0; j < kJ; ++j) {
        state[j] = code % 3;  // 0 free, 1 at lo, 2 at hi
        code /= 3;
      }
      double u[kJ];
      for (int j = 0; j < kJ; ++j) u[j] = state[j] == 0 ? r[j] : (state[j] == 1 ? lo[j] : hi[j]);
      if (m > 0) {
        double gram[9] = {}, rhs[3];
        for (int p = 0; p < m; ++p) {
          double au = 0;
          for (int j = 0; j < kJ; ++j) au += a[rows[p]][j] * u[j];
          rhs[p] = b[rows[p]] - au;
          for (int q2 = 0; q2 < m; ++q2)
            for (int j = 0; j < kJ; ++j)
              if (state[j] == 0) gram[p * m + q2] += double(a[rows[p]][j]) * a[rows[q2]][j];
        }
        if (!solve_small(m, gram, rhs)) continue;
        for (int p = 0; p < m; ++p)
          for (int j = 0; j < kJ; ++j)
            if (state[j] == 0) u[j] += rhs[p] * a[rows[p]][j];
      }
      bool ok = true;
      for (int j = 0; j < kJ; ++j) ok = ok && u[j] >= lo[j] - 1e-9 && u[j] <= hi[j] + 1e-9;
      for (int i = 0; i < n && ok; ++i) {
        double au = 0;
        for (int j = 0; j < kJ; ++j) au += a[i][j] * u[j];
        ok = au >= b[i] - 1e-9;
      }
      if (!ok) continue;
      double f = 0;
      for (int j = 0; j < kJ; ++j) f += (u[j] - r[j]) * (u[j] - r[j]);
      if (f < best) {
        best = f;
        for (int j = 0; j < kJ; ++j) u_best[j] = u[j];
      }
    }
  }
  return best;
}

TEST(SafetyFilter, QpSolutionMatchesBruteForceOnRandomFeasibleCases) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> ug(-0.5f, 0.5f), uv(-1.0f, 1.0f), u01(0.0f, 1.0f);
  int compared = 0;
  for (int c = 0; c < 300; ++c) {
    const int n = 1 + c % 3;
    float a[kSafetyFilterMaxRows][kJ], b[kSafetyFilterMaxRows], r[kJ], lo[kJ], hi[kJ], x[kJ];
    for (int j = 0; j < kJ; ++j) {
      const float v = uv(rng);
      lo[j] = v - 0.4f;
      hi[j] = v + 0.4f;
      r[j] = lo[j] + 0.8f * u01(rng);
      x[j] = lo[j] + 0.8f * u01(rng);  // a feasible point
    }
    for (int i = 0; i < n; ++i) {
      float ax = 0;
      for (int j = 0; j < kJ; ++j) {
        a[i][j] = ug(rng);
        ax += a[i][j] * x[j];
      }
      b[i] = ax - 0.05f * u01(rng);
    }
    double ref[kJ];
    const double f_ref = brute_force(n, a, b, r, lo, hi, ref);
    ASSERT_LT(f_ref, 1e299);
    float u[kJ];
    const float viol =
        safety_filter_detail::solve_qp(n, a, b, r, lo, hi, kSafetyFilterMaxSweeps, 1e4f, u);
    double f = 0;
    for (int j = 0; j < kJ; ++j) {
      EXPECT_GE(u[j], lo[j]);
      EXPECT_LE(u[j], hi[j]);
      f += (u[j] - r[j]) * (u[j] - r[j]);
    }
    // Hildreth converges linearly; 64 sweeps get within a few 1e-3 rad/s of the optimum.
    EXPECT_LT(viol, 5e-3f) << "case " << c;
    EXPECT_NEAR(std::sqrt(f), std::sqrt(f_ref), 2e-2) << "case " << c;
    for (int j = 0; j < kJ; ++j) EXPECT_NEAR(u[j], ref[j], 3e-2) << "case " << c << " joint " << j;
    ++compared;
  }
  EXPECT_EQ(compared, 300);
}

// Infeasible (the obstacle closes faster than the robot can escape): a finite command in the
// reachable box that moves the robot away harder than the nominal one.
TEST(SafetyFilter, InfeasibleCaseGivesTheBestEscapeInTheBox) {
  SafetyFilterConfig cfg;
  SafetyFilterState st;
  safety_filter_reset(&st, cfg);
  Frame<float> frame[ur5e::kNumLinks];
  link_frames(kHome, frame);
  const Segment<float> seg = capsule_segment(frame, 4);
  const Vec3<float> mid = 0.5f * (seg.a + seg.b);
  const float r = 0.06f, v = 4.0f;
  const float nominal[kJ] = {0, 0, 0, 0, 0, 0};
  SafetyFilterOutput out{};
  for (int i = 0; i < 8; ++i) {  // fills the velocity estimator: 4 m/s along +z
    const float cz = (mid.z - 0.14f) - v * cfg.dt * static_cast<float>(7 - i);
    for (int j = 0; j < kJ; ++j) st.velocity[j] = 0.0f;
    out = run_steps(cfg, &st, inputs_at(kHome, mid.x, mid.y, cz, r), nominal);
  }
  ASSERT_TRUE(out.flags & kSfInfeasible);
  const double c[3] = {mid.x, mid.y, mid.z - 0.14};
  const RowD row = row_double(kHome, 4, c, r);
  double gu = 0;
  for (int j = 0; j < kJ; ++j) {
    ASSERT_TRUE(std::isfinite(out.qdot[j]));
    EXPECT_LE(std::fabs(out.qdot[j]), cfg.max_accel * cfg.dt * 1.0001f);
    gu += row.g[j] * out.qdot[j];
  }
  EXPECT_GT(gu, 0.05);  // moving away at > 5 cm/s after one cycle of ramp
}

uint32_t random_bits(std::mt19937& rng) {
  return static_cast<uint32_t>(rng());
}

float garbage(std::mt19937& rng) {
  const uint32_t kind = rng() % 6;
  if (kind == 0) return std::numeric_limits<float>::quiet_NaN();
  if (kind == 1) return std::numeric_limits<float>::infinity();
  if (kind == 2) return -std::numeric_limits<float>::infinity();
  if (kind == 3) return std::uniform_real_distribution<float>(-1.0f, 1.0f)(rng);
  float f;
  const uint32_t u = random_bits(rng);
  std::memcpy(&f, &u, sizeof f);
  return f;
}

// Both modes: the projection (planner 0) and the planning mode (planner 1, which also reads the
// target).
TEST(SafetyFilter, RandomGarbageGivesAFiniteCommandThatRampsToAStop) {
  for (int planner : {0, 1}) {
    SafetyFilterConfig cfg;
    cfg.planner = planner;
    SafetyFilterState st;
    safety_filter_reset(&st, cfg);
    std::mt19937 rng(99);
    const float max_delta = cfg.max_accel * cfg.dt;
    int stops = 0;
    const int cycles = planner ? 5000 : 20000;
    for (int i = 0; i < cycles; ++i) {
      RawInputs raw = inputs_at(kHome, 0.4f, -0.15f, 0.45f, 0.06f);
      float nominal[kJ] = {1.0f, -1.0f, 0.5f, 2.0f, -3.0f, 0.1f};
      // Corrupt a random subset of the inputs, sometimes the state, sometimes drop the command.
      float* fields[] = {&raw.q[0],
                         &raw.q[1],
                         &raw.q[2],
                         &raw.q[3],
                         &raw.q[4],
                         &raw.q[5],
                         &raw.obstacle_centre[0],
                         &raw.obstacle_centre[1],
                         &raw.obstacle_centre[2],
                         &raw.obstacle_radius,
                         &nominal[0],
                         &nominal[1],
                         &nominal[2],
                         &nominal[3],
                         &nominal[4],
                         &nominal[5],
                         &raw.target[0],
                         &raw.target[1],
                         &raw.target[2]};
      const int hits = 1 + static_cast<int>(rng() % 3);
      for (int h = 0; h < hits; ++h) *fields[rng() % 19] = garbage(rng);
      if (rng() % 50 == 0) st.velocity[rng() % kJ] = garbage(rng);
      const bool missing = rng() % 20 == 0;
      float before[kJ];
      for (int j = 0; j < kJ; ++j)
        before[j] = std::fabs(st.velocity[j]) <= cfg.max_speed ? st.velocity[j] : 0.0f;
      SafetyFilterInputs in{raw, missing ? nullptr : nominal};
      const SafetyFilterOutput out = safety_filter_step(cfg, &st, in);
      for (int j = 0; j < kJ; ++j) {
        ASSERT_TRUE(std::isfinite(out.qdot[j])) << "planner " << planner << " cycle " << i;
        ASSERT_TRUE(std::isfinite(st.velocity[j])) << "planner " << planner << " cycle " << i;
        ASSERT_LE(std::fabs(st.velocity[j]), cfg.max_speed);
      }
      if (out.flags & kSfStop) {
        ++stops;
        const bool reset = out.flags & kSfStateReset;
        for (int j = 0; j < kJ; ++j) {
          const float from = reset ? 0.0f : before[j];
          EXPECT_LE(std::fabs(out.qdot[j]), std::fabs(from)) << "cycle " << i;
          EXPECT_LE(std::fabs(out.qdot[j] - from), max_delta * 1.0001f) << "cycle " << i;
        }
      }
    }
    EXPECT_GT(stops, cycles / 2) << "planner " << planner;
  }
}

// Under persistent bad input the command reaches zero and stays there.
TEST(SafetyFilter, PersistentFaultStopsWithinTheRamp) {
  SafetyFilterConfig cfg;
  SafetyFilterState st;
  safety_filter_reset(&st, cfg);
  for (int j = 0; j < kJ; ++j) st.velocity[j] = j % 2 ? 3.0f : -3.0f;
  RawInputs raw = inputs_at(kHome, 0.4f, -0.15f, 0.45f, 0.06f);
  raw.obstacle_centre[1] = std::numeric_limits<float>::quiet_NaN();
  const float nominal[kJ] = {1, 1, 1, 1, 1, 1};
  SafetyFilterOutput out{};
  for (int i = 0; i < 8; ++i) {
    out = run_steps(cfg, &st, raw, nominal);
    EXPECT_TRUE(out.flags & kSfObstacleInvalid);
    EXPECT_TRUE(out.flags & kSfStop);
  }
  for (int j = 0; j < kJ; ++j) EXPECT_EQ(out.qdot[j], 0.0f);
  // Recovery: recovery_cycles more stops on good input, then the nominal command again.
  raw = inputs_at(kHome, 5.0f, 5.0f, 5.0f, 0.06f);
  for (int i = 0; i < cfg.recovery_cycles; ++i)
    EXPECT_TRUE(run_steps(cfg, &st, raw, nominal).flags & kSfRecovering);
  out = run_steps(cfg, &st, raw, nominal);
  EXPECT_FALSE(out.acted);
  EXPECT_EQ(std::memcmp(out.qdot, nominal, sizeof nominal), 0);
}

// A finite nominal beyond the speed limit is clipped, as the robot would; no stop.
TEST(SafetyFilter, NominalBeyondTheSpeedLimitIsClipped) {
  SafetyFilterConfig cfg;
  SafetyFilterState st;
  safety_filter_reset(&st, cfg);
  const float nominal[kJ] = {5.0f, -1e30f, 0.5f, 0.0f, 0.0f, 0.0f};
  const SafetyFilterOutput out =
      run_steps(cfg, &st, inputs_at(kHome, 5.0f, 5.0f, 5.0f, 0.06f), nominal);
  EXPECT_TRUE(out.flags & kSfNominalClipped);
  EXPECT_FALSE(out.flags & kSfStop);
  EXPECT_EQ(out.qdot[0], cfg.max_speed);
  EXPECT_EQ(out.qdot[1], -cfg.max_speed);
  EXPECT_EQ(out.qdot[2], 0.5f);
}

TEST(SafetyFilter, SameInputsGiveTheSameBits) {
  for (int planner : {0, 1}) {
    std::vector<float> first;
    for (int pass = 0; pass < 2; ++pass) {
      SafetyFilterConfig cfg;
      cfg.planner = planner;
      SafetyFilterState st;
      safety_filter_reset(&st, cfg);
      std::mt19937 rng(5);
      std::normal_distribution<float> noise(0.0f, 0.005f);
      std::vector<float> outs;
      for (int i = 0; i < 500; ++i) {
        const float t = 0.01f * static_cast<float>(i);
        const float ang = 12.0f * t;
        const RawInputs raw =
            inputs_at(kHome, 0.45f + 0.15f * std::cos(ang) + noise(rng),
                      -0.15f + 0.15f * std::sin(ang) + noise(rng), 0.45f + noise(rng), 0.07f);
        const float nominal[kJ] = {0.5f, -0.5f, 0.3f, 0.2f, -0.1f, 0.0f};
        const SafetyFilterOutput out = run_steps(cfg, &st, raw, nominal);
        outs.insert(outs.end(), out.qdot, out.qdot + kJ);
        outs.push_back(out.min_clearance);
      }
      if (pass == 0) {
        first = outs;
      } else {
        ASSERT_EQ(std::memcmp(first.data(), outs.data(), first.size() * sizeof(float)), 0);
      }
    }
  }
}

}  // namespace
}  // namespace evade

// Every flag bit has its own name (the JSON report and the table print them).
TEST(SafetyFilter, EveryFlagHasADistinctName) {
  for (int i = 0; i < evade::kNumSafetyFilterFlags; ++i) {
    const char* name = evade::safety_filter_flag_name(i);
    ASSERT_NE(name, nullptr) << i;
    EXPECT_STRNE(name, "unknown") << i;
    for (int k = 0; k < i; ++k) EXPECT_STRNE(name, evade::safety_filter_flag_name(k)) << i;
  }
}
