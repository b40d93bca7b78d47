// Closest-point distances between points, segments and capsules, templated on the scalar.
// Segment-segment follows Ericson, "Real-Time Collision Detection", sec. 5.1.9.
#pragma once

// std::sqrt only: IEEE-754 requires it correctly rounded, so it is bit-exact everywhere, and with
// -fno-math-errno it compiles to vsqrt on the M7 (firmware_m7_image fails on any libm symbol).
#include <cmath>

#include "evade/runtime/strict_fp.hpp"
#include "evade/runtime/vec3.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

template <class T>
inline T clamp01(const T& v) {
  return v < T(0) ? T(0) : (v > T(1) ? T(1) : v);
}

template <class T>
inline T distance(const Vec3<T>& a, const Vec3<T>& b) {
  using std::sqrt;
  return sqrt(norm_squared(a - b));
}

// Closest point to p on segment [a, b].
template <class T>
inline Vec3<T> point_segment_closest(const Vec3<T>& p, const Vec3<T>& a, const Vec3<T>& b) {
  const Vec3<T> ab = b - a;
  const T len2 = norm_squared(ab);
  T t = T(0);
  if (len2 > T(0)) t = clamp01(dot(p - a, ab) / len2);
  return a + t * ab;
}

// Distance from point p to segment [a, b].
template <class T>
inline T point_segment_distance(const Vec3<T>& p, const Vec3<T>& a, const Vec3<T>& b) {
  return distance(p, point_segment_closest(p, a, b));
}

// Closest points c1 on [p1, q1] and c2 on [p2, q2].
template <class T>
inline void segment_segment_closest(const Vec3<T>& p1, const Vec3<T>& q1, const Vec3<T>& p2,
                                    const Vec3<T>& q2, Vec3<T>* c1, Vec3<T>* c2) {
  const Vec3<T> d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const T a = norm_squared(d1), e = norm_squared(d2), f = dot(d2, r);
  const T eps = T(1e-12);
  T s = T(0), t = T(0);
  if (a <= eps && e <= eps) {
    *c1 = p1;
    *c2 = p2;
    return;
  }
  if (a <= eps) {
    t = clamp01(f / e);
  } else {
    const T c = dot(d1, r);
    if (e <= eps) {
      s = clamp01(-c / a);
    } else {
      const T b = dot(d1, d2);
      const T denom = a * e - b * b;
      if (denom > eps) s = clamp01((b * f - c * e) / denom);
      t = (b * s + f) / e;
      if (t < T(0)) {
        t = T(0);
        s = clamp01(-c / a);
      } else if (t > T(1)) {
        t = T(1);
        s = clamp01((b - c) / a);
      }
    }
  }
  *c1 = p1 + s * d1;
  *c2 = p2 + t * d2;
}

// Distance between segments [p1, q1] and [p2, q2].
template <class T>
inline T segment_segment_distance(const Vec3<T>& p1, const Vec3<T>& q1, const Vec3<T>& p2,
                                  const Vec3<T>& q2) {
  Vec3<T> c1, c2;
  segment_segment_closest(p1, q1, p2, q2, &c1, &c2);
  return distance(c1, c2);
}

}  // namespace evade
EVADE_STRICT_FP_END
