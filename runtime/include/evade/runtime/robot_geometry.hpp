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

// World segment of capsule k for the given link frames.
template <class T>
inline Segment<T> capsule_segment(const Frame<T> frame[ur5e::kNumLinks], int k) {
  const ur5e::Capsule& c = ur5e::kCapsules[k];
  return {point_on_link(frame, c.link, c.p0), point_on_link(frame, c.link, c.p1)};
}

template <class T>
inline void capsule_segments(const Frame<T> frame[ur5e::kNumLinks],
                             Segment<T> seg[ur5e::kNumCapsules]) {
  for (int k = 0; k < ur5e::kNumCapsules; ++k) seg[k] = capsule_segment(frame, k);
}

// Surface distance between capsule k and a sphere (centre, radius).
template <class T>
inline T capsule_sphere_distance(const Segment<T> seg[ur5e::kNumCapsules], int k,
                                 const Vec3<T>& centre, const T& radius) {
  return point_segment_distance(centre, seg[k].a, seg[k].b) - T(ur5e::kCapsules[k].radius) - radius;
}

// Surface distance between the capsules of self-collision pair p.
template <class T>
inline T capsule_pair_distance(const Segment<T> seg[ur5e::kNumCapsules], int p) {
  const int i = ur5e::kSelfCollisionPairs[p][0], j = ur5e::kSelfCollisionPairs[p][1];
  return segment_segment_distance(seg[i].a, seg[i].b, seg[j].a, seg[j].b) -
         T(ur5e::kCapsules[i].radius) - T(ur5e::kCapsules[j].radius);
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

// Bounding spheres of the capsules: centre the segment's midpoint, radius half its L1 length
// (at least the Euclidean half length, without a square root) plus the capsule's radius.
template <class T>
struct CapsuleBounds {
  Vec3<T> centre[ur5e::kNumCapsules];
  T radius[ur5e::kNumCapsules];
};

template <class T>
inline CapsuleBounds<T> capsule_bounds(const Segment<T> seg[ur5e::kNumCapsules]) {
  CapsuleBounds<T> b;
  for (int k = 0; k < ur5e::kNumCapsules; ++k) {
    const Vec3<T> d = seg[k].b - seg[k].a;
    const T l1 =
        ((d.x < T(0) ? -d.x : d.x) + (d.y < T(0) ? -d.y : d.y)) + (d.z < T(0) ? -d.z : d.z);
    b.centre[k] = T(0.5) * (seg[k].a + seg[k].b);
    b.radius[k] = T(0.5) * l1 + T(ur5e::kCapsules[k].radius);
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

// min(self_clearance, limit) for a limit >= 0, the same way.
template <class T>
inline T self_clearance_below(const Segment<T> seg[ur5e::kNumCapsules],
                              const CapsuleBounds<T>& bounds, const T& limit) {
  T best = limit;
  for (int p = 0; p < ur5e::kNumSelfCollisionPairs; ++p) {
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
    const T d = low - T(ur5e::kCapsules[k].radius) - T(spec::kFloorZ);
    if (d < best) {
      best = d;
      if (closest_capsule) *closest_capsule = k;
    }
  }
  return best;
}

}  // namespace evade
EVADE_STRICT_FP_END
