// Task sampler: draws one benchmark episode's start state (shared/benchmark.md, "Robot", "Target",
// "Obstacle"): start pose, target, obstacle radius, motion and the seed of its noise.
//
// Episode k of seed s comes from episode_rng(s, k) alone, so it is the same episode whichever
// thread runs it and whatever ran before.
#pragma once

#include <cstdint>

#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/ur5e.hpp"
#include "sim/obstacle_motion.hpp"
#include "sim/perturbation.hpp"
#include "sim/rng.hpp"

namespace evade {

// Each rejection loop gives up after this many draws. Target and p3 loops then throw
// std::runtime_error; the phase loop starts a fresh start state instead, because for a few
// targets (about 1 in 10^5, beside the elbow) no phase of the path clears the robot.
constexpr int kMaxSamplerTries = 10000;
// Fresh start states tried before sample_episode throws std::runtime_error.
constexpr int kMaxStartStateTries = 100;

// The independent random streams an episode derives from its noise seed.
enum class NoiseStream : uint64_t {
  kPerturbation = 0,         // smooth offset of the obstacle path
  kObstacleObservation = 1,  // observed obstacle centre
  kJointObservation = 2,     // observed joint angles
  kAction = 3,               // executed action
  kFaults = 4,               // injected faults (evade eval --faults), never in the benchmark
  kPerception = 5,           // perception profile: ranges, capture phase, dropped measurements
};

struct EpisodeSpec {
  Dataset dataset = Dataset::kCombined;
  double q0[ur5e::kNumJoints] = {};  // start joint angles [rad]
  double ee_start[3] = {};           // flange position at q0
  double target[3] = {};
  double obstacle_radius = 0.0;
  double p3[3] = {};  // third point of the motion's local frame
  ObstacleMotion motion;
  uint64_t noise_seed = 0;
  // Perturbation offset at t = 0, i.e. episode_perturbation(*this).offset() (kept for checks).
  double perturbation_offset0[3] = {};
  // Smallest surface distance between obstacle and robot capsules at t = 0 [m].
  double start_clearance = 0.0;

  // True obstacle centre at t = 0: nominal path + initial perturbation offset.
  void obstacle_start(double out[3]) const;
};

// Random source of episode `episode_index` of `seed`.
Rng episode_rng(uint64_t seed, uint64_t episode_index);
// Stream `which` of the episode's noise.
Rng noise_rng(const EpisodeSpec& episode, NoiseStream which);
// The episode's perturbation, in its state at t = 0, stepping at the control period.
Perturbation episode_perturbation(const EpisodeSpec& episode);

// Smallest surface distance between the robot's capsules at joint angles q and a sphere.
double robot_obstacle_clearance(const double q[ur5e::kNumJoints], const double centre[3],
                                double radius);

// Ranges beyond Table I (benchmark v2, item 5: the stress ranges, never trained on): obstacle
// speed parameters (v, a, w) drawn as usual, then scaled; the radius drawn up to radius_max. The
// draws are the same in number and order, so stressed episode k is episode k made harder.
struct SamplerRanges {
  double speed_scale = 1.0;
  double radius_max = spec::kObstacleRadiusMax;  // [m]
  bool is_benchmark() const { return speed_scale == 1.0 && radius_max == spec::kObstacleRadiusMax; }
};
// Benchmark v2, item 5.
inline SamplerRanges stress_ranges() {
  return {1.25, 0.10};
}

// Draws one episode of the dataset: start pose, target (redrawn until admissible), radius, motion
// type, p3 (redrawn while degenerate), motion parameters, noise seed, then the phase and direction
// (redrawn until the obstacle's true start position clears the robot by spec::kStartClearance).
EpisodeSpec sample_episode(Dataset dataset, Rng& rng, const SamplerRanges& ranges = {});

}  // namespace evade
