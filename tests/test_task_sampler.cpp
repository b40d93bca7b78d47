// Episode sampling (train/task_sampler.hpp) against shared/benchmark.md, "Robot", "Target" and
// "Obstacle".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <vector>

#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/robot_geometry.hpp"
#include "sim/task_sampler.hpp"

namespace evade {
namespace {

constexpr int kDraws = 2000;
constexpr Dataset kDatasets[] = {Dataset::k1d, Dataset::k2d, Dataset::k3d, Dataset::kCombined};

double distance3(const double a[3], const double b[3]) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

bool in_zone(const double p[3]) {
  for (int i = 0; i < 3; ++i) {
    if (!(p[i] >= spec::kZoneLo[i] && p[i] <= spec::kZoneHi[i])) return false;
  }
  return true;
}

template <class T, size_t N>
bool same_bits(const T (&a)[N], const T (&b)[N]) {
  return std::memcmp(a, b, sizeof a) == 0;
}

// Field-by-field bit equality (the structs have padding, so no memcmp of the whole).
bool same_episode(const EpisodeSpec& a, const EpisodeSpec& b) {
  const ObstacleMotion &ma = a.motion, &mb = b.motion;
  const double pa[] = {ma.length,     ma.speed,      ma.accel,        ma.angular_speed,
                       ma.semi_axis1, ma.semi_axis2, ma.helix_height, ma.axial_ratio,
                       ma.phase,      ma.axial_phase};
  const double pb[] = {mb.length,     mb.speed,      mb.accel,        mb.angular_speed,
                       mb.semi_axis1, mb.semi_axis2, mb.helix_height, mb.axial_ratio,
                       mb.phase,      mb.axial_phase};
  return a.dataset == b.dataset && same_bits(a.q0, b.q0) && same_bits(a.ee_start, b.ee_start) &&
         same_bits(a.target, b.target) && a.obstacle_radius == b.obstacle_radius &&
         same_bits(a.p3, b.p3) && a.noise_seed == b.noise_seed &&
         same_bits(a.perturbation_offset0, b.perturbation_offset0) && ma.type == mb.type &&
         ma.direction == mb.direction && same_bits(pa, pb) && same_bits(ma.frame.e1, mb.frame.e1) &&
         same_bits(ma.frame.e2, mb.frame.e2) && same_bits(ma.frame.e3, mb.frame.e3) &&
         same_bits(ma.frame.origin, mb.frame.origin);
}

std::vector<EpisodeSpec> sample_many(Dataset dataset, uint64_t seed, int n = kDraws) {
  std::vector<EpisodeSpec> out;
  for (int k = 0; k < n; ++k) {
    Rng rng = episode_rng(seed, k);
    out.push_back(sample_episode(dataset, rng));
  }
  return out;
}

TEST(SampleEpisode, StartPoseWithinNoiseAndEeFromForwardKinematics) {
  for (const EpisodeSpec& ep : sample_many(Dataset::kCombined, 1)) {
    for (int j = 0; j < ur5e::kNumJoints; ++j) {
      EXPECT_LE(std::fabs(ep.q0[j] - spec::kStartPose[j]), spec::kStartPoseNoise);
    }
    FkResult<double> fk;
    forward_kinematics(ep.q0, &fk);
    EXPECT_EQ(ep.ee_start[0], fk.frame[6].p.x);
    EXPECT_EQ(ep.ee_start[1], fk.frame[6].p.y);
    EXPECT_EQ(ep.ee_start[2], fk.frame[6].p.z);
    // The spec's "EE near (0.48, -0.17, 0.49)".
    const double nominal_ee[3] = {0.48, -0.17, 0.49};
    EXPECT_LT(distance3(ep.ee_start, nominal_ee), 0.15);
  }
}

TEST(SampleEpisode, StartPoseNoiseCoversItsRange) {
  double lo = 1.0, hi = -1.0;
  for (const EpisodeSpec& ep : sample_many(Dataset::k3d, 2)) {
    lo = std::min(lo, ep.q0[3] - spec::kStartPose[3]);
    hi = std::max(hi, ep.q0[3] - spec::kStartPose[3]);
  }
  EXPECT_LT(lo, -0.95 * spec::kStartPoseNoise);
  EXPECT_GT(hi, 0.95 * spec::kStartPoseNoise);
}

TEST(SampleEpisode, TargetObeysZoneAndReachabilityRules) {
  for (Dataset dataset : kDatasets) {
    for (const EpisodeSpec& ep : sample_many(dataset, 3)) {
      EXPECT_TRUE(in_zone(ep.target));
      const double from_shoulder = distance3(ep.target, spec::kShoulderPoint);
      EXPECT_GE(from_shoulder, spec::kTargetShoulderMin);
      EXPECT_LE(from_shoulder, spec::kTargetShoulderMax);
      EXPECT_GE(distance3(ep.target, ep.ee_start), spec::kTargetMinFromStartEe);
    }
  }
}

TEST(SampleEpisode, RadiusThirdPointAndFrameFollowTheSpec) {
  for (const EpisodeSpec& ep : sample_many(Dataset::kCombined, 4)) {
    EXPECT_GE(ep.obstacle_radius, spec::kObstacleRadiusMin);
    EXPECT_LE(ep.obstacle_radius, spec::kObstacleRadiusMax);
    EXPECT_TRUE(in_zone(ep.p3));
    LocalFrame expected;
    ASSERT_TRUE(make_local_frame(ep.target, ep.ee_start, ep.p3, &expected));
    EXPECT_TRUE(same_bits(ep.motion.frame.origin, expected.origin));
    EXPECT_TRUE(same_bits(ep.motion.frame.e1, expected.e1));
    EXPECT_TRUE(same_bits(ep.motion.frame.e2, expected.e2));
    EXPECT_TRUE(same_bits(ep.motion.frame.e3, expected.e3));
  }
}

TEST(SampleEpisode, ObstacleClearOfTheRobotAtTimeZero) {
  for (Dataset dataset : kDatasets) {
    for (const EpisodeSpec& ep : sample_many(dataset, 5)) {
      // Recompute independently of the sampler: nominal start + initial perturbation offset.
      double centre[3];
      ep.motion.nominal_position(0.0, centre);
      const Perturbation perturbation = episode_perturbation(ep);
      for (int i = 0; i < 3; ++i) centre[i] += perturbation.offset()[i];
      Frame<double> frames[ur5e::kNumLinks];
      link_frames(ep.q0, frames);
      Segment<double> segments[ur5e::kNumCapsules];
      capsule_segments(frames, segments);
      const double clearance = obstacle_clearance(
          segments, Vec3<double>{centre[0], centre[1], centre[2]}, ep.obstacle_radius);
      EXPECT_GE(clearance, spec::kStartClearance);
      EXPECT_EQ(clearance, ep.start_clearance);
    }
  }
}

TEST(SampleEpisode, InitialPerturbationOffsetReproducibleFromNoiseSeed) {
  for (const EpisodeSpec& ep : sample_many(Dataset::k2d, 6, 200)) {
    const Perturbation perturbation = episode_perturbation(ep);
    EXPECT_EQ(std::memcmp(perturbation.offset(), ep.perturbation_offset0, 3 * sizeof(double)), 0);
    double start[3], nominal[3];
    ep.obstacle_start(start);
    ep.motion.nominal_position(0.0, nominal);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(start[i], nominal[i] + ep.perturbation_offset0[i]);
  }
}

TEST(SampleEpisode, EachDatasetYieldsOnlyAndAllItsTypesUniformly) {
  for (Dataset dataset : kDatasets) {
    const std::vector<MotionType> allowed = dataset_motion_types(dataset);
    std::map<MotionType, int> count;
    for (const EpisodeSpec& ep : sample_many(dataset, 7)) {
      EXPECT_EQ(ep.dataset, dataset);
      EXPECT_NE(std::find(allowed.begin(), allowed.end(), ep.motion.type), allowed.end())
          << dataset_name(dataset) << " drew " << motion_type_name(ep.motion.type);
      ++count[ep.motion.type];
    }
    EXPECT_EQ(count.size(), allowed.size()) << dataset_name(dataset);
    const double expected = static_cast<double>(kDraws) / allowed.size();
    for (const auto& entry : count) {
      // Binomial std is at most sqrt(2000 / 4) ~ 22 draws; allow about 4.5 sigma.
      EXPECT_NEAR(entry.second, expected, 100.0) << motion_type_name(entry.first);
    }
  }
}

TEST(SampleEpisode, MotionParametersWithinTableOne) {
  for (const EpisodeSpec& ep : sample_many(Dataset::kCombined, 8)) {
    const ObstacleMotion& m = ep.motion;
    switch (m.type) {
      case MotionType::kLinearConstant:
        EXPECT_GE(m.speed, spec::kLinearSpeedMin);
        EXPECT_LE(m.speed, spec::kLinearSpeedMax);
        [[fallthrough]];
      case MotionType::kLinearTriangular:
        EXPECT_GE(m.length, spec::kLinearLengthMin);
        EXPECT_LE(m.length, spec::kLinearLengthMax);
        break;
      default:
        EXPECT_GE(m.angular_speed, spec::kAngularSpeedMin);
        EXPECT_LE(m.angular_speed, spec::kAngularSpeedMax);
    }
  }
}

TEST(SampleEpisode, SameSeedAndIndexSameBitsWhateverRanBefore) {
  // Episode 17 alone equals episode 17 drawn after episodes 0..16.
  const std::vector<EpisodeSpec> run = sample_many(Dataset::kCombined, 42, 18);
  Rng alone = episode_rng(42, 17);
  EXPECT_TRUE(same_episode(sample_episode(Dataset::kCombined, alone), run[17]));
  const std::vector<EpisodeSpec> again = sample_many(Dataset::kCombined, 42, 18);
  for (int k = 0; k < 18; ++k) EXPECT_TRUE(same_episode(run[k], again[k])) << k;
}

TEST(SampleEpisode, DifferentSeedOrIndexDifferentEpisode) {
  Rng a = episode_rng(42, 3), b = episode_rng(43, 3), c = episode_rng(42, 4);
  const EpisodeSpec ea = sample_episode(Dataset::kCombined, a);
  const EpisodeSpec eb = sample_episode(Dataset::kCombined, b);
  const EpisodeSpec ec = sample_episode(Dataset::kCombined, c);
  EXPECT_FALSE(same_bits(ea.target, eb.target));
  EXPECT_FALSE(same_bits(ea.target, ec.target));
  EXPECT_NE(ea.noise_seed, eb.noise_seed);
  EXPECT_NE(ea.noise_seed, ec.noise_seed);
}

TEST(SampleEpisode, NoiseStreamsAreDistinct) {
  Rng rng = episode_rng(9, 0);
  const EpisodeSpec ep = sample_episode(Dataset::k1d, rng);
  const NoiseStream streams[] = {NoiseStream::kPerturbation, NoiseStream::kObstacleObservation,
                                 NoiseStream::kJointObservation, NoiseStream::kAction};
  std::vector<uint64_t> first;
  for (NoiseStream s : streams) first.push_back(noise_rng(ep, s).next_u64());
  std::sort(first.begin(), first.end());
  EXPECT_EQ(std::adjacent_find(first.begin(), first.end()), first.end());
  EXPECT_EQ(noise_rng(ep, NoiseStream::kAction).next_u64(),
            noise_rng(ep, NoiseStream::kAction).next_u64());
}

TEST(SampleEpisode, StartStateWithoutAnyClearPhaseIsRedrawn) {
  // Episode 152085 of seed 7 (1d) first draws a target beside the forearm where no phase of the
  // segment clears the robot; the sampler must start over instead of throwing.
  Rng rng = episode_rng(7, 152085);
  EpisodeSpec ep;
  ASSERT_NO_THROW(ep = sample_episode(Dataset::k1d, rng));
  EXPECT_GE(ep.start_clearance, spec::kStartClearance);
}

TEST(RobotObstacleClearance, MatchesCapsuleGeometry) {
  // A sphere centred on the flange overlaps the wrist_3 capsule by its radius plus the capsule's.
  double q[ur5e::kNumJoints];
  for (int j = 0; j < ur5e::kNumJoints; ++j) q[j] = spec::kStartPose[j];
  FkResult<double> fk;
  forward_kinematics(q, &fk);
  const double flange[3] = {fk.frame[6].p.x, fk.frame[6].p.y, fk.frame[6].p.z};
  EXPECT_LT(robot_obstacle_clearance(q, flange, 0.05), -0.05);
  const double far[3] = {5.0, 5.0, 5.0};
  EXPECT_GT(robot_obstacle_clearance(q, far, 0.05), 4.0);
}

}  // namespace
}  // namespace evade
