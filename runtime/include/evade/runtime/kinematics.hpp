// Analytic UR5e forward kinematics and reference-point Jacobians, templated on the scalar.
//
// float uses the deterministic sin/cos (bit-exact everywhere), double uses std::sin/cos, and
// ceres::Jet its own overloads, so the same code serves firmware, tests and Ceres fitting.
#pragma once

#include "evade/runtime/det_math.hpp"
#include "evade/runtime/strict_fp.hpp"
#include "evade/runtime/ur5e.hpp"
#include "evade/runtime/vec3.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

// All link frames (frame[0] = base = identity, frame[6] = flange) and the reference points.
template <class T>
struct FkResult {
  Frame<T> frame[ur5e::kNumLinks];
  Vec3<T> points[ur5e::kNumReferencePoints];
};

template <class T>
inline Vec3<T> to_vec3(const double (&p)[3]) {
  return {T(p[0]), T(p[1]), T(p[2])};
}

// Frame i from frame i-1 for one DH row. With alpha in {0, +-pi/2} the rotation
// Rz(q) * Rx(alpha) only permutes and signs axes, so it is written out instead of multiplied.
template <class T>
inline void dh_step(const Frame<T>& prev, const ur5e::DhRow& dh, const T& s, const T& c,
                    Frame<T>* next) {
  const Vec3<T> x0 = axis(prev, 0), y0 = axis(prev, 1), z0 = axis(prev, 2);
  const Vec3<T> x = c * x0 + s * y0;  // Rz(q): x
  const Vec3<T> y = c * y0 - s * x0;  //        y
  Vec3<T> y_new = y, z_new = z0;      // alpha = 0
  if (dh.sin_alpha == 1) {            // alpha = +pi/2: y <- z0, z <- -y
    y_new = z0;
    z_new = T(-1) * y;
  } else if (dh.sin_alpha == -1) {  // alpha = -pi/2: y <- -z0, z <- y
    y_new = T(-1) * z0;
    z_new = y;
  }
  const Vec3<T> p = (prev.p + T(dh.d) * z0) + T(dh.a) * x;
  const Vec3<T> cols[3] = {x, y_new, z_new};
  for (int j = 0; j < 3; ++j) {
    next->R[0][j] = cols[j].x;
    next->R[1][j] = cols[j].y;
    next->R[2][j] = cols[j].z;
  }
  next->p = p;
}

template <class T>
inline void identity_frame(Frame<T>* f) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) f->R[i][j] = T(i == j ? 1 : 0);
  f->p = {T(0), T(0), T(0)};
}

// Link frames only (no reference points).
template <class T>
inline void link_frames(const T q[ur5e::kNumJoints], Frame<T> frame[ur5e::kNumLinks]) {
  identity_frame(&frame[0]);
  for (int i = 0; i < ur5e::kNumJoints; ++i) {
    T s, c;
    sin_cos(q[i], &s, &c);
    dh_step(frame[i], ur5e::kDh[i], s, c, &frame[i + 1]);
  }
}

// Position of a point given in link `link`'s frame.
template <class T>
inline Vec3<T> point_on_link(const Frame<T> frame[ur5e::kNumLinks], int link,
                             const double (&p_local)[3]) {
  return apply(frame[link], to_vec3<T>(p_local));
}

// Full forward kinematics: link frames and the 10 reference points, base frame.
template <class T>
inline void forward_kinematics(const T q[ur5e::kNumJoints], FkResult<T>* out) {
  link_frames(q, out->frame);
  for (int k = 0; k < ur5e::kNumReferencePoints; ++k) {
    const ur5e::ReferencePoint& rp = ur5e::kReferencePoints[k];
    out->points[k] = point_on_link(out->frame, rp.link, rp.p);
  }
}

// Positional Jacobian J (3x6, row-major) of the world point p rigidly attached to link `link`:
// column j is z_j x (p - o_j) for the joints j < link that move it, zero for the others.
template <class T>
inline void point_jacobian(const Frame<T> frame[ur5e::kNumLinks], int link, const Vec3<T>& p,
                           T J[3][ur5e::kNumJoints]) {
  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    Vec3<T> col{T(0), T(0), T(0)};
    if (j < link) col = cross(axis(frame[j], 2), p - frame[j].p);
    J[0][j] = col.x;
    J[1][j] = col.y;
    J[2][j] = col.z;
  }
}

// Jacobian of reference point k (uses the positions computed by forward_kinematics).
template <class T>
inline void reference_point_jacobian(const FkResult<T>& fk, int k, T J[3][ur5e::kNumJoints]) {
  point_jacobian(fk.frame, ur5e::kReferencePoints[k].link, fk.points[k], J);
}

}  // namespace evade
EVADE_STRICT_FP_END
