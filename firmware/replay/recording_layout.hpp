// Layout of a recorded cycle (firmware_recording.hpp, written by evade-firmware-record): the raw
// HAL inputs of one cycle as 16 uint32 words, floats as their IEEE-754 bits.
#pragma once

#include <cstdint>

namespace evade {
namespace firmware {
namespace recording {

constexpr int kNow = 0;             // now_us
constexpr int kJoints = 1;          // q[6]
constexpr int kJointStamp = 7;      // joints.stamp_us
constexpr int kTarget = 8;          // target[3]
constexpr int kCentre = 11;         // obstacle.centre[3]
constexpr int kRadius = 14;         // obstacle.radius
constexpr int kObstacleStamp = 15;  // obstacle.stamp_us
constexpr int kWordsPerCycle = 16;

}  // namespace recording
}  // namespace firmware
}  // namespace evade
