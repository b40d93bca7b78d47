// The UR5e, defined once: DH table, inertial data, limits, reference points and collision capsules.
//
// Everything else (analytic kinematics, the MuJoCo model, collision checks, the observation, the
// generated inference code) is derived from these tables. Frames follow the standard DH convention:
// frame 0 is the base (world), frame i (i = 1..6) is fixed to link i, the body moved by joint i,
// and joint i rotates about the z axis of frame i-1. "Link 0" is the fixed base.
//   A_i = Rz(q_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i)
// Source: Universal Robots, "DH parameters for calculations of kinematics and dynamics" (UR5e).
#pragma once

namespace evade {
namespace ur5e {

constexpr double kPi = 3.14159265358979323846;
constexpr int kNumJoints = 6;
constexpr int kNumLinks = 7;  // base + 6 moving links

// One DH row. alpha is restricted to 0 and +-pi/2 (true for every UR arm), given exactly by
// cos_alpha/sin_alpha so the kinematics never evaluate cos(pi/2) numerically.
struct DhRow {
  double d;      // offset along z_{i-1} [m]
  double a;      // length along x_i [m]
  double alpha;  // twist about x_i [rad]
  int cos_alpha;
  int sin_alpha;
};

constexpr DhRow kDh[kNumJoints] = {
    {0.1625, 0.0, kPi / 2, 0, 1}, {0.0, -0.425, 0.0, 1, 0},       {0.0, -0.3922, 0.0, 1, 0},
    {0.1333, 0.0, kPi / 2, 0, 1}, {0.0997, 0.0, -kPi / 2, 0, -1}, {0.0996, 0.0, 0.0, 1, 0},
};

// Inertial data per moving link (index 0 = link 1). Masses and centres of mass (in frame i) are the
// official values; the principal inertias are solid-cylinder estimates (UR does not publish them).
constexpr double kLinkMass[kNumJoints] = {3.761, 8.058, 2.846, 1.37, 1.3, 0.365};
constexpr double kLinkCom[kNumJoints][3] = {
    {0.0, -0.02561, 0.00193}, {0.2125, 0.0, 0.11336}, {0.15, 0.0, 0.0265},
    {0.0, -0.0018, 0.01634},  {0.0, 0.0018, 0.01634}, {0.0, 0.0, -0.001159},
};
constexpr double kLinkInertia[kNumJoints][3] = {
    {0.0103, 0.0103, 0.0067}, {0.0145, 0.1285, 0.1285}, {0.0023, 0.0376, 0.0376},
    {0.0025, 0.0025, 0.0020}, {0.0025, 0.0025, 0.0020}, {0.00025, 0.00025, 0.00020},
};

// Limits. Position limits are the UR5e's +-360 deg; speed/acceleration are the benchmark's command
// limits (|qdot| <= pi rad/s, |qddot| <= 40 rad/s^2); torques are the UR5e's rated joint torques.
constexpr double kJointLower[kNumJoints] = {-2 * kPi, -2 * kPi, -2 * kPi,
                                            -2 * kPi, -2 * kPi, -2 * kPi};
constexpr double kJointUpper[kNumJoints] = {2 * kPi, 2 * kPi, 2 * kPi, 2 * kPi, 2 * kPi, 2 * kPi};
constexpr double kMaxJointSpeed = kPi;
constexpr double kMaxJointAccel = 40.0;
constexpr double kJointTorqueLimit[kNumJoints] = {150.0, 150.0, 150.0, 28.0, 28.0, 28.0};

// Reference points: where the observation measures the distance to the obstacle (paper Fig. 4).
// Each sits on a capsule axis below, given in the frame of the link that carries it.
struct ReferencePoint {
  const char* name;
  int link;
  double p[3];
};
constexpr int kNumReferencePoints = 10;
constexpr ReferencePoint kReferencePoints[kNumReferencePoints] = {
    {"upper_arm_a", 2, {0.34, 0.0, 0.138}},  {"upper_arm_b", 2, {0.2125, 0.0, 0.138}},
    {"upper_arm_c", 2, {0.085, 0.0, 0.138}}, {"elbow", 3, {0.3922, 0.0, 0.07}},
    {"forearm_a", 3, {0.26, 0.0, 0.007}},    {"forearm_b", 3, {0.13, 0.0, 0.007}},
    {"wrist_1", 3, {0.0, 0.0, 0.07}},        {"wrist_2", 4, {0.0, 0.0, 0.0}},
    {"wrist_3", 5, {0.0, 0.0, 0.0}},         {"flange", 6, {0.0, 0.0, 0.0}},
};

// Collision capsules (segment p0-p1 in the link's frame, radius). The upper arm and forearm tubes
// are offset from the DH lines along the joint axes like the real arm (0.138 m and 0.007 m).
struct Capsule {
  const char* name;
  int link;
  double p0[3];
  double p1[3];
  double radius;
};
constexpr int kNumCapsules = 8;
constexpr Capsule kCapsules[kNumCapsules] = {
    {"base", 0, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.09}, 0.060},
    {"shoulder", 1, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.138}, 0.060},
    {"upper_arm", 2, {0.425, 0.0, 0.138}, {0.0, 0.0, 0.138}, 0.055},
    {"elbow", 3, {0.3922, 0.0, 0.007}, {0.3922, 0.0, 0.138}, 0.050},
    {"forearm", 3, {0.3922, 0.0, 0.007}, {0.0, 0.0, 0.007}, 0.045},
    {"wrist_1", 4, {0.0, -0.12, 0.0}, {0.0, 0.02, 0.0}, 0.045},
    {"wrist_2", 5, {0.0, 0.0997, 0.0}, {0.0, -0.02, 0.0}, 0.045},
    {"wrist_3", 6, {0.0, 0.0, -0.07}, {0.0, 0.0, -0.005}, 0.040},
};

// The capsule whose segment carries each reference point (-1: the flange, frame 6's origin).
// The crossing planner checks the benchmark's box on those segments' ends instead of on the
// points (tests/test_crossing_planner.cpp checks that each point lies on its segment).
constexpr int kReferencePointCapsule[kNumReferencePoints] = {2, 2, 2, 3, 4, 4, 5, 5, 6, -1};

// Capsule pairs checked for self-collision: every pair on non-adjacent links (benchmark v2,
// item 2; adjacent = joined by one joint). Some can never meet within this geometry (the upper
// arm tube runs 0.138 m beside the base axis; the wrist housings keep >= 0.014 m apart at any
// angles, tests/test_kinematics.cpp samples them), and self_clearance checks them all the same
// (the benchmark's contacts); the crossing planner's culled query skips them below their bound.
constexpr int kNumSelfCollisionPairs = 19;
constexpr int kSelfCollisionPairs[kNumSelfCollisionPairs][2] = {
    {0, 2}, {0, 3}, {0, 4}, {0, 5}, {0, 6}, {0, 7},  // base vs upper arm, elbow, forearm, wrist
    {1, 3}, {1, 4}, {1, 5}, {1, 6}, {1, 7},          // shoulder vs elbow, forearm, wrist
    {2, 5}, {2, 6}, {2, 7},                          // upper arm vs wrist
    {3, 6}, {3, 7}, {4, 6}, {4, 7},                  // elbow and forearm vs wrist 2, wrist 3
    {5, 7},                                          // wrist 1 vs wrist 3
};

// A lower bound on each pair's surface distance at any joint angles where the geometry keeps the
// pair apart, else 0 (the pair can meet). Clearance queries below a limit (the crossing planner's
// self margin) skip a pair whose bound exceeds the limit. Base - upper arm: the tube runs in a
// plane 0.138 m from the base axis, so >= 0.138 - 0.060 - 0.055 = 0.023 m; the others, and that
// one again, are proved by tests/test_kinematics.cpp (a grid over the joints between the two
// links, the grid's spacing times the lever arm to spare: measured minima 0.1775, 0.1648, 0.0363,
// 0.0148 m).
constexpr double kSelfPairMinClearance[kNumSelfCollisionPairs] = {
    0.018, 0,    0,    0, 0, 0,  // base vs upper arm (0.023 m by the plane), elbow, forearm, wrist
    0,     0,    0,    0, 0,     // shoulder vs elbow, forearm, wrist
    0,     0,    0,              // upper arm vs wrist
    0.15,  0.15, 0.03, 0,        // elbow vs wrist 2, wrist 3; forearm vs wrist 2, wrist 3
    0.012,                       // wrist 1 vs wrist 3
};

// The radius of a sphere about capsule k's segment midpoint that holds the whole capsule: half
// the segment's length (its L1 length in the link's frame, which is at least the Euclidean length
// and equal to it for these axis-aligned segments) plus the capsule's radius. Rigid, so constant.
constexpr double capsule_bounding_radius(const Capsule& c) {
  double l1 = 0.0;
  for (int a = 0; a < 3; ++a) l1 += c.p1[a] > c.p0[a] ? c.p1[a] - c.p0[a] : c.p0[a] - c.p1[a];
  return 0.5 * l1 + c.radius;
}

}  // namespace ur5e
}  // namespace evade
