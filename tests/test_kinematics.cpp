// Analytic kinematics: plain DH product, float vs double, Jacobian vs finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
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
  std::printf("FK vs the 4x4 DH product over 1000 configurations: %.3e\n", worst);
  EXPECT_LT(worst, 1e-12);  // measured 3.3e-16 (AMD EPYC): a few ulps, any wrong term is >> 1e-12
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
  EXPECT_LT(worst, kFloatFkBound);  // measured 1.76e-7 m (AMD EPYC), 57x margin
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
  std::printf("reference-point Jacobian vs central differences: %.3e\n", worst);
  EXPECT_LT(worst, 1e-8);  // measured 1.9e-10 (AMD EPYC): the differences' h^2 error, 50x margin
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
  // Benchmark v2 checks every non-adjacent pair; the closest at the start is wrist 1 - wrist 3
  // (0.0190 m measured), whose housings sit side by side.
  int pair = -1;
  EXPECT_GT(evade::self_clearance(seg, &pair), 0.015);
  EXPECT_EQ(ur5e::kSelfCollisionPairs[pair][0], 5);
  EXPECT_EQ(ur5e::kSelfCollisionPairs[pair][1], 7);
  EXPECT_GT(evade::floor_clearance(seg), 0.2);
  EXPECT_NEAR(fk.frame[6].p.x, 0.48, 0.01);
  EXPECT_NEAR(fk.frame[6].p.y, -0.17, 0.01);
  EXPECT_NEAR(fk.frame[6].p.z, 0.49, 0.01);
}

// Benchmark v2, item 2: every pair of capsules on non-adjacent links is checked, exactly once.
TEST(Geometry, SelfCollisionPairsAreEveryNonAdjacentLinkPair) {
  int expected = 0;
  for (int i = 0; i < ur5e::kNumCapsules; ++i)
    for (int j = i + 1; j < ur5e::kNumCapsules; ++j) {
      const int gap = ur5e::kCapsules[j].link - ur5e::kCapsules[i].link;
      if (gap < 2) continue;  // same link, or joined by one joint
      ++expected;
      int found = 0;
      for (const auto& p : ur5e::kSelfCollisionPairs) found += p[0] == i && p[1] == j;
      EXPECT_EQ(found, 1) << ur5e::kCapsules[i].name << " - " << ur5e::kCapsules[j].name;
    }
  EXPECT_EQ(ur5e::kNumSelfCollisionPairs, expected);
  EXPECT_EQ(expected, 19);
}

// The pairs that the geometry keeps apart at any angles (the wrist housings, base - upper arm):
// no contact is flagged on 100k random poses, so v2's extra pairs add no false collision.
TEST(Geometry, PairsThatCannotMeetStayApartAtRandomAngles) {
  const int kApart[][2] = {{0, 2}, {3, 6}, {3, 7}, {4, 6}, {5, 7}};
  double closest = 1e9;
  uint64_t state = 12345;
  for (int n = 0; n < 100000; ++n) {
    double q[ur5e::kNumJoints];
    for (double& v : q) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      v = (static_cast<double>(state >> 11) / 9007199254740992.0 * 2.0 - 1.0) * ur5e::kPi;
    }
    evade::Frame<double> frame[ur5e::kNumLinks];
    evade::link_frames(q, frame);
    evade::Segment<double> seg[ur5e::kNumCapsules];
    evade::capsule_segments(frame, seg);
    for (const auto& p : kApart) {
      const double d =
          evade::segment_segment_distance(seg[p[0]].a, seg[p[0]].b, seg[p[1]].a, seg[p[1]].b) -
          ur5e::kCapsules[p[0]].radius - ur5e::kCapsules[p[1]].radius;
      closest = std::fmin(closest, d);
    }
  }
  EXPECT_GT(closest, 0.01);  // measured 0.0147 m (wrist 1 - wrist 3)
}

// The proof of ur5e::kSelfPairMinClearance. A pair's distance depends only on the joints between
// its two links (joint k turns links k+1.. about frame k's z axis), 2-pi periodic in each: a grid
// over those joints, the others at 0. Between grid nodes a joint moves at most h/2, which moves
// the far capsule's points by at most h/2 times their distance from that joint's axis (largest
// at a segment end; taken over the grid, 10 % added for the cells between nodes), so the pair's
// distance anywhere is at least the grid's minimum less those terms. In double: the float
// clearances differ by ~1e-6 m, well inside the bounds' slack.
TEST(Geometry, SelfPairMinimumClearancesHoldAtEveryAngle) {
  int proved = 0;
  for (int p = 0; p < ur5e::kNumSelfCollisionPairs; ++p) {
    const double bound = ur5e::kSelfPairMinClearance[p];
    if (!(bound > 0.0)) continue;
    const int ci = ur5e::kSelfCollisionPairs[p][0], cj = ur5e::kSelfCollisionPairs[p][1];
    const int first = ur5e::kCapsules[ci].link, last = ur5e::kCapsules[cj].link;  // joints
    const int m = last - first;                                                   // [first, last)
    ASSERT_GE(m, 2);
    ASSERT_LE(m, 3);
    const int n = m == 2 ? 1024 : 128;  // nodes per joint
    const double h = 2.0 * ur5e::kPi / n;
    double d_min = 1e9, lever[3] = {0, 0, 0};
    int nodes = 1;
    for (int k = 0; k < m; ++k) nodes *= n;
    for (int g = 0; g < nodes; ++g) {
      double q[ur5e::kNumJoints] = {0, 0, 0, 0, 0, 0};
      for (int k = 0, rest = g; k < m; ++k, rest /= n) q[first + k] = -ur5e::kPi + h * (rest % n);
      evade::Frame<double> frame[ur5e::kNumLinks];
      evade::link_frames(q, frame);
      evade::Segment<double> seg[ur5e::kNumCapsules];
      evade::capsule_segments(frame, seg);
      d_min = std::fmin(d_min, evade::capsule_pair_distance(seg, p));
      for (int k = 0; k < m; ++k) {
        const evade::Frame<double>& joint = frame[first + k];
        for (const Vec3<double>& end : {seg[cj].a, seg[cj].b}) {
          const Vec3<double> r = end - joint.p, axis = evade::axis(joint, 2);
          lever[k] =
              std::fmax(lever[k], std::sqrt(evade::norm_squared(r - evade::dot(r, axis) * axis)));
        }
      }
    }
    double spare = 0.0;
    for (int k = 0; k < m; ++k) spare += 1.1 * lever[k] * (0.5 * h);
    EXPECT_GE(d_min - spare, bound) << ur5e::kCapsules[ci].name << " - " << ur5e::kCapsules[cj].name
                                    << ": grid minimum " << d_min << " m, spare " << spare << " m";
    std::printf("%s - %s: grid minimum %.4f m, less %.4f m between nodes >= bound %.3f m\n",
                ur5e::kCapsules[ci].name, ur5e::kCapsules[cj].name, d_min, spare, bound);
    ++proved;
  }
  EXPECT_EQ(proved, 5);
  // Base - upper arm by the plane argument of ur5e.hpp as well.
  EXPECT_GE(0.138 - ur5e::kCapsules[0].radius - ur5e::kCapsules[2].radius,
            ur5e::kSelfPairMinClearance[0]);
}

// The float segments skip the capsule ends' zero coordinates (robot_geometry.hpp): the same
// values as the full transform R p + o (compared with ==, so a zero's sign may differ; every
// other value equal is the same bits), at random angles and at angles that zero a term.
TEST(Geometry, FloatCapsuleEndsEqualTheFullTransform) {
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<float> angle(-6.3f, 6.3f);
  const float special[] = {0.0f, -0.0f, 1.5707964f, -1.5707964f, 3.1415927f};
  for (int n = 0; n < 20000; ++n) {
    float q[ur5e::kNumJoints];
    for (float& v : q) v = n % 4 == 0 ? special[gen() % 5] : angle(gen);
    evade::Frame<float> frame[ur5e::kNumLinks];
    evade::link_frames(q, frame);
    evade::Segment<float> seg[ur5e::kNumCapsules];
    evade::capsule_segments(frame, seg);
    for (int k = 0; k < ur5e::kNumCapsules; ++k) {
      const evade::Frame<float>& f = frame[ur5e::kCapsules[k].link];
      const Vec3<float> want[2] = {evade::apply(f, evade::kCapsuleFloat.p0[k]),
                                   evade::apply(f, evade::kCapsuleFloat.p1[k])};
      const Vec3<float> got[2] = {seg[k].a, seg[k].b};
      for (int e = 0; e < 2; ++e) {
        const float w[3] = {want[e].x, want[e].y, want[e].z}, g[3] = {got[e].x, got[e].y, got[e].z};
        for (int a = 0; a < 3; ++a) {
          ASSERT_EQ(g[a], w[a]) << "capsule " << k << " end " << e << " axis " << a << " n " << n;
        }
      }
    }
  }
}

// The crossing planner's culled clearances: min(exact clearance, limit), bit for bit, on random
// float poses, obstacles and limits (with many pairs and capsules within the limit, and many
// beyond it).
TEST(Geometry, ClearancesBelowALimitAreTheExactOnesClampedBitForBit) {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<float> angle(-3.1f, 3.1f), coord(-1.0f, 1.0f), unit(0.0f, 1.0f);
  int exact_obstacle = 0, exact_self = 0;
  for (int n = 0; n < 20000; ++n) {
    float q[ur5e::kNumJoints];
    for (float& v : q) v = angle(gen);
    evade::Frame<float> frame[ur5e::kNumLinks];
    evade::link_frames(q, frame);
    evade::Segment<float> seg[ur5e::kNumCapsules];
    evade::capsule_segments(frame, seg);
    const evade::CapsuleBounds<float> bounds = evade::capsule_bounds(seg);
    // Near a random capsule, so that both sides of the limit are common.
    const evade::Segment<float>& near = seg[static_cast<int>(unit(gen) * 7.99f)];
    const float u = unit(gen);
    const evade::Vec3<float> centre =
        (u * near.a + (1.0f - u) * near.b) +
        evade::Vec3<float>{0.4f * coord(gen), 0.4f * coord(gen), 0.4f * coord(gen)};
    const float radius = 0.05f + 0.05f * unit(gen);
    const float limit = 0.2f * unit(gen) * unit(gen);
    const float obstacle = evade::obstacle_clearance(seg, centre, radius);
    const float self = evade::self_clearance(seg);
    const float obstacle_below =
        evade::obstacle_clearance_below(seg, bounds, centre, radius, limit);
    const float self_below = evade::self_clearance_below(seg, bounds, limit);
    ASSERT_EQ(obstacle_below, obstacle < limit ? obstacle : limit) << n;
    ASSERT_EQ(self_below, self < limit ? self : limit) << n;
    exact_obstacle += obstacle < limit;
    exact_self += self < limit;
  }
  EXPECT_GT(exact_obstacle, 2000);
  EXPECT_LT(exact_obstacle, 18000);
  EXPECT_GT(exact_self, 2000);
  EXPECT_LT(exact_self, 18000);
}

}  // namespace
