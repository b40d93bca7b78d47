// Clearances of the UR5e's collision capsules (ur5e.hpp) against the obstacle sphere, each other
// (self-collision pairs) and the floor. Negative or zero clearance means contact.
#pragma once

#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/geometry.hpp"
#include "evade/runtime/kinematics.hpp"

EVADE_STRICT_FP_BEGIN
namespace evade {

template <class T>
struct Segment {
  Vec3<T> a, b;
};

// The capsule constants in float, made at compile time, for the float code's loops: converted
// from the double definitions there, each would cost a soft-float call on a Cortex-M4F (no
// double-precision FPU) and an instruction on the M7. The same values, so the same bits.
struct CapsuleFloatTables {
  Vec3<float> p0[ur5e::kNumCapsules], p1[ur5e::kNumCapsules];  // in the link's frame
  float radius[ur5e::kNumCapsules];
  float bounding_radius[ur5e::kNumCapsules];               // ur5e::capsule_bounding_radius
  float pair_min_clearance[ur5e::kNumSelfCollisionPairs];  // ur5e::kSelfPairMinClearance
};

constexpr CapsuleFloatTables make_capsule_float_tables() {
  CapsuleFloatTables t{};
  for (int k = 0; k < ur5e::kNumCapsules; ++k) {
    const ur5e::Capsule& c = ur5e::kCapsules[k];
    t.p0[k] = {static_cast<float>(c.p0[0]), static_cast<float>(c.p0[1]),
               static_cast<float>(c.p0[2])};
    t.p1[k] = {static_cast<float>(c.p1[0]), static_cast<float>(c.p1[1]),
               static_cast<float>(c.p1[2])};
    t.radius[k] = static_cast<float>(c.radius);
    t.bounding_radius[k] = static_cast<float>(ur5e::capsule_bounding_radius(c));
  }
  for (int p = 0; p < ur5e::kNumSelfCollisionPairs; ++p)
    t.pair_min_clearance[p] = static_cast<float>(ur5e::kSelfPairMinClearance[p]);
  return t;
}

inline constexpr CapsuleFloatTables kCapsuleFloat = make_capsule_float_tables();

template <class T>
inline T capsule_radius(int k) {
  return T(ur5e::kCapsules[k].radius);
}
template <>
inline float capsule_radius<float>(int k) {
  return kCapsuleFloat.radius[k];
}

// World segment of capsule k for the given link frames.
template <class T>
inline Segment<T> capsule_segment(const Frame<T> frame[ur5e::kNumLinks], int k) {
  const ur5e::Capsule& c = ur5e::kCapsules[k];
  return {point_on_link(frame, c.link, c.p0), point_on_link(frame, c.link, c.p1)};
}

// One row of apply(f, v) = R v + p without the terms of v's zero coordinates: the capsules' ends
// lie on their links' axes (18 of their 48 coordinates are not zero), and the float loops run
// this every rollout step. The same value as apply() bit for bit but for the sign of a zero
// result: a skipped term is a signed zero, and x + (+-0) = x for every x but a zero.
inline float apply_row_skipping_zeros(const float R[3], const Vec3<float>& v, float p) {
  const float c[3] = {v.x, v.y, v.z};
  float acc = 0.0f;
  bool any = false;
  for (int j = 0; j < 3; ++j) {
    if (c[j] == 0.0f) continue;
    acc = any ? acc + R[j] * c[j] : R[j] * c[j];
    any = true;
  }
  return any ? acc + p : p;
}

template <>
inline Segment<float> capsule_segment<float>(const Frame<float> frame[ur5e::kNumLinks], int k) {
  const Frame<float>& f = frame[ur5e::kCapsules[k].link];
  const Vec3<float>& p0 = kCapsuleFloat.p0[k];
  const Vec3<float>& p1 = kCapsuleFloat.p1[k];
  return {{apply_row_skipping_zeros(f.R[0], p0, f.p.x), apply_row_skipping_zeros(f.R[1], p0, f.p.y),
           apply_row_skipping_zeros(f.R[2], p0, f.p.z)},
          {apply_row_skipping_zeros(f.R[0], p1, f.p.x), apply_row_skipping_zeros(f.R[1], p1, f.p.y),
           apply_row_skipping_zeros(f.R[2], p1, f.p.z)}};
}

template <class T>
inline void capsule_segments(const Frame<T> frame[ur5e::kNumLinks],
                             Segment<T> seg[ur5e::kNumCapsules]) {
  for (int k = 0; k < ur5e::kNumCapsules; ++k) seg[k] = capsule_segment(frame, k);
}
// Unrolled, so that the zero coordinates are known where they are skipped (no branch is left).
template <>
inline void capsule_segments<float>(const Frame<float> frame[ur5e::kNumLinks],
                                    Segment<float> seg[ur5e::kNumCapsules]) {
#pragma GCC unroll 8
  for (int k = 0; k < ur5e::kNumCapsules; ++k) seg[k] = capsule_segment(frame, k);
}

// Surface distance between capsule k and a sphere (centre, radius).
template <class T>
inline T capsule_sphere_distance(const Segment<T> seg[ur5e::kNumCapsules], int k,
                                 const Vec3<T>& centre, const T& radius) {
  return point_segment_distance(centre, seg[k].a, seg[k].b) - capsule_radius<T>(k) - radius;
}

// Surface distance between the capsules of self-collision pair p.
template <class T>
inline T capsule_pair_distance(const Segment<T> seg[ur5e::kNumCapsules], int p) {
  const int i = ur5e::kSelfCollisionPairs[p][0], j = ur5e::kSelfCollisionPairs[p][1];
  return segment_segment_distance(seg[i].a, seg[i].b, seg[j].a, seg[j].b) - capsule_radius<T>(i) -
         capsule_radius<T>(j);
}

// Smallest surface distance between any capsule and a sphere (centre, radius).
template <class T>
inline T obstacle_clearance(const Segment<T> seg[ur5e::kNumCapsules], const Vec3<T>& centre,
                            const T& radius, int* closest_capsule = nullptr) {
  T best = T(1e9);
  for (int k = 0; k < ur5e::kNumCapsules; ++k) {
    const T d = capsule_sphere_distance(seg, k, centre, radius);
    if (d < best) {
      best = d;
      if (closest_capsule) *closest_capsule = k;
    }
  }
  return best;
}

// Smallest surface distance over the self-collision pairs (and which pair, if asked).
template <class T>
inline T self_clearance(const Segment<T> seg[ur5e::kNumCapsules], int* closest_pair = nullptr) {
  T best = T(1e9);
  for (int p = 0; p < ur5e::kNumSelfCollisionPairs; ++p) {
    const T d = capsule_pair_distance(seg, p);
    if (d < best) {
      best = d;
      if (closest_pair) *closest_pair = p;
    }
  }
  return best;
}

// Bounding spheres of the capsules: centre the segment's midpoint, radius
// ur5e::capsule_bounding_radius (a constant of the rigid link).
template <class T>
struct CapsuleBounds {
  Vec3<T> centre[ur5e::kNumCapsules];
  T radius[ur5e::kNumCapsules];
};

template <class T>
inline CapsuleBounds<T> capsule_bounds(const Segment<T> seg[ur5e::kNumCapsules]) {
  CapsuleBounds<T> b;
  for (int k = 0; k < ur5e::kNumCapsules; ++k) {
    b.centre[k] = T(0.5) * (seg[k].a + seg[k].b);
    b.radius[k] = T(kCapsuleFloat.bounding_radius[k]);
  }
  return b;
}

// True if two spheres' surfaces are more than `gap` apart (with 0.1 mm to spare for rounding).
template <class T>
inline bool spheres_apart(const Vec3<T>& ca, const T& ra, const Vec3<T>& cb, const T& rb,
                          const T& gap) {
  const T reach = ((ra + rb) + gap) + T(1e-4);
  return norm_squared(ca - cb) > reach * reach;
}

// min(obstacle_clearance, limit) for a limit >= 0, skipping the capsules whose bounding sphere
// is farther than the limit (the crossing planner needs the clearance only below its margins):
// bit for bit the same value wherever the clearance is below the limit.
template <class T>
inline T obstacle_clearance_below(const Segment<T> seg[ur5e::kNumCapsules],
                                  const CapsuleBounds<T>& bounds, const Vec3<T>& centre,
                                  const T& radius, const T& limit) {
  T best = limit;
  for (int k = 0; k < ur5e::kNumCapsules; ++k) {
    if (spheres_apart(bounds.centre[k], bounds.radius[k], centre, radius, limit)) continue;
    const T d = capsule_sphere_distance(seg, k, centre, radius);
    if (d < best) best = d;
  }
  return best;
}

// min(self_clearance, limit) for a limit >= 0, the same way; also skipping the pairs that the
// geometry keeps farther apart than the limit at any angles (ur5e::kSelfPairMinClearance).
template <class T>
inline T self_clearance_below(const Segment<T> seg[ur5e::kNumCapsules],
                              const CapsuleBounds<T>& bounds, const T& limit) {
  T best = limit;
  for (int p = 0; p < ur5e::kNumSelfCollisionPairs; ++p) {
    if (limit < T(kCapsuleFloat.pair_min_clearance[p])) continue;
    const int i = ur5e::kSelfCollisionPairs[p][0], j = ur5e::kSelfCollisionPairs[p][1];
    if (spheres_apart(bounds.centre[i], bounds.radius[i], bounds.centre[j], bounds.radius[j],
                      limit))
      continue;
    const T d = capsule_pair_distance(seg, p);
    if (d < best) best = d;
  }
  return best;
}

// Smallest height of a moving capsule's surface above the floor plane (and which capsule).
template <class T>
inline T floor_clearance(const Segment<T> seg[ur5e::kNumCapsules], int* closest_capsule = nullptr) {
  T best = T(1e9);
  for (int k = 0; k < ur5e::kNumCapsules; ++k) {
    if (ur5e::kCapsules[k].link == 0) continue;  // the base stands on its pedestal
    const T low = seg[k].a.z < seg[k].b.z ? seg[k].a.z : seg[k].b.z;
    const T d = low - capsule_radius<T>(k) - T(spec::kFloorZ);
    if (d < best) {
      best = d;
      if (closest_capsule) *closest_capsule = k;
    }
  }
  return best;
}

}  // namespace evade
EVADE_STRICT_FP_END
