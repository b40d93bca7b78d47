#include "sim/task_sampler.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/robot_geometry.hpp"

namespace evade {
namespace {

double distance3(const double a[3], const double b[3]) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

void draw_in_zone(Rng& rng, double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = rng.uniform(spec::kZoneLo[i], spec::kZoneHi[i]);
}

[[noreturn]] void give_up(const char* what, Dataset dataset) {
  throw std::runtime_error(std::string("sample_episode(") + dataset_name(dataset) + "): " + what +
                           " not found in " + std::to_string(kMaxSamplerTries) + " draws");
}

// The target rules: within reach of the shoulder and not already at the end-effector.
bool target_admissible(const double target[3], const double ee_start[3]) {
  const double from_shoulder = distance3(target, spec::kShoulderPoint);
  return from_shoulder >= spec::kTargetShoulderMin && from_shoulder <= spec::kTargetShoulderMax &&
         distance3(target, ee_start) >= spec::kTargetMinFromStartEe;
}

// One attempt at a start state; false if no phase puts the obstacle clear of the robot (the target
// can sit so close to the arm that the whole path is too near it).
bool try_sample_episode(Dataset dataset, Rng& rng, const SamplerRanges& ranges, EpisodeSpec* out) {
  EpisodeSpec& ep = *out;
  ep = EpisodeSpec();
  ep.dataset = dataset;

  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    ep.q0[j] = spec::kStartPose[j] + rng.uniform(-spec::kStartPoseNoise, spec::kStartPoseNoise);
  }
  FkResult<double> fk;
  forward_kinematics(ep.q0, &fk);
  const Vec3<double>& flange = fk.frame[ur5e::kNumLinks - 1].p;
  ep.ee_start[0] = flange.x;
  ep.ee_start[1] = flange.y;
  ep.ee_start[2] = flange.z;

  int tries = 0;
  do {
    if (++tries > kMaxSamplerTries) give_up("admissible target", dataset);
    draw_in_zone(rng, ep.target);
  } while (!target_admissible(ep.target, ep.ee_start));

  ep.obstacle_radius = rng.uniform(spec::kObstacleRadiusMin, ranges.radius_max);

  const std::vector<MotionType> types = dataset_motion_types(dataset);
  const MotionType type = types[rng.below(types.size())];

  LocalFrame frame;
  tries = 0;
  do {
    if (++tries > kMaxSamplerTries) give_up("non-degenerate third point p3", dataset);
    draw_in_zone(rng, ep.p3);
  } while (!make_local_frame(ep.target, ep.ee_start, ep.p3, &frame));

  ep.motion = sample_motion(type, frame, rng);
  ep.motion.speed *= ranges.speed_scale;
  ep.motion.accel *= ranges.speed_scale;
  ep.motion.angular_speed *= ranges.speed_scale;

  // The noise seed comes before the phase loop: the initial perturbation offset is part of the
  // obstacle's true start position that has to clear the robot.
  ep.noise_seed = rng.next_u64();
  const Perturbation perturbation = episode_perturbation(ep);
  for (int i = 0; i < 3; ++i) ep.perturbation_offset0[i] = perturbation.offset()[i];

  for (tries = 0; tries < kMaxSamplerTries; ++tries) {
    if (tries > 0) redraw_phase(&ep.motion, rng);
    double centre[3];
    ep.obstacle_start(centre);
    ep.start_clearance = robot_obstacle_clearance(ep.q0, centre, ep.obstacle_radius);
    if (ep.start_clearance >= spec::kStartClearance) return true;
  }
  return false;
}

}  // namespace

void EpisodeSpec::obstacle_start(double out[3]) const {
  motion.nominal_position(0.0, out);
  for (int i = 0; i < 3; ++i) out[i] += perturbation_offset0[i];
}

Rng episode_rng(uint64_t seed, uint64_t episode_index) {
  return Rng::stream(seed, episode_index);
}

Rng noise_rng(const EpisodeSpec& episode, NoiseStream which) {
  return Rng::stream(episode.noise_seed, static_cast<uint64_t>(which));
}

Perturbation episode_perturbation(const EpisodeSpec& episode) {
  return Perturbation(noise_rng(episode, NoiseStream::kPerturbation));
}

double robot_obstacle_clearance(const double q[ur5e::kNumJoints], const double centre[3],
                                double radius) {
  Frame<double> frames[ur5e::kNumLinks];
  link_frames(q, frames);
  Segment<double> segments[ur5e::kNumCapsules];
  capsule_segments(frames, segments);
  return obstacle_clearance(segments, Vec3<double>{centre[0], centre[1], centre[2]}, radius);
}

EpisodeSpec sample_episode(Dataset dataset, Rng& rng, const SamplerRanges& ranges) {
  EpisodeSpec ep;
  for (int attempt = 0; attempt < kMaxStartStateTries; ++attempt) {
    if (try_sample_episode(dataset, rng, ranges, &ep)) return ep;
  }
  throw std::runtime_error(std::string("sample_episode(") + dataset_name(dataset) +
                           "): no start state with the obstacle clear of the robot in " +
                           std::to_string(kMaxStartStateTries) + " attempts");
}

}  // namespace evade
