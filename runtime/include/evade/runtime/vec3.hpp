// Minimal fixed-size 3-vector and rigid transform, templated on the scalar (float, double, Jet).
// Operation order is written out so float results are bit-exact (docs/arithmetic.md).
#pragma once

#include "evade/runtime/strict_fp.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

template <class T>
struct Vec3 {
  T x, y, z;
};

template <class T>
inline Vec3<T> operator+(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
inline Vec3<T> operator-(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
inline Vec3<T> operator*(const T& s, const Vec3<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class T>
inline T dot(const Vec3<T>& a, const Vec3<T>& b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
template <class T>
inline Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T>
inline T norm_squared(const Vec3<T>& a) {
  return dot(a, a);
}

// Rigid transform: rotation R (row-major, columns are the frame axes) and origin p.
template <class T>
struct Frame {
  T R[3][3];
  Vec3<T> p;
};

// Point given in the frame's coordinates -> parent coordinates: R * v + p.
template <class T>
inline Vec3<T> apply(const Frame<T>& f, const Vec3<T>& v) {
  return {((f.R[0][0] * v.x + f.R[0][1] * v.y) + f.R[0][2] * v.z) + f.p.x,
          ((f.R[1][0] * v.x + f.R[1][1] * v.y) + f.R[1][2] * v.z) + f.p.y,
          ((f.R[2][0] * v.x + f.R[2][1] * v.y) + f.R[2][2] * v.z) + f.p.z};
}

// Frame axis j (column j of R).
template <class T>
inline Vec3<T> axis(const Frame<T>& f, int j) {
  return {f.R[0][j], f.R[1][j], f.R[2][j]};
}

}  // namespace evade
EVADE_STRICT_FP_END
