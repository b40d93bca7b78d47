#include "sim/obstacle_motion.hpp"

#include <cmath>

#include "evade/runtime/benchmark_spec.hpp"

namespace evade {
namespace {

constexpr double kTwoPi = 2.0 * spec::kPi;

struct MotionTypeName {
  MotionType type;
  const char* name;
};
constexpr MotionTypeName kMotionTypeNames[kNumMotionTypes] = {
    {MotionType::kLinearConstant, "linear-constant"},
    {MotionType::kLinearTriangular, "linear-triangular"},
    {MotionType::kCircular, "circular"},
    {MotionType::kElliptical, "elliptical"},
    {MotionType::kHelical, "helical"},
};

struct DatasetName {
  Dataset dataset;
  const char* name;
};
constexpr DatasetName kDatasetNames[] = {
    {Dataset::k1d, "1d"},
    {Dataset::k2d, "2d"},
    {Dataset::k3d, "3d"},
    {Dataset::kCombined, "combined"},
};

bool is_linear(MotionType type) {
  return type == MotionType::kLinearConstant || type == MotionType::kLinearTriangular;
}

double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// out = origin + c1 e1 + c2 e2 + c3 e3 (c* in frame coordinates).
void frame_point(const LocalFrame& f, double c1, double c2, double c3, double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = f.origin[i] + c1 * f.e1[i] + c2 * f.e2[i] + c3 * f.e3[i];
}

void frame_vector(const LocalFrame& f, double c1, double c2, double c3, double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = c1 * f.e1[i] + c2 * f.e2[i] + c3 * f.e3[i];
}

// Coordinate along e1 and its rate, tau in [0, sweep) into a forward sweep from -l/2 to +l/2.
void sweep_progress(const ObstacleMotion& m, double tau, double* s, double* ds) {
  const double half = 0.5 * m.length;
  if (m.type == MotionType::kLinearConstant) {
    *s = -half + m.speed * tau;
    *ds = m.speed;
    return;
  }
  // Triangular speed profile: accelerate for the first half of the sweep, decelerate after.
  const double sweep = m.sweep_time();
  if (tau <= 0.5 * sweep) {
    *s = -half + 0.5 * m.accel * tau * tau;
    *ds = m.accel * tau;
  } else {
    const double left = sweep - tau;
    *s = half - 0.5 * m.accel * left * left;
    *ds = m.accel * left;
  }
}

// Coordinate along e1 and its rate for the to-and-fro motion at time t.
void linear_state(const ObstacleMotion& m, double t, double* s, double* ds) {
  const double sweep = m.sweep_time();
  const double period = 2.0 * sweep;
  double c = std::fmod(t + m.phase / kTwoPi * period, period);
  if (c < 0.0) c += period;
  if (c < sweep) {
    sweep_progress(m, c, s, ds);
  } else {
    // The way back retraces the forward sweep in reverse (the profile is symmetric).
    sweep_progress(m, period - c, s, ds);
    *ds = -*ds;
  }
  *s *= m.direction;
  *ds *= m.direction;
}

}  // namespace

const char* motion_type_name(MotionType type) {
  for (const MotionTypeName& entry : kMotionTypeNames) {
    if (entry.type == type) return entry.name;
  }
  return "unknown";
}

bool parse_motion_type(const std::string& name, MotionType* out) {
  for (const MotionTypeName& entry : kMotionTypeNames) {
    if (name == entry.name) {
      *out = entry.type;
      return true;
    }
  }
  return false;
}

const char* dataset_name(Dataset dataset) {
  for (const DatasetName& entry : kDatasetNames) {
    if (entry.dataset == dataset) return entry.name;
  }
  return "unknown";
}

bool parse_dataset(const std::string& name, Dataset* out) {
  for (const DatasetName& entry : kDatasetNames) {
    if (name == entry.name) {
      *out = entry.dataset;
      return true;
    }
  }
  return false;
}

std::vector<MotionType> dataset_motion_types(Dataset dataset) {
  switch (dataset) {
    case Dataset::k1d:
      return {MotionType::kLinearConstant, MotionType::kLinearTriangular};
    case Dataset::k2d:
      return {MotionType::kCircular, MotionType::kElliptical};
    case Dataset::k3d:
      return {MotionType::kHelical};
    case Dataset::kCombined:
      break;
  }
  return {MotionType::kLinearConstant, MotionType::kLinearTriangular, MotionType::kCircular,
          MotionType::kElliptical, MotionType::kHelical};
}

bool make_local_frame(const double target[3], const double ee_start[3], const double p3[3],
                      LocalFrame* out) {
  double e1[3], w[3];
  for (int i = 0; i < 3; ++i) e1[i] = ee_start[i] - target[i];
  const double n1 = std::sqrt(dot3(e1, e1));
  if (!(n1 > 0.0)) return false;
  for (double& v : e1) v /= n1;
  // Gram-Schmidt: the part of p3 - target orthogonal to e1.
  for (int i = 0; i < 3; ++i) w[i] = p3[i] - target[i];
  const double along = dot3(w, e1);
  for (int i = 0; i < 3; ++i) w[i] -= along * e1[i];
  const double n2 = std::sqrt(dot3(w, w));
  if (!(n2 >= kMinFrameOrthogonal)) return false;
  LocalFrame f;
  for (int i = 0; i < 3; ++i) {
    f.origin[i] = target[i];
    f.e1[i] = e1[i];
    f.e2[i] = w[i] / n2;
  }
  f.e3[0] = f.e1[1] * f.e2[2] - f.e1[2] * f.e2[1];
  f.e3[1] = f.e1[2] * f.e2[0] - f.e1[0] * f.e2[2];
  f.e3[2] = f.e1[0] * f.e2[1] - f.e1[1] * f.e2[0];
  *out = f;
  return true;
}

double ObstacleMotion::sweep_time() const {
  if (type == MotionType::kLinearConstant) return length / speed;
  if (type == MotionType::kLinearTriangular) return 2.0 * std::sqrt(length / accel);
  return 0.0;
}

void ObstacleMotion::nominal_position(double t, double out[3]) const {
  if (is_linear(type)) {
    double s, ds;
    linear_state(*this, t, &s, &ds);
    frame_point(frame, s, 0.0, 0.0, out);
    return;
  }
  const double angle = phase + direction * angular_speed * t;
  const double axial = 0.5 * helix_height * std::sin(axial_phase + axial_ratio * angular_speed * t);
  frame_point(frame, semi_axis1 * std::cos(angle), semi_axis2 * std::sin(angle), axial, out);
}

void ObstacleMotion::nominal_velocity(double t, double out[3]) const {
  if (is_linear(type)) {
    double s, ds;
    linear_state(*this, t, &s, &ds);
    frame_vector(frame, ds, 0.0, 0.0, out);
    return;
  }
  const double rate = direction * angular_speed;
  const double angle = phase + rate * t;
  const double axial_rate = axial_ratio * angular_speed;
  const double axial_speed =
      0.5 * helix_height * axial_rate * std::cos(axial_phase + axial_rate * t);
  frame_vector(frame, -semi_axis1 * rate * std::sin(angle), semi_axis2 * rate * std::cos(angle),
               axial_speed, out);
}

void redraw_phase(ObstacleMotion* motion, Rng& rng) {
  motion->phase = rng.uniform(0.0, kTwoPi);
  motion->axial_phase = motion->type == MotionType::kHelical ? rng.uniform(0.0, kTwoPi) : 0.0;
  motion->direction = rng.uniform() < 0.5 ? 1 : -1;
}

ObstacleMotion sample_motion(MotionType type, const LocalFrame& frame, Rng& rng) {
  ObstacleMotion m;
  m.type = type;
  m.frame = frame;
  switch (type) {
    case MotionType::kLinearConstant:
      m.length = rng.uniform(spec::kLinearLengthMin, spec::kLinearLengthMax);
      m.speed = rng.uniform(spec::kLinearSpeedMin, spec::kLinearSpeedMax);
      break;
    case MotionType::kLinearTriangular:
      m.length = rng.uniform(spec::kLinearLengthMin, spec::kLinearLengthMax);
      m.accel = rng.uniform(spec::kTriangularAccelMin, spec::kTriangularAccelMax);
      break;
    case MotionType::kCircular:
      m.angular_speed = rng.uniform(spec::kAngularSpeedMin, spec::kAngularSpeedMax);
      m.semi_axis1 = spec::kCircleRadius;
      m.semi_axis2 = spec::kCircleRadius;
      break;
    case MotionType::kElliptical:
      m.angular_speed = rng.uniform(spec::kAngularSpeedMin, spec::kAngularSpeedMax);
      m.semi_axis1 = spec::kEllipseSemiAxis1;
      m.semi_axis2 = spec::kEllipseSemiAxis2;
      break;
    case MotionType::kHelical:
      m.angular_speed = rng.uniform(spec::kAngularSpeedMin, spec::kAngularSpeedMax);
      m.semi_axis1 = spec::kCircleRadius;
      m.semi_axis2 = spec::kCircleRadius;
      m.helix_height = spec::kHelixHeight;
      m.axial_ratio = spec::kHelixAxialRatio;
      break;
  }
  redraw_phase(&m, rng);
  return m;
}

}  // namespace evade
