// evade-ur run: the firmware on a Linux host driving a UR e-Series over RTDE (docs/ur_rtde.md).
//
// Set-up: UDP perception port, RTDE connect + protocol 2 + recipes + start, upload of the evade
// program to the secondary interface, wait for it to run. Loop: on the 500 Hz state stream, one
// firmware cycle per 10 ms of controller time (per simulated step in lockstep), command and
// watchdog registers written back, one CSV row per cycle. Ends in a controlled stop (mode 2:
// the program's stopj) on Ctrl-C, a protective stop or a program that stopped, a stale or
// malformed obstacle stream; a lost connection leaves the stop to the program's RTDE watchdog.
#pragma once

#include <cstdint>
#include <string>

#include "evade/firmware/firmware.hpp"

namespace evade {
namespace ur {

struct UrRunOptions {
  std::string robot = "127.0.0.1";
  uint16_t rtde_port = 30004;
  uint16_t script_port = 30002;
  int connect_timeout_ms = 2000;
  std::string script_path;  // the URScript program to upload
  firmware::FirmwareConfig config;
  bool target_from_sim = false;  // --target sim: target and episodes from evade-ursim's registers
  double target[3] = {0, 0, 0};
  std::string obstacle_address = "0.0.0.0";
  uint16_t obstacle_port = 0;
  double obstacle_timeout_s = 0.2;  // newest measurement older than this: controlled stop
  int state_timeout_ms = 100;       // no state package for this long: the connection is lost
  double first_obstacle_timeout_s = 2.0;
  bool latency_comp = false;  // extrapolate the obstacle over its age (ur_run.cpp)
  std::string log_path;       // per-cycle CSV ("" : none)
  std::string stats_json;     // cycle statistics ("" : none)
  double max_run_s = 0;       // 0: until stopped
  bool quiet = false;
};

// Exit codes: 0 finished or stopped by Ctrl-C, 2 bad input or refused set-up, 3 stopped for a
// fault (lost connection, stale/malformed obstacle stream, protective stop, program stopped).
int run_ur(const UrRunOptions& options);

}  // namespace ur
}  // namespace evade
