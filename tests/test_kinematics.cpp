// Analytic kinematics: plain DH product, float vs double, Jacobian vs finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/robot_geometry.hpp"

namespace {

using evade::FkResult;
using evade::Vec3;
namespace ur5e = evade::ur5e;

// Test-local uniform joint samples in [-2 pi, 2 pi]; mt19937_64's stream is fixed by the standard.
struct JointSampler {
  std::mt19937_64 gen{12345};
  void sample(double q[6]) {
    for (int j = 0; j < 6; ++j)
      q[j] = (static_cast<double>(gen() >> 11) * 0x1.0p-53 * 4 - 2) * ur5e::kPi;
  }
};

// Independent reference: full 4x4 DH matrices multiplied in order.
void dh_product(const double q[6], double T[4][4]) {
  double acc[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  for (int i = 0; i < 6; ++i) {
    const double ct = std::cos(q[i]), st = std::sin(q[i]);
    const double ca = std::cos(ur5e::kDh[i].alpha), sa = std::sin(ur5e::kDh[i].alpha);
    const double a = ur5e::kDh[i].a, d = ur5e::kDh[i].d;
    const double A[4][4] = {{ct, -st * ca, st * sa, a * ct},
                            {st, ct * ca, -ct * sa, a * st},
                            {0, sa, ca, d},
                            {0, 0, 0, 1}};
    double next[4][4] = {};
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k) next[r][c] += acc[r][k] * A[k][c];
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) acc[r][c] = next[r][c];
  }
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T[r][c] = acc[r][c];
}

TEST(Kinematics, FlangeEqualsPlainDhProduct) {
  JointSampler s;
  double worst = 0;
  for (int n = 0; n < 1000; ++n) {
    double q[6], T[4][4];
    s.sample(q);
    dh_product(q, T);
    FkResult<double> fk;
    evade::forward_kinematics(q, &fk);
    const evade::Frame<double>& f = fk.frame[6];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) worst = std::fmax(worst, std::fabs(f.R[r][c] - T[r][c]));
    }
    worst = std::fmax(worst, std::fabs(f.p.x - T[0][3]));
    worst = std::fmax(worst, std::fabs(f.p.y - T[1][3]));
    worst = std::fmax(worst, std::fabs(f.p.z - T[2][3]));
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Kinematics, ZeroPoseFlangeMatchesUrTable) {
  const double q[6] = {0, 0, 0, 0, 0, 0};
  FkResult<double> fk;
  evade::forward_kinematics(q, &fk);
  // Zero pose: x = a2 + a3, y = -(d4 + d6), z = d1 - d5.
  EXPECT_NEAR(fk.frame[6].p.x, -0.8172, 1e-15);
  EXPECT_NEAR(fk.frame[6].p.y, -0.2329, 1e-15);
  EXPECT_NEAR(fk.frame[6].p.z, 0.0628, 1e-15);
}

TEST(Kinematics, FloatMatchesDoubleWithinStatedBound) {
  // Stated bound for float FK (det sin/cos + binary32 arithmetic) over [-2 pi, 2 pi]^6.
  const double kFloatFkBound = 1e-5;
  JointSampler s;
  double worst = 0;
  for (int n = 0; n < 10000; ++n) {
    double q[6];
    float qf[6];
    s.sample(q);
    for (int j = 0; j < 6; ++j) {
      qf[j] = static_cast<float>(q[j]);
      q[j] = qf[j];  // same input in both precisions
    }
    FkResult<double> fd;
    FkResult<float> ff;
    evade::forward_kinematics(q, &fd);
    evade::forward_kinematics(qf, &ff);
    auto err = [](const Vec3<float>& a, const Vec3<double>& b) {
      return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                       (a.z - b.z) * (a.z - b.z));
    };
    worst = std::fmax(worst, err(ff.frame[6].p, fd.frame[6].p));
    for (int k = 0; k < ur5e::kNumReferencePoints; ++k)
      worst = std::fmax(worst, err(ff.points[k], fd.points[k]));
  }
  RecordProperty("float_fk_max_error_m", std::to_string(worst));
  std::printf("float FK max error over 10000 configurations: %.3e m\n", worst);
  EXPECT_LT(worst, kFloatFkBound);
}

TEST(Kinematics, JacobianMatchesCentralDifferences) {
  JointSampler s;
  const double h = 1e-6;
  double worst = 0;
  for (int n = 0; n < 200; ++n) {
    double q[6];
    s.sample(q);
    FkResult<double> fk;
    evade::forward_kinematics(q, &fk);
    for (int k = 0; k < ur5e::kNumReferencePoints; ++k) {
      double J[3][6];
      evade::reference_point_jacobian(fk, k, J);
      for (int j = 0; j < 6; ++j) {
        double qp[6], qm[6];
        for (int i = 0; i < 6; ++i) qp[i] = qm[i] = q[i];
        qp[j] += h;
        qm[j] -= h;
        FkResult<double> fp, fm;
        evade::forward_kinematics(qp, &fp);
        evade::forward_kinematics(qm, &fm);
        const double d[3] = {(fp.points[k].x - fm.points[k].x) / (2 * h),
                             (fp.points[k].y - fm.points[k].y) / (2 * h),
                             (fp.points[k].z - fm.points[k].z) / (2 * h)};
        for (int r = 0; r < 3; ++r) worst = std::fmax(worst, std::fabs(J[r][j] - d[r]));
      }
    }
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(Geometry, SegmentDistanceMatchesDenseSampling) {
  std::mt19937_64 gen(7);
  auto u = [&] { return static_cast<double>(gen() >> 11) * 0x1.0p-53 * 2 - 1; };
  for (int n = 0; n < 300; ++n) {
    const Vec3<double> p1{u(), u(), u()}, q1{u(), u(), u()}, p2{u(), u(), u()}, q2{u(), u(), u()};
    const double d = evade::segment_segment_distance(p1, q1, p2, q2);
    double brute = 1e9;
    const int m = 400;
    for (int i = 0; i <= m; ++i) {
      const Vec3<double> a = p1 + (double(i) / m) * (q1 - p1);
      brute = std::fmin(brute, evade::point_segment_distance(a, p2, q2));
    }
    EXPECT_LE(d, brute + 1e-12);
    EXPECT_GT(d, brute - 5e-3);  // sampling resolution
  }
}

TEST(Geometry, StartPoseIsFreeOfSelfAndFloorContact) {
  FkResult<double> fk;
  evade::forward_kinematics(evade::spec::kStartPose, &fk);
  evade::Segment<double> seg[ur5e::kNumCapsules];
  evade::capsule_segments(fk.frame, seg);
  EXPECT_GT(evade::self_clearance(seg), 0.05);
  EXPECT_GT(evade::floor_clearance(seg), 0.2);
  EXPECT_NEAR(fk.frame[6].p.x, 0.48, 0.01);
  EXPECT_NEAR(fk.frame[6].p.y, -0.17, 0.01);
  EXPECT_NEAR(fk.frame[6].p.z, 0.49, 0.01);
}

}  // namespace
