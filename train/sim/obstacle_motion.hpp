// Obstacle motion types and datasets of the benchmark (shared/benchmark.md, "Obstacle", Table I).
//
// A motion is plain data: its type, the local frame at the target and the sampled parameters. The
// nominal path is a pure function of time, so the environment may evaluate it at any instant
// (control steps or physics substeps) and two runs with the same parameters agree bit for bit.
// The perturbation offset on top of it lives in perturbation.hpp.
#pragma once

#include <string>
#include <vector>

#include "sim/rng.hpp"

namespace evade {

enum class MotionType { kLinearConstant, kLinearTriangular, kCircular, kElliptical, kHelical };
constexpr int kNumMotionTypes = 5;

// "linear-constant", "linear-triangular", "circular", "elliptical", "helical".
const char* motion_type_name(MotionType type);
bool parse_motion_type(const std::string& name, MotionType* out);

enum class Dataset { k1d, k2d, k3d, kCombined };

// "1d", "2d", "3d", "combined".
const char* dataset_name(Dataset dataset);
bool parse_dataset(const std::string& name, Dataset* out);
// The motion types an episode of the dataset draws from (uniformly), in enum order.
std::vector<MotionType> dataset_motion_types(Dataset dataset);

// Orthonormal frame at the target: e1 = unit(ee_start - target), e2 = unit(component of
// p3 - target orthogonal to e1), e3 = e1 x e2 (the screw axis of the helix).
struct LocalFrame {
  double origin[3];
  double e1[3];
  double e2[3];
  double e3[3];
};

// Below this length of the component of p3 - target orthogonal to e1 [m], e2 is ill-conditioned
// and the sampler draws p3 again.
constexpr double kMinFrameOrthogonal = 1e-3;

// Builds the frame; false (and *out untouched) if ee_start coincides with the target or p3 is
// within kMinFrameOrthogonal of the line through target and ee_start.
bool make_local_frame(const double target[3], const double ee_start[3], const double p3[3],
                      LocalFrame* out);

struct ObstacleMotion {
  MotionType type = MotionType::kLinearConstant;
  LocalFrame frame = {};
  // Linear types: segment length l along e1 [m]; linear-constant speed v [m/s];
  // linear-triangular acceleration a [m/s^2]. Zero for the other types.
  double length = 0.0;
  double speed = 0.0;
  double accel = 0.0;
  // Rotational types: angular speed w [rad/s] and semi-axes along e1, e2 [m] (equal for circle
  // and helix); helical: peak-to-peak height along e3 [m] and axial frequency / w.
  double angular_speed = 0.0;
  double semi_axis1 = 0.0;
  double semi_axis2 = 0.0;
  double helix_height = 0.0;
  double axial_ratio = 0.0;
  // Where on its cycle the motion starts, [0, 2 pi): linear types map it to the fraction
  // phase / (2 pi) of the to-and-fro period, rotational types start at angle phase.
  double phase = 0.0;
  // Helical: start angle of the axial oscillation, [0, 2 pi).
  double axial_phase = 0.0;
  // +1 or -1: sense of travel (linear: mirrors the path through the target; rotational: sense
  // of rotation from e1 towards e2).
  int direction = 1;

  // Nominal (unperturbed) centre at time t [s] since the episode start, world frame.
  void nominal_position(double t, double out[3]) const;
  // Its time derivative (one-sided at the turning points of the linear types).
  void nominal_velocity(double t, double out[3]) const;
  // Linear types: duration of one sweep from one end of the segment to the other [s].
  double sweep_time() const;
};

// Draws the type's parameters from the Table I ranges (benchmark_spec.hpp), then the phase and
// direction (redraw_phase).
ObstacleMotion sample_motion(MotionType type, const LocalFrame& frame, Rng& rng);
// Draws phase, axial phase (helical) and direction afresh; the sampler calls it until the
// obstacle starts clear of the robot.
void redraw_phase(ObstacleMotion* motion, Rng& rng);

}  // namespace evade
