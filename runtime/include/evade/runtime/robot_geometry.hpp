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

// Smallest surface distance between any capsule and a sphere (centre, radius).
template <class T>
inline T obstacle_clearance(const Segment<T> seg[ur5e::kNumCapsules], const Vec3<T>& centre,
                            const T& radius, int* closest_capsule = nullptr) {
  T best = T(1e9);
  for (int k = 0; k < ur5e::kNumCapsules; ++k) {
    const T d =
        point_segment_distance(centre, seg[k].a, seg[k].b) - T(ur5e::kCapsules[k].radius) - radius;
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
    const int i = ur5e::kSelfCollisionPairs[p][0], j = ur5e::kSelfCollisionPairs[p][1];
    const T d = segment_segment_distance(seg[i].a, seg[i].b, seg[j].a, seg[j].b) -
                T(ur5e::kCapsules[i].radius) - T(ur5e::kCapsules[j].radius);
    if (d < best) {
      best = d;
      if (closest_pair) *closest_pair = p;
    }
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
