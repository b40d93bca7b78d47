// Obstacle motion (train/obstacle_motion.hpp) and perturbation (train/perturbation.hpp) against
// shared/benchmark.md, "Obstacle" and Table I.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "evade/runtime/benchmark_spec.hpp"
#include "sim/obstacle_motion.hpp"
#include "sim/perturbation.hpp"
#include "sim/rng.hpp"

namespace evade {
namespace {

constexpr MotionType kAllTypes[kNumMotionTypes] = {
    MotionType::kLinearConstant, MotionType::kLinearTriangular, MotionType::kCircular,
    MotionType::kElliptical, MotionType::kHelical};
constexpr int kDrawsPerType = 50;

double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double norm3(const double a[3]) {
  return std::sqrt(dot3(a, a));
}

// A frame from fixed points near the benchmark's start pose.
LocalFrame test_frame() {
  const double target[3] = {0.55, -0.40, 0.20};
  const double ee_start[3] = {0.48, -0.17, 0.49};
  const double p3[3] = {0.80, -0.60, 0.05};
  LocalFrame f;
  EXPECT_TRUE(make_local_frame(target, ee_start, p3, &f));
  return f;
}

// Position relative to the target in frame coordinates (c1, c2, c3).
void frame_coords(const ObstacleMotion& m, double t, double c[3]) {
  double p[3], d[3];
  m.nominal_position(t, p);
  for (int i = 0; i < 3; ++i) d[i] = p[i] - m.frame.origin[i];
  c[0] = dot3(d, m.frame.e1);
  c[1] = dot3(d, m.frame.e2);
  c[2] = dot3(d, m.frame.e3);
}

struct Extent {
  double lo[3] = {1e9, 1e9, 1e9};
  double hi[3] = {-1e9, -1e9, -1e9};
};

Extent sampled_extent(const ObstacleMotion& m, double duration, double dt) {
  Extent e;
  for (double t = 0.0; t <= duration; t += dt) {
    double c[3];
    frame_coords(m, t, c);
    for (int i = 0; i < 3; ++i) {
      e.lo[i] = std::min(e.lo[i], c[i]);
      e.hi[i] = std::max(e.hi[i], c[i]);
    }
  }
  return e;
}

std::vector<ObstacleMotion> sample_many(MotionType type, uint64_t seed) {
  Rng rng(seed);
  std::vector<ObstacleMotion> out;
  for (int k = 0; k < kDrawsPerType; ++k) out.push_back(sample_motion(type, test_frame(), rng));
  return out;
}

TEST(MotionNames, RoundTripAndRejectUnknown) {
  const char* expected[kNumMotionTypes] = {"linear-constant", "linear-triangular", "circular",
                                           "elliptical", "helical"};
  for (int k = 0; k < kNumMotionTypes; ++k) {
    EXPECT_STREQ(motion_type_name(kAllTypes[k]), expected[k]);
    MotionType parsed = MotionType::kHelical;
    ASSERT_TRUE(parse_motion_type(expected[k], &parsed));
    EXPECT_EQ(parsed, kAllTypes[k]);
  }
  MotionType unused;
  EXPECT_FALSE(parse_motion_type("linear", &unused));
}

TEST(DatasetNames, RoundTripAndRejectUnknown) {
  const Dataset datasets[] = {Dataset::k1d, Dataset::k2d, Dataset::k3d, Dataset::kCombined};
  const char* expected[] = {"1d", "2d", "3d", "combined"};
  for (int k = 0; k < 4; ++k) {
    EXPECT_STREQ(dataset_name(datasets[k]), expected[k]);
    Dataset parsed = Dataset::kCombined;
    ASSERT_TRUE(parse_dataset(expected[k], &parsed));
    EXPECT_EQ(parsed, datasets[k]);
  }
  Dataset unused;
  EXPECT_FALSE(parse_dataset("4d", &unused));
  EXPECT_FALSE(parse_dataset("", &unused));
}

TEST(DatasetTypes, MatchTheSpecTable) {
  using V = std::vector<MotionType>;
  EXPECT_EQ(dataset_motion_types(Dataset::k1d),
            (V{MotionType::kLinearConstant, MotionType::kLinearTriangular}));
  EXPECT_EQ(dataset_motion_types(Dataset::k2d),
            (V{MotionType::kCircular, MotionType::kElliptical}));
  EXPECT_EQ(dataset_motion_types(Dataset::k3d), (V{MotionType::kHelical}));
  EXPECT_EQ(dataset_motion_types(Dataset::kCombined),
            V(std::begin(kAllTypes), std::end(kAllTypes)));
}

TEST(LocalFrameTest, OrthonormalRightHandedAndOriented) {
  const double target[3] = {0.55, -0.40, 0.20};
  const double ee_start[3] = {0.48, -0.17, 0.49};
  const double p3[3] = {0.80, -0.60, 0.05};
  LocalFrame f;
  ASSERT_TRUE(make_local_frame(target, ee_start, p3, &f));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(f.origin[i], target[i]);
  EXPECT_NEAR(norm3(f.e1), 1.0, 1e-12);
  EXPECT_NEAR(norm3(f.e2), 1.0, 1e-12);
  EXPECT_NEAR(norm3(f.e3), 1.0, 1e-12);
  EXPECT_NEAR(dot3(f.e1, f.e2), 0.0, 1e-12);
  EXPECT_NEAR(dot3(f.e1, f.e3), 0.0, 1e-12);
  EXPECT_NEAR(dot3(f.e2, f.e3), 0.0, 1e-12);
  // e1 points from the target at the start end-effector.
  double to_ee[3], to_p3[3];
  for (int i = 0; i < 3; ++i) {
    to_ee[i] = ee_start[i] - target[i];
    to_p3[i] = p3[i] - target[i];
  }
  EXPECT_NEAR(dot3(to_ee, f.e1), norm3(to_ee), 1e-12);
  // p3 lies in span(e1, e2) on the positive e2 side; e3 = e1 x e2.
  EXPECT_NEAR(dot3(to_p3, f.e3), 0.0, 1e-12);
  EXPECT_GT(dot3(to_p3, f.e2), 0.0);
  const double e1xe2_z = f.e1[0] * f.e2[1] - f.e1[1] * f.e2[0];
  EXPECT_NEAR(f.e3[2], e1xe2_z, 1e-12);
}

TEST(LocalFrameTest, RejectsDegenerateThirdPoint) {
  const double target[3] = {0.55, -0.40, 0.20};
  const double ee_start[3] = {0.48, -0.17, 0.49};
  LocalFrame f;
  // p3 on the line through target and ee_start, and p3 at the target itself.
  double on_line[3];
  for (int i = 0; i < 3; ++i) on_line[i] = target[i] + 0.7 * (ee_start[i] - target[i]);
  EXPECT_FALSE(make_local_frame(target, ee_start, on_line, &f));
  EXPECT_FALSE(make_local_frame(target, ee_start, target, &f));
  EXPECT_FALSE(make_local_frame(target, target, ee_start, &f));
}

TEST(SampleMotion, ParametersWithinTableOne) {
  for (MotionType type : kAllTypes) {
    for (const ObstacleMotion& m : sample_many(type, 11)) {
      EXPECT_EQ(m.type, type);
      EXPECT_TRUE(m.direction == 1 || m.direction == -1);
      EXPECT_GE(m.phase, 0.0);
      EXPECT_LT(m.phase, 2 * spec::kPi);
      switch (type) {
        case MotionType::kLinearConstant:
          EXPECT_GE(m.speed, spec::kLinearSpeedMin);
          EXPECT_LE(m.speed, spec::kLinearSpeedMax);
          [[fallthrough]];
        case MotionType::kLinearTriangular:
          EXPECT_GE(m.length, spec::kLinearLengthMin);
          EXPECT_LE(m.length, spec::kLinearLengthMax);
          if (type == MotionType::kLinearTriangular) {
            EXPECT_GE(m.accel, spec::kTriangularAccelMin);
            EXPECT_LE(m.accel, spec::kTriangularAccelMax);
          }
          break;
        default:
          EXPECT_GE(m.angular_speed, spec::kAngularSpeedMin);
          EXPECT_LE(m.angular_speed, spec::kAngularSpeedMax);
      }
    }
  }
}

TEST(SampleMotion, DrawsBothDirectionsAndSpreadPhases) {
  Rng rng(5);
  int forward = 0;
  double lo = 10.0, hi = -10.0;
  for (int k = 0; k < 400; ++k) {
    const ObstacleMotion m = sample_motion(MotionType::kCircular, test_frame(), rng);
    if (m.direction == 1) ++forward;
    lo = std::min(lo, m.phase);
    hi = std::max(hi, m.phase);
  }
  EXPECT_GT(forward, 150);
  EXPECT_LT(forward, 250);
  EXPECT_LT(lo, 0.2);
  EXPECT_GT(hi, 2 * spec::kPi - 0.2);
}

TEST(LinearConstant, SegmentAlongE1CentredOnTargetAtConstantSpeed) {
  for (const ObstacleMotion& m : sample_many(MotionType::kLinearConstant, 21)) {
    const Extent e = sampled_extent(m, 4.0 * m.sweep_time(), 1e-4);
    EXPECT_NEAR(e.hi[0], 0.5 * m.length, 2e-4);
    EXPECT_NEAR(e.lo[0], -0.5 * m.length, 2e-4);
    for (int i = 1; i < 3; ++i) {
      EXPECT_NEAR(e.lo[i], 0.0, 1e-12);
      EXPECT_NEAR(e.hi[i], 0.0, 1e-12);
    }
    for (double t = 0.0; t < 3.0; t += 0.0137) {
      double v[3];
      m.nominal_velocity(t, v);
      EXPECT_NEAR(norm3(v), m.speed, 1e-12);
    }
    EXPECT_DOUBLE_EQ(m.sweep_time(), m.length / m.speed);
  }
}

TEST(LinearTriangular, PeakSpeedSweepTimeAndAcceleration) {
  for (const ObstacleMotion& m : sample_many(MotionType::kLinearTriangular, 22)) {
    const double sweep = m.sweep_time();
    EXPECT_NEAR(sweep, 2.0 * std::sqrt(m.length / m.accel), 1e-12);
    const Extent e = sampled_extent(m, 4.0 * sweep, 1e-4);
    EXPECT_NEAR(e.hi[0], 0.5 * m.length, 1e-5);
    EXPECT_NEAR(e.lo[0], -0.5 * m.length, 1e-5);
    EXPECT_NEAR(e.hi[1] - e.lo[1] + e.hi[2] - e.lo[2], 0.0, 1e-12);
    double peak = 0.0;
    for (double t = 0.0; t < 4.0 * sweep; t += 1e-4) {
      double v[3];
      m.nominal_velocity(t, v);
      peak = std::max(peak, norm3(v));
    }
    EXPECT_NEAR(peak, std::sqrt(m.accel * m.length), 0.01 * std::sqrt(m.accel * m.length));
    EXPECT_LE(peak, 2.45 + 1e-9);
    // |acceleration| = a everywhere off the switch instants (finite difference of the velocity).
    const double h = 1e-6;
    int checked = 0;
    for (double t = 0.003; t < 4.0 * sweep; t += 0.0071) {
      double v0[3], v1[3];
      m.nominal_velocity(t - h, v0);
      m.nominal_velocity(t + h, v1);
      double dv[3];
      for (int i = 0; i < 3; ++i) dv[i] = (v1[i] - v0[i]) / (2 * h);
      const double acc = norm3(dv);
      if (acc > 1.5 * m.accel) continue;  // the window straddles a turning point
      EXPECT_NEAR(acc, m.accel, 1e-3 * m.accel);
      ++checked;
    }
    EXPECT_GT(checked, 10);
  }
}

TEST(LinearTypes, PeriodicAndDefinedForNegativeTime) {
  for (MotionType type : {MotionType::kLinearConstant, MotionType::kLinearTriangular}) {
    for (const ObstacleMotion& m : sample_many(type, 23)) {
      const double period = 2.0 * m.sweep_time();
      for (double t = -1.0; t < 1.0; t += 0.0731) {
        double a[3], b[3];
        m.nominal_position(t, a);
        m.nominal_position(t + 3.0 * period, b);
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-9);
      }
    }
  }
}

TEST(Circular, RadiusPlaneAndAngularSpeed) {
  for (const ObstacleMotion& m : sample_many(MotionType::kCircular, 31)) {
    const int steps = 10000;
    const double dt = 1e-4, duration = steps * dt;
    double prev_angle = 0.0, travelled = 0.0;
    for (int k = 0; k <= steps; ++k) {
      double c[3];
      frame_coords(m, k * dt, c);
      EXPECT_NEAR(std::hypot(c[0], c[1]), spec::kCircleRadius, 1e-12);
      EXPECT_NEAR(c[2], 0.0, 1e-12);
      const double angle = std::atan2(c[1], c[0]);
      if (k > 0) travelled += std::remainder(angle - prev_angle, 2 * spec::kPi);
      prev_angle = angle;
    }
    EXPECT_NEAR(travelled / duration, m.direction * m.angular_speed, 1e-6 * m.angular_speed);
  }
}

TEST(Elliptical, SemiAxesAndParametricAngularSpeed) {
  for (const ObstacleMotion& m : sample_many(MotionType::kElliptical, 32)) {
    const double period = 2 * spec::kPi / m.angular_speed;
    const Extent e = sampled_extent(m, 2.0 * period, 1e-5);
    EXPECT_NEAR(e.hi[0], spec::kEllipseSemiAxis1, 1e-6);
    EXPECT_NEAR(e.lo[0], -spec::kEllipseSemiAxis1, 1e-6);
    EXPECT_NEAR(e.hi[1], spec::kEllipseSemiAxis2, 1e-6);
    EXPECT_NEAR(e.lo[1], -spec::kEllipseSemiAxis2, 1e-6);
    EXPECT_NEAR(e.hi[2] - e.lo[2], 0.0, 1e-12);
    double prev = 0.0, travelled = 0.0;
    const int steps = 10000;
    const double dt = 1e-4, duration = steps * dt;
    for (int k = 0; k <= steps; ++k) {
      double c[3];
      frame_coords(m, k * dt, c);
      const double u = c[0] / spec::kEllipseSemiAxis1, w = c[1] / spec::kEllipseSemiAxis2;
      EXPECT_NEAR(u * u + w * w, 1.0, 1e-12);
      const double angle = std::atan2(w, u);
      if (k > 0) travelled += std::remainder(angle - prev, 2 * spec::kPi);
      prev = angle;
    }
    EXPECT_NEAR(travelled / duration, m.direction * m.angular_speed, 1e-6 * m.angular_speed);
  }
}

TEST(Helical, CircleHeightAndAxialFrequency) {
  for (const ObstacleMotion& m : sample_many(MotionType::kHelical, 33)) {
    const double axial_period = 2 * spec::kPi / (m.angular_speed * spec::kHelixAxialRatio);
    const double duration = 10.0 * axial_period;
    const Extent e = sampled_extent(m, duration, 1e-4);
    EXPECT_NEAR(e.hi[2] - e.lo[2], spec::kHelixHeight, 1e-6);
    EXPECT_NEAR(e.hi[2] + e.lo[2], 0.0, 1e-6);  // centred on the circle's plane
    // Zero crossings of the axial coordinate: two per axial period.
    int crossings = 0;
    double prev[3];
    frame_coords(m, 0.0, prev);
    for (double t = 1e-4; t <= duration; t += 1e-4) {
      double c[3];
      frame_coords(m, t, c);
      EXPECT_NEAR(std::hypot(c[0], c[1]), spec::kCircleRadius, 1e-12);
      if ((c[2] > 0.0) != (prev[2] > 0.0)) ++crossings;
      prev[2] = c[2];
    }
    EXPECT_NEAR(crossings, 20, 1);
  }
}

TEST(NominalVelocity, MatchesNumericalDerivativeForEveryType) {
  const double h = 1e-6;
  for (MotionType type : kAllTypes) {
    for (const ObstacleMotion& m : sample_many(type, 41)) {
      for (double t = 0.0; t < 2.0; t += 0.0173) {
        if (m.type == MotionType::kLinearConstant || m.type == MotionType::kLinearTriangular) {
          double c[3];
          frame_coords(m, t, c);
          if (std::fabs(c[0]) > 0.5 * m.length - 1e-4) continue;  // a turning point is near
        }
        double a[3], b[3], v[3];
        m.nominal_position(t - h, a);
        m.nominal_position(t + h, b);
        m.nominal_velocity(t, v);
        for (int i = 0; i < 3; ++i) {
          EXPECT_NEAR((b[i] - a[i]) / (2 * h), v[i], 1e-5) << motion_type_name(type) << " t=" << t;
        }
      }
    }
  }
}

TEST(SampleMotion, SameSeedSameBitsDifferentSeedDifferent) {
  for (MotionType type : kAllTypes) {
    Rng r1(77), r2(77), r3(78);
    const ObstacleMotion a = sample_motion(type, test_frame(), r1);
    const ObstacleMotion b = sample_motion(type, test_frame(), r2);
    const ObstacleMotion c = sample_motion(type, test_frame(), r3);
    bool any_difference = false;
    for (double t = 0.0; t < 3.0; t += 0.01) {
      double pa[3], pb[3], pc[3];
      a.nominal_position(t, pa);
      b.nominal_position(t, pb);
      c.nominal_position(t, pc);
      EXPECT_EQ(std::memcmp(pa, pb, sizeof pa), 0);
      if (std::memcmp(pa, pc, sizeof pa) != 0) any_difference = true;
    }
    EXPECT_TRUE(any_difference) << motion_type_name(type);
  }
}

// Long run of one axis of the perturbation: sample mean, std and lag-1 autocorrelation.
struct SeriesStats {
  double mean, std, lag1;
};

SeriesStats run_stats(uint64_t seed, int steps, int axis) {
  Perturbation p{Rng(seed)};
  std::vector<double> x(steps);
  for (int k = 0; k < steps; ++k) {
    x[k] = p.offset()[axis];
    p.step();
  }
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= steps;
  double var = 0.0, cov = 0.0;
  for (int k = 0; k < steps; ++k) {
    var += (x[k] - mean) * (x[k] - mean);
    if (k > 0) cov += (x[k] - mean) * (x[k - 1] - mean);
  }
  return {mean, std::sqrt(var / steps), cov / var};
}

TEST(PerturbationTest, StationaryStdAndTimeConstant) {
  const int steps = 1000000;  // 10^4 s, 5 * 10^4 time constants
  for (int axis = 0; axis < 3; ++axis) {
    const SeriesStats s = run_stats(2024, steps, axis);
    EXPECT_NEAR(s.mean, 0.0, 0.1 * spec::kPerturbationStd);
    EXPECT_NEAR(s.std, spec::kPerturbationStd, 0.1 * spec::kPerturbationStd);
    const double tau = -spec::kControlDt / std::log(s.lag1);
    EXPECT_NEAR(tau, spec::kPerturbationTau, 0.1 * spec::kPerturbationTau);
  }
  Perturbation p{Rng(1)};
  EXPECT_DOUBLE_EQ(p.decay(), std::exp(-spec::kControlDt / spec::kPerturbationTau));
  EXPECT_DOUBLE_EQ(p.dt(), spec::kControlDt);
}

TEST(PerturbationTest, StartsFromStationaryDistribution) {
  // Initial offsets across many seeds have the stationary std, not zero.
  const int seeds = 20000;
  double sum2 = 0.0;
  for (int s = 0; s < seeds; ++s) {
    Perturbation p{Rng::stream(99, s)};
    for (int i = 0; i < 3; ++i) sum2 += p.offset()[i] * p.offset()[i];
  }
  EXPECT_NEAR(std::sqrt(sum2 / (3.0 * seeds)), spec::kPerturbationStd,
              0.05 * spec::kPerturbationStd);
}

TEST(PerturbationTest, AxesIndependent) {
  Perturbation p{Rng(8)};
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double x = p.offset()[0], y = p.offset()[1];
    sxy += x * y;
    sxx += x * x;
    syy += y * y;
    p.step();
  }
  EXPECT_LT(std::fabs(sxy / std::sqrt(sxx * syy)), 0.05);
}

TEST(PerturbationTest, SameSeedSameBitsDifferentSeedDifferent) {
  Perturbation a{Rng(3)}, b{Rng(3)}, c{Rng(4)};
  bool any_difference = false;
  for (int k = 0; k < 1000; ++k) {
    EXPECT_EQ(std::memcmp(a.offset(), b.offset(), 3 * sizeof(double)), 0);
    if (std::memcmp(a.offset(), c.offset(), 3 * sizeof(double)) != 0) any_difference = true;
    a.step();
    b.step();
    c.step();
  }
  EXPECT_TRUE(any_difference);
}

}  // namespace
}  // namespace evade
