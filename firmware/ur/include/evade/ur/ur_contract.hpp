// The contract between evade-ur, the URScript program (firmware/ur/evade_control.script) and a
// UR controller or evade-ursim: which RTDE registers carry what, and the program's constants.
#pragma once

#include <string>

namespace evade {
namespace ur {

// Inputs (client -> controller). General-purpose registers 24..47 are free for user programs.
constexpr int kCommandRegister = 24;  // input_double_register_24..29: qdot [rad/s]
constexpr const char* kWatchdogRegister = "input_int_register_24";  // counter, every cycle
constexpr const char* kModeRegister = "input_int_register_25";
constexpr const char* kCommandStepRegister = "input_int_register_26";  // lockstep: step echoed
enum Mode : int { kModeHold = 0, kModeRun = 1, kModeStop = 2 };

// Outputs (controller -> client). The program writes its state; the rest only evade-ursim
// writes (a real controller reports 0 there): the episode it simulates, for tests.
constexpr const char* kProgramStateRegister = "output_int_register_24";  // 1 running, 2 stopped
enum ProgramState : int { kProgramNone = 0, kProgramRunning = 1, kProgramStopped = 2 };
constexpr const char* kSimEpisodeRegister = "output_int_register_25";     // 1-based, 0: none
constexpr const char* kSimStepRegister = "output_int_register_26";        // control step
constexpr const char* kSimPerceptionRegister = "output_int_register_27";  // last packet's seq
constexpr const char* kSimLockstepRegister = "output_int_register_28";    // 1: lockstep
constexpr const char* kSimDoneRegister = "output_int_register_29";        // 1: all episodes done
constexpr int kSimTargetRegister = 24;  // output_double_register_24..26: target [m]

// RTDE robot_mode / safety_mode / runtime_state values evade-ur needs.
constexpr int kRobotModeRunning = 7;
constexpr int kSafetyModeNormal = 1;
constexpr int kRuntimePlaying = 2;

// The program's constants, as read from its text.
struct ScriptContract {
  int version = 0;
  double speed_limit = 0;  // [rad/s]
  double accel = 0;        // [rad/s^2]
  double stop_decel = 0;   // [rad/s^2]
  double speedj_time = 0;  // [s]
  double watchdog_hz = 0;  // [Hz]
};

// Reads and checks the program: the `def evade_control():` header, the call, the watchdog on
// kWatchdogRegister, speedj and stopj, and every EVADE_* constant (present once, a finite
// positive number, version 1). Throws std::invalid_argument naming the line or constant.
ScriptContract parse_script_contract(const std::string& text, const std::string& source);

}  // namespace ur
}  // namespace evade
