// The crossing planner (runtime/crossing_planner.hpp) on its own, with the obstacle's true
// future centres as the forecast: a clear nominal plan passes bit for bit with one rollout; an
// obstacle that would hit the held plan makes it choose a backup that scores better, and in
// closed loop (the planner's own servo model) the arm keeps clear where the held command is hit;
// a target reached inside the horizon scores in the success tier; determinism.
#include "evade/runtime/crossing_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace evade {
namespace {

constexpr int kJ = ur5e::kNumJoints;
const float kHome[kJ] = {2.54f, -1.57f, 1.57f, -1.57f, -1.57f, 0.0f};

// The obstacle moves from `start` along `dir` at `speed`; centres[i] at t = (k + i) dt.
void line_centres(const Vec3<float>& start, const Vec3<float>& dir, float speed, int k, int n,
                  float dt, Vec3<float>* centres) {
  for (int i = 0; i <= n; ++i)
    centres[i] = start + (speed * (static_cast<float>(k + i) * dt)) * dir;
}

Vec3<float> forearm_middle(const float q[kJ]) {
  Frame<float> frame[ur5e::kNumLinks];
  link_frames(q, frame);
  const Segment<float> seg = capsule_segment(frame, 4);
  return 0.5f * (seg.a + seg.b);
}

float clearance(const float q[kJ], const Vec3<float>& c, float r) {
  Frame<float> frame[ur5e::kNumLinks];
  link_frames(q, frame);
  Segment<float> seg[ur5e::kNumCapsules];
  capsule_segments(frame, seg);
  return obstacle_clearance(seg, c, r);
}

TEST(CrossingPlanner, AClearNominalPlanPassesBitForBit) {
  CrossingPlannerConfig cfg;
  CrossingPlannerState st;
  crossing_planner_reset(&st, 1);
  const float v[kJ] = {0.1f, -0.2f, 0.3f, 0.0f, 0.05f, -0.1f};
  const float nominal[kJ] = {0.3f, -0.1f, 0.2f, 0.1f, -0.3f, 0.25f};
  const float target[3] = {0.5f, -0.3f, 0.3f};
  Vec3<float> centres[kPlannerMaxHorizon + 1];
  line_centres({2.0f, 2.0f, 2.0f}, {1.0f, 0.0f, 0.0f}, 0.5f, 0, cfg.horizon, cfg.dt, centres);
  const CrossingPlannerInputs in{kHome, v, nominal, target, 0.06f, centres};
  const CrossingPlannerOutput out = crossing_planner_step(cfg, &st, in);
  EXPECT_FALSE(out.acted);
  EXPECT_EQ(out.plans, 1);
  EXPECT_GT(out.score, 0.0f);
  EXPECT_EQ(std::memcmp(out.qdot, nominal, sizeof nominal), 0);
}

// An obstacle at 1.5 m/s driven up into the standing forearm: the held (zero) command is hit,
// the planner's first decision already scores better than it, and in closed loop the arm clears.
TEST(CrossingPlanner, ChoosesABackupAndKeepsClearOfAnObstacleTheHeldCommandMeets) {
  CrossingPlannerConfig cfg;
  const float r = 0.06f, speed = 1.5f;
  const Vec3<float> mid = forearm_middle(kHome);
  const Vec3<float> start = mid - Vec3<float>{0.0f, 0.0f, 0.35f}, up{0.0f, 0.0f, 1.0f};
  const float target[3] = {0.5f, -0.3f, 0.3f};
  const float zero[kJ] = {0, 0, 0, 0, 0, 0};
  for (const bool planned : {false, true}) {
    CrossingPlannerState st;
    crossing_planner_reset(&st, 7);
    float q[kJ], v[kJ];
    for (int j = 0; j < kJ; ++j) {
      q[j] = kHome[j];
      v[j] = 0.0f;
    }
    float min_clear = 1e9f;
    bool first_acted = false;
    for (int k = 0; k < 40; ++k) {
      Vec3<float> centres[kPlannerMaxHorizon + 1];
      line_centres(start, up, speed, k, cfg.horizon, cfg.dt, centres);
      float u[kJ] = {0, 0, 0, 0, 0, 0};
      if (planned) {
        const CrossingPlannerInputs in{q, v, zero, target, r, centres};
        const CrossingPlannerOutput out = crossing_planner_step(cfg, &st, in);
        if (out.acted && !first_acted) {
          first_acted = true;
          EXPECT_GT(out.plans, 1);
        }
        for (int j = 0; j < kJ; ++j) u[j] = out.qdot[j];
      }
      // The planner's own robot model: the servo ramps per substep, q integrates it.
      const float sub = cfg.dt / static_cast<float>(cfg.substeps);
      for (int s = 0; s < cfg.substeps; ++s) {
        for (int j = 0; j < kJ; ++j) {
          const float d = u[j] - v[j], m = cfg.max_accel * sub;
          v[j] = v[j] + (d > m ? m : (d < -m ? -m : d));
          q[j] = q[j] + v[j] * sub;
        }
      }
      const float c = clearance(q, centres[1], r);
      if (c < min_clear) min_clear = c;
    }
    if (planned) {
      EXPECT_TRUE(first_acted);
      EXPECT_GT(min_clear, 0.0f);
    } else {
      EXPECT_LT(min_clear, 0.0f);
    }
  }
}

// A target the nominal command reaches within the horizon: the success tier (> kSafeTier).
TEST(CrossingPlanner, ReachingTheTargetScoresInTheSuccessTier) {
  CrossingPlannerConfig cfg;
  CrossingPlannerState st;
  crossing_planner_reset(&st, 1);
  FkResult<float> fk;
  forward_kinematics(kHome, &fk);
  const Vec3<float> ee = fk.frame[kJ].p;
  const float target[3] = {ee.x, ee.y, ee.z};  // already there
  const float zero[kJ] = {0, 0, 0, 0, 0, 0};
  Vec3<float> centres[kPlannerMaxHorizon + 1];
  line_centres({2.0f, 2.0f, 2.0f}, {1.0f, 0.0f, 0.0f}, 0.0f, 0, cfg.horizon, cfg.dt, centres);
  const CrossingPlannerInputs in{kHome, zero, zero, target, 0.06f, centres};
  const CrossingPlannerOutput out = crossing_planner_step(cfg, &st, in);
  EXPECT_GT(out.score, 1.5e5f);
  EXPECT_FALSE(out.acted);
}

TEST(CrossingPlanner, SameInputsGiveTheSameBits) {
  CrossingPlannerConfig cfg;
  const Vec3<float> mid = forearm_middle(kHome);
  const float target[3] = {0.5f, -0.3f, 0.3f};
  const float nominal[kJ] = {0.4f, 0.2f, -0.3f, 0.1f, 0.0f, 0.2f};
  float outs[2][20][kJ];
  for (int pass = 0; pass < 2; ++pass) {
    CrossingPlannerState st;
    crossing_planner_reset(&st, 11);
    float v[kJ] = {0, 0, 0, 0, 0, 0};
    for (int k = 0; k < 20; ++k) {
      Vec3<float> centres[kPlannerMaxHorizon + 1];
      line_centres(mid - Vec3<float>{0.3f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, 1.0f, k, cfg.horizon,
                   cfg.dt, centres);
      const CrossingPlannerInputs in{kHome, v, nominal, target, 0.07f, centres};
      const CrossingPlannerOutput out = crossing_planner_step(cfg, &st, in);
      std::memcpy(outs[pass][k], out.qdot, sizeof out.qdot);
      for (int j = 0; j < kJ; ++j) v[j] = out.qdot[j] * 0.5f;
    }
  }
  EXPECT_EQ(std::memcmp(outs[0], outs[1], sizeof outs[0]), 0);
}

// Every command of every plan is written, also after the step that decided its score (a
// contact early in the held plan): leftovers in the scratch plans never reach the output or the
// next cycle's shifted plan.
TEST(CrossingPlanner, OutputsDoNotDependOnLeftoverScratch) {
  CrossingPlannerConfig cfg;
  const Vec3<float> mid = forearm_middle(kHome);
  const float target[3] = {0.5f, -0.3f, 0.3f};
  const float zero[kJ] = {0, 0, 0, 0, 0, 0};
  float outs[2][30][kJ];
  for (int pass = 0; pass < 2; ++pass) {
    CrossingPlannerState st;
    crossing_planner_reset(&st, 3);
    float q[kJ], v[kJ];
    for (int j = 0; j < kJ; ++j) {
      q[j] = kHome[j];
      v[j] = 0.0f;
    }
    for (int k = 0; k < 30; ++k) {
      if (pass == 1)  // garbage in the scratch before every cycle
        for (int b = 0; b < 2; ++b)
          for (int t = 0; t < kPlannerMaxHorizon; ++t)
            for (int j = 0; j < kJ; ++j) st.work[b][t][j] = 1e3f * static_cast<float>(t + j + k);
      Vec3<float> centres[kPlannerMaxHorizon + 1];
      line_centres(mid - Vec3<float>{0.0f, 0.0f, 0.25f}, {0.0f, 0.0f, 1.0f}, 2.0f, k, cfg.horizon,
                   cfg.dt, centres);
      const CrossingPlannerInputs in{q, v, zero, target, 0.06f, centres};
      const CrossingPlannerOutput out = crossing_planner_step(cfg, &st, in);
      std::memcpy(outs[pass][k], out.qdot, sizeof out.qdot);
      for (int j = 0; j < kJ; ++j) {
        v[j] = out.qdot[j];
        q[j] = q[j] + v[j] * cfg.dt;
      }
    }
  }
  EXPECT_EQ(std::memcmp(outs[0], outs[1], sizeof outs[0]), 0);
}

// The box check on the segments' ends gives the answer of checking forward_kinematics' points,
// on random poses that leave the box often, put some points just across a face, or are NaN.
TEST(CrossingPlanner, TheBoxCheckOnSegmentEndsAnswersAsThePointsDo) {
  uint64_t state = 99;
  auto uniform = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<float>(state >> 40) * (1.0f / 16777216.0f);
  };
  int inside = 0, outside = 0, near_face = 0;
  for (int n = 0; n < 200000; ++n) {
    float q[kJ];
    for (float& v : q) v = 6.4f * uniform() - 3.2f;
    if (n % 1000 == 7) q[n % kJ] = std::nanf("");
    FkResult<float> fk;
    forward_kinematics(q, &fk);
    Segment<float> seg[ur5e::kNumCapsules];
    capsule_segments(fk.frame, seg);
    bool points_inside = true;
    float closest_face = 1e9f;
    for (const Vec3<float>& p : fk.points) {
      points_inside = points_inside && crossing_planner_detail::inside_box(p, 0.0f);
      const float c[3] = {p.x, p.y, p.z};
      for (int a = 0; a < 3; ++a) {
        closest_face =
            std::fmin(closest_face, std::fabs(c[a] - static_cast<float>(spec::kBoundaryLo[a])));
        closest_face =
            std::fmin(closest_face, std::fabs(c[a] - static_cast<float>(spec::kBoundaryHi[a])));
      }
    }
    ASSERT_EQ(crossing_planner_detail::reference_points_inside_box(fk.frame, seg), points_inside)
        << n;
    (points_inside ? inside : outside) += 1;
    near_face += closest_face < 1e-4f;
  }
  EXPECT_GT(inside, 20000);
  EXPECT_GT(outside, 20000);
  EXPECT_GT(near_face, 20);  // within the check's 0.1 mm inset of a face: the points decide
}

// Every reference point lies on the segment of the capsule ur5e::kReferencePointCapsule names
// (the flange: frame 6's origin), at any angles.
TEST(CrossingPlanner, EachReferencePointLiesOnItsCapsuleSegment) {
  uint64_t state = 5;
  for (int n = 0; n < 1000; ++n) {
    double q[kJ];
    for (double& v : q) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      v = (static_cast<double>(state >> 11) / 9007199254740992.0 * 2.0 - 1.0) * ur5e::kPi;
    }
    FkResult<double> fk;
    forward_kinematics(q, &fk);
    Segment<double> seg[ur5e::kNumCapsules];
    capsule_segments(fk.frame, seg);
    for (int k = 0; k < ur5e::kNumReferencePoints; ++k) {
      const int c = ur5e::kReferencePointCapsule[k];
      const double d = c < 0 ? std::sqrt(norm_squared(fk.points[k] - fk.frame[kJ].p))
                             : point_segment_distance(fk.points[k], seg[c].a, seg[c].b);
      ASSERT_LT(d, 1e-12) << ur5e::kReferencePoints[k].name;
    }
  }
}

}  // namespace
}  // namespace evade
