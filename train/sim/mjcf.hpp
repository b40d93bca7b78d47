// The MuJoCo scene (UR5e + obstacle + target), generated from the one robot description in
// runtime/ur5e.hpp so the simulation's kinematics equal the analytic DH model by construction.
#pragma once

#include <string>

namespace evade {

// MJCF text of the benchmark scene: UR5e bodies (one per DH link, joint i about the body's z),
// capsule geoms, reference points and the flange as sites, velocity servos, floor, a mocap
// obstacle sphere and a mocap target marker. Contacts are disabled: collisions are decided
// analytically from the same capsules (train/collision.hpp), so MuJoCo only integrates dynamics.
std::string ur5e_scene_mjcf();

// Velocity-servo gain per joint [N m s / rad] used in the scene.
extern const double kServoGain[6];

}  // namespace evade
