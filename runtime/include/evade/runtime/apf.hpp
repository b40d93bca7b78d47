// Artificial potential field (APF) controller for the UR5e: the paper's eq. 1 and 2 in velocity
// form, with an obstacle-velocity look-ahead for fast obstacles. Templated on the scalar: float
// for firmware (only + - * / sqrt and comparisons, so float results are bit-exact like the rest of
// the runtime), double for the host, ceres::Jet for fitting the parameters (train/apf_fit.hpp).
// Heap-free, exception-free. docs/apf.md has the derivation and the fitted parameter files.
//
// One call, per 100 Hz cycle:
//   attraction  v_att = softclip(k_att (target - flange), v_max)        (-grad of eq. 1, saturated)
//   per reference point i (10, ur5e.hpp), n_i = unit(p_i - c):
//     d_i      = |p_i - c| - r                                           (distance to the surface)
//     a_i      = max_s(v_obs . n_i, 0)                                   (obstacle approach speed)
//     e_i      = max_s(d_i - t_pred a_i, kApfMinDistance)                (look-ahead distance)
//     m_i      = k_rep (1/e_i - 1/d0) / e_i^2  if e_i < d0, else 0      (-grad of eq. 2)
//     v_rep_i  = softclip(m_i, v_rep_max) n_i
//   qdot = J_flange^# v_att + sum_i J_i^# v_rep_i,  J^# = J^T (J J^T + damping^2 I)^-1
//   qdot_j = softclip(qdot_j, pi)                                        (|qdot_j| < pi always)
// softclip(x, s) = x / (1 + (x/s)^4)^(1/4) is smooth, odd, ~identity below s and bounded by s;
// max_s is a smooth maximum. The look-ahead shortens the distance of the points the obstacle is
// moving toward, i.e. the influence region stretches along the obstacle's velocity.
#pragma once

// std::sqrt only: IEEE-754 requires it correctly rounded, so it is bit-exact everywhere, and with
// -fno-math-errno it compiles to vsqrt on the M7 (firmware_m7_image fails on any libm symbol).
#include <cmath>

#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/strict_fp.hpp"
#include "evade/runtime/ur5e.hpp"
#include "evade/runtime/vec3.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

template <class T>
struct ApfParams {
  T k_att;      // [1/s]   attractive gain on the flange-target error
  T v_max;      // [m/s]   saturation of the attractive flange speed
  T k_rep;      // [m^3/s] repulsive gain of eq. 2
  T d0;         // [m]     radius of influence, from the obstacle surface
  T v_rep_max;  // [m/s]   saturation of each point's repulsive speed
  T t_pred;     // [s]     look-ahead on the obstacle's approach speed (0: plain eq. 2)
  T damping;    // [m]     damped least-squares lambda of the pseudo-inverses
};

constexpr int kApfNumParams = 7;

// Name, unit, admissible range and hand-picked default of each parameter, in struct order. The
// range is what parameter files may hold and what the fits search (in log space).
struct ApfParamInfo {
  const char* name;
  const char* unit;
  double lower;
  double upper;
  double hand_picked;
};
// clang-format off
constexpr ApfParamInfo kApfParamInfo[kApfNumParams] = {
    {"k_att",     "1/s",   0.2,   50.0, 5.0},
    {"v_max",     "m/s",   0.05,  5.0,  1.5},
    {"k_rep",     "m^3/s", 1e-6,  0.1,  5e-4},
    {"d0",        "m",     0.01,  0.5,  0.1},
    {"v_rep_max", "m/s",   0.05,  5.0,  2.0},
    {"t_pred",    "s",     0.001, 1.0,  0.1},
    {"damping",   "m",     0.002, 2.0,  0.05},
};
// clang-format on

// Fixed constants of the formulation (not fitted).
constexpr double kApfMinDistance = 0.005;        // [m]   floor of the look-ahead distance e_i
constexpr double kApfDistanceSmoothing = 0.005;  // [m]   width of that smooth floor
constexpr double kApfApproachSmoothing = 0.05;   // [m/s] width of the smooth max(v . n, 0)

// Parameter i by index (struct order), for fits and file I/O.
template <class T>
inline T& apf_param(ApfParams<T>& p, int i) {
  switch (i) {
    case 0:
      return p.k_att;
    case 1:
      return p.v_max;
    case 2:
      return p.k_rep;
    case 3:
      return p.d0;
    case 4:
      return p.v_rep_max;
    case 5:
      return p.t_pred;
    default:
      return p.damping;
  }
}
template <class T>
inline const T& apf_param(const ApfParams<T>& p, int i) {
  return apf_param(const_cast<ApfParams<T>&>(p), i);  // same mapping; nothing is modified
}

template <class T>
inline ApfParams<T> apf_hand_picked_params() {
  ApfParams<T> p;
  for (int i = 0; i < kApfNumParams; ++i) apf_param(p, i) = T(kApfParamInfo[i].hand_picked);
  return p;
}

// Converts between scalars (e.g. double file values -> float firmware parameters).
template <class To, class From>
inline ApfParams<To> apf_params_cast(const ApfParams<From>& p) {
  ApfParams<To> out;
  for (int i = 0; i < kApfNumParams; ++i) apf_param(out, i) = static_cast<To>(apf_param(p, i));
  return out;
}

// Index of the first parameter that is non-finite or outside its admissible range, -1 if none.
template <class T>
inline int apf_first_invalid_param(const ApfParams<T>& p) {
  for (int i = 0; i < kApfNumParams; ++i) {
    // Compared in T, so a double file value at a bound stays admissible after rounding to float.
    const T v = apf_param(p, i);
    if (!(v >= T(kApfParamInfo[i].lower) && v <= T(kApfParamInfo[i].upper)))
      return i;  // NaN fails too
  }
  return -1;
}

// Per-call details, for tests, logging and the supervisor. Filled only when requested.
template <class T>
struct ApfTerms {
  Vec3<T> v_att;                                    // saturated attractive flange velocity [m/s]
  T distance[ur5e::kNumReferencePoints];            // d_i [m]
  T lookahead_distance[ur5e::kNumReferencePoints];  // e_i [m]
  T rep_speed[ur5e::kNumReferencePoints];           // softclip(m_i) [m/s]
  T qdot_att[ur5e::kNumJoints];                     // J_flange^# v_att
  T qdot_rep[ur5e::kNumJoints];                     // sum_i J_i^# v_rep_i
  T min_distance;                                   // min_i d_i
  int active_points;                                // points with e_i < d0
};

namespace apf_detail {

template <class T>
inline T soft_clip(const T& x, const T& limit) {
  using std::sqrt;
  const T u = x / limit;
  const T u2 = u * u;
  return x / sqrt(sqrt(T(1) + u2 * u2));
}

// Smooth max(x, floor): 0.5 (x + f + sqrt((x - f)^2 + w^2)); > both, and -> max as w -> 0.
template <class T>
inline T smooth_max(const T& x, const T& floor, const T& width) {
  using std::sqrt;
  const T diff = x - floor;
  return T(0.5) * ((x + floor) + sqrt(diff * diff + width * width));
}

// w = (J J^T + lambda^2 I)^-1 v, then adds J^T w to qdot (the damped pseudo-inverse J^# v).
// A is symmetric positive definite for lambda > 0, so the adjugate solve never divides by zero.
template <class T>
inline void add_damped_pinv(const T J[3][ur5e::kNumJoints], const T& lambda2, const Vec3<T>& v,
                            T qdot[ur5e::kNumJoints]) {
  T A[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      T s = r == c ? lambda2 : T(0);
      for (int j = 0; j < ur5e::kNumJoints; ++j) s = s + J[r][j] * J[c][j];
      A[r][c] = s;
    }
  }
  const T c00 = A[1][1] * A[2][2] - A[1][2] * A[2][1];
  const T c01 = A[1][2] * A[2][0] - A[1][0] * A[2][2];
  const T c02 = A[1][0] * A[2][1] - A[1][1] * A[2][0];
  const T det = (A[0][0] * c00 + A[0][1] * c01) + A[0][2] * c02;
  const T inv[3][3] = {
      {c00, A[0][2] * A[2][1] - A[0][1] * A[2][2], A[0][1] * A[1][2] - A[0][2] * A[1][1]},
      {c01, A[0][0] * A[2][2] - A[0][2] * A[2][0], A[0][2] * A[1][0] - A[0][0] * A[1][2]},
      {c02, A[0][1] * A[2][0] - A[0][0] * A[2][1], A[0][0] * A[1][1] - A[0][1] * A[1][0]}};
  const T vv[3] = {v.x, v.y, v.z};
  T w[3];
  for (int r = 0; r < 3; ++r)
    w[r] = ((inv[r][0] * vv[0] + inv[r][1] * vv[1]) + inv[r][2] * vv[2]) / det;
  for (int j = 0; j < ur5e::kNumJoints; ++j)
    qdot[j] = qdot[j] + ((J[0][j] * w[0] + J[1][j] * w[1]) + J[2][j] * w[2]);
}

}  // namespace apf_detail

// One APF cycle: joint angles q [rad], target and obstacle centre [m] (base frame), obstacle
// radius [m] and estimated velocity [m/s] -> joint velocity command qdot [rad/s], |qdot_j| < pi.
// Parameters must be in their admissible range (apf_first_invalid_param); inputs finite (the
// supervisor checks them on the robot). No branch depends on anything but comparisons, so
// ceres::Jet derivatives are exact wherever the function is differentiable.
template <class T>
inline void apf_joint_velocity(const ApfParams<T>& p, const T q[ur5e::kNumJoints],
                               const T target[3], const T centre[3], const T& radius,
                               const T velocity[3], T qdot[ur5e::kNumJoints],
                               ApfTerms<T>* terms = nullptr) {
  using std::sqrt;
  FkResult<T> fk;
  forward_kinematics(q, &fk);
  const T lambda2 = p.damping * p.damping;
  T J[3][ur5e::kNumJoints];

  // Attraction on the flange (eq. 1 gradient), speed saturated smoothly at v_max.
  const Vec3<T> flange = fk.frame[ur5e::kNumJoints].p;
  const Vec3<T> err{target[0] - flange.x, target[1] - flange.y, target[2] - flange.z};
  // softclip on the norm; |e|^4 = (|e|^2)^2 avoids the sqrt's singular derivative at e = 0.
  const T s2 = (p.k_att * p.k_att) * norm_squared(err) / (p.v_max * p.v_max);
  const Vec3<T> v_att = (p.k_att / sqrt(sqrt(T(1) + s2 * s2))) * err;
  T qdot_att[ur5e::kNumJoints] = {T(0), T(0), T(0), T(0), T(0), T(0)};
  point_jacobian(fk.frame, ur5e::kNumJoints, flange, J);
  apf_detail::add_damped_pinv(J, lambda2, v_att, qdot_att);

  // Repulsion on every reference point within d0 of the obstacle surface (eq. 2 gradient).
  const Vec3<T> c{centre[0], centre[1], centre[2]};
  const Vec3<T> vel{velocity[0], velocity[1], velocity[2]};
  T qdot_rep[ur5e::kNumJoints] = {T(0), T(0), T(0), T(0), T(0), T(0)};
  T min_distance = T(1e9);
  int active = 0;
  for (int k = 0; k < ur5e::kNumReferencePoints; ++k) {
    const Vec3<T> rel = fk.points[k] - c;
    const T centre_dist = sqrt(norm_squared(rel) + T(1e-12));  // > 0: n stays defined
    const Vec3<T> n = (T(1) / centre_dist) * rel;
    const T d = centre_dist - radius;
    const T approach = apf_detail::smooth_max(dot(vel, n), T(0), T(kApfApproachSmoothing));
    const T e = apf_detail::smooth_max(d - p.t_pred * approach, T(kApfMinDistance),
                                       T(kApfDistanceSmoothing));
    T speed = T(0);
    if (e < p.d0) {
      const T inv_e = T(1) / e;
      const T m = p.k_rep * (inv_e - T(1) / p.d0) * (inv_e * inv_e);
      speed = apf_detail::soft_clip(m, p.v_rep_max);
      reference_point_jacobian(fk, k, J);
      apf_detail::add_damped_pinv(J, lambda2, speed * n, qdot_rep);
      ++active;
    }
    if (d < min_distance) min_distance = d;
    if (terms) {
      terms->distance[k] = d;
      terms->lookahead_distance[k] = e;
      terms->rep_speed[k] = speed;
    }
  }

  const T limit = T(ur5e::kMaxJointSpeed);
  for (int j = 0; j < ur5e::kNumJoints; ++j)
    qdot[j] = apf_detail::soft_clip(qdot_att[j] + qdot_rep[j], limit);
  if (terms) {
    terms->v_att = v_att;
    for (int j = 0; j < ur5e::kNumJoints; ++j) {
      terms->qdot_att[j] = qdot_att[j];
      terms->qdot_rep[j] = qdot_rep[j];
    }
    terms->min_distance = min_distance;
    terms->active_points = active;
  }
}

}  // namespace evade
EVADE_STRICT_FP_END
