// The evade benchmark, version 2 (shared/benchmark.md): every task constant in one place, under
// that page's names. The robot itself (DH, limits, geometry) lives in ur5e.hpp.
#pragma once

#include "evade/runtime/ur5e.hpp"

namespace evade {
namespace spec {

constexpr int kBenchmarkVersion = 2;
// Models trained under versions kOldestModelBenchmarkVersion .. kBenchmarkVersion load and run:
// version 2 changed only the rules (contacts between control steps, every non-adjacent
// self-collision pair, the contact report), not the action, reward or observation layouts.
constexpr int kOldestModelBenchmarkVersion = 1;
constexpr double kPi = ur5e::kPi;

// Frames: world = UR5e base = DH frame 0; floor plane.
constexpr double kFloorZ = -0.20;

// Control.
constexpr double kControlDt = 0.01;  // 100 Hz
constexpr double kPhysicsDt = 0.002;
constexpr int kSubsteps = 5;
constexpr double kActionScale = ur5e::kMaxJointSpeed;  // qdot_cmd = a * pi
constexpr double kMaxJointSpeed = ur5e::kMaxJointSpeed;
constexpr double kMaxJointAccel = ur5e::kMaxJointAccel;

// Start pose q0 plus U(-kStartPoseNoise, kStartPoseNoise) per joint.
constexpr double kStartPose[ur5e::kNumJoints] = {kPi - 0.6, -kPi / 2, kPi / 2,
                                                 -kPi / 2,  -kPi / 2, 0.0};
constexpr double kStartPoseNoise = 0.1;

// Target: interaction zone, then reachability rules.
constexpr double kZoneLo[3] = {0.25, -0.7, -0.1};
constexpr double kZoneHi[3] = {0.85, 0.0, 0.7};
constexpr double kShoulderPoint[3] = {0.0, 0.0, 0.1625};
constexpr double kTargetShoulderMin = 0.30;
constexpr double kTargetShoulderMax = 0.80;
constexpr double kTargetMinFromStartEe = 0.35;

// Obstacle (Table I).
constexpr double kObstacleRadiusMin = 0.04, kObstacleRadiusMax = 0.08;
constexpr double kLinearLengthMin = 0.25, kLinearLengthMax = 0.40;
constexpr double kLinearSpeedMin = 0.5, kLinearSpeedMax = 1.5;
constexpr double kTriangularAccelMin = 5.0, kTriangularAccelMax = 15.0;
constexpr double kCircleRadius = 0.15;
constexpr double kEllipseSemiAxis1 = 0.12;  // along e1
constexpr double kEllipseSemiAxis2 = 0.17;  // along e2
constexpr double kHelixHeight = 0.1;        // peak to peak along e3
constexpr double kHelixAxialRatio = 0.25;   // axial angular frequency = w / 4
constexpr double kAngularSpeedMin = kPi, kAngularSpeedMax = 8 * kPi;
constexpr double kStartClearance = 0.05;  // obstacle clear of every robot geometry at t = 0

// Perturbation and noise.
constexpr double kPerturbationTau = 0.2;     // low-pass time constant [s]
constexpr double kPerturbationStd = 0.01;    // stationary std per axis [m]
constexpr double kObstacleObsNoise = 0.005;  // observed centre, per axis per step [m]
constexpr double kJointObsNoise = 0.002;     // observed joint angles [rad]
constexpr double kActionNoise = 0.02;        // executed action, before scaling

// Episode.
constexpr int kMaxSteps = 1500;
// Contact report (v2, item 3): a collision is "moving" when the robot's speed at the contact
// point exceeds this, otherwise "standstill".
constexpr double kMovingContactSpeed = 0.05;  // [m/s]
constexpr double kSuccessDistance = 0.05;
constexpr double kBoundaryLo[3] = {-0.3, -1.1, -0.2};
constexpr double kBoundaryHi[3] = {1.1, 0.5, 1.1};

// Evaluation protocol.
constexpr int kEvalSeeds = 10;
constexpr int kEvalEpisodes = 100;
constexpr unsigned long long kEvalSeedBase = 1000000000ull;

}  // namespace spec
}  // namespace evade
