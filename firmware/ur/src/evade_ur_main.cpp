// evade-ur run --robot HOST --model MODEL [--apf PARAMS] [--filter PARAMS] --target X,Y,Z|sim
//              --obstacle udp:PORT [--perception-latency-comp on|off] [--log CYCLES.csv] ...
// The firmware application on a Linux host driving a UR e-Series over RTDE (docs/ur_rtde.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "controllers/firmware_controller.hpp"
#include "evade/ur/ur_run.hpp"

namespace {

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "evade-ur: error: %s\n", what.c_str());
  std::exit(2);
}

void parse_target(const std::string& text, evade::ur::UrRunOptions* o) {
  if (text == "sim") {
    o->target_from_sim = true;
    return;
  }
  double v[3];
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &tail) != 3)
    usage_error("--target: '" + text + "' is not X,Y,Z in metres (or 'sim')");
  for (int a = 0; a < 3; ++a) {
    if (!(v[a] > -2.0 && v[a] < 2.0))
      usage_error("--target: coordinate " + std::to_string(v[a]) +
                  " m is outside the UR5e's reach (|x| < 2 m)");
    o->target[a] = v[a];
  }
}

uint16_t parse_udp(const std::string& text) {
  const std::string prefix = "udp:";
  if (text.rfind(prefix, 0) != 0)
    usage_error("--obstacle: '" + text + "' is not udp:PORT (the perception packet's UDP port)");
  char* end = nullptr;
  const long port = std::strtol(text.c_str() + prefix.size(), &end, 10);
  if (*end != '\0' || end == text.c_str() + prefix.size() || port < 0 || port > 65535)
    usage_error("--obstacle: port '" + text.substr(prefix.size()) + "' is not 0..65535");
  return static_cast<uint16_t>(port);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"evade-ur: the evade firmware driving a UR e-Series robot over RTDE"};
  app.require_subcommand(1);
  auto* run = app.add_subcommand("run", "Connect, upload the program and run the firmware cycle");
  evade::ur::UrRunOptions o;
  std::string model, apf = EVADE_SOURCE_DIR "/models/apf_combined.json", filter, target, obstacle,
                     latency = "off";
  int rtde_port = 30004, script_port = 30002;
  double connect_timeout = 2.0;
  o.script_path = EVADE_SOURCE_DIR "/firmware/ur/evade_control.script";
  run->add_option("--robot", o.robot, "Controller host name or IPv4 address")->required();
  run->add_option("--rtde-port", rtde_port, "RTDE port (default 30004)");
  run->add_option("--script-port", script_port, "Secondary interface port (default 30002)");
  run->add_option("--model", model,
                  "Policy model (.safetensors); must be the model the firmware is built with")
      ->required();
  run->add_option("--apf", apf, "APF fallback parameters (default models/apf_combined.json)");
  run->add_option("--filter", filter, "Enable the safety filter with these parameters (.json)");
  run->add_option("--target", target,
                  "Target position X,Y,Z [m] in the robot base frame, or 'sim' (evade-ursim's "
                  "episode registers)")
      ->required();
  run->add_option("--obstacle", obstacle, "udp:PORT where the perception packets arrive")
      ->required();
  run->add_option("--perception-latency-comp", latency,
                  "on: extrapolate each obstacle measurement over its age (default off)");
  run->add_option(
      "--obstacle-timeout", o.obstacle_timeout_s,
      "Controlled stop when the newest obstacle measurement is older [s] (default 0.2)");
  double obstacle_age = 0;
  run->add_option("--obstacle-age", obstacle_age,
                  "The supervisor's limit on the obstacle measurement's age [s] (default 0.03, "
                  "fresh-every-cycle perception; a camera needs latency + 3 frame periods, as "
                  "`evade eval --perception` sets)");
  double state_timeout = 0.1;
  run->add_option("--state-timeout", state_timeout,
                  "The connection counts as lost after this long without a state package [s] "
                  "(default 0.1, the program's watchdog period)");
  run->add_option("--program", o.script_path, "URScript program to upload");
  run->add_option("--log", o.log_path, "Per-cycle CSV log");
  run->add_option("--stats-json", o.stats_json, "Cycle-time statistics as JSON");
  run->add_option("--max-time", o.max_run_s, "Stop after this many seconds [s] (default: never)");
  run->add_option("--connect-timeout", connect_timeout, "Connection timeout [s] (default 2)");
  run->add_flag("--quiet", o.quiet, "Only errors on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (rtde_port < 1 || rtde_port > 65535) usage_error("--rtde-port: must be 1..65535");
  if (script_port < 1 || script_port > 65535) usage_error("--script-port: must be 1..65535");
  if (!(connect_timeout > 0 && connect_timeout <= 60)) usage_error("--connect-timeout: (0, 60] s");
  if (!(o.obstacle_timeout_s > 0 && o.obstacle_timeout_s <= 10))
    usage_error("--obstacle-timeout: (0, 10] s");
  if (obstacle_age != 0 && !(obstacle_age >= 0.01 && obstacle_age <= o.obstacle_timeout_s))
    usage_error("--obstacle-age: [0.01 s, --obstacle-timeout]");
  if (!(state_timeout >= 0.01 && state_timeout <= 10)) usage_error("--state-timeout: [0.01, 10] s");
  o.state_timeout_ms = static_cast<int>(state_timeout * 1000 + 0.5);
  if (latency != "on" && latency != "off")
    usage_error("--perception-latency-comp: '" + latency + "', expected on or off");
  o.latency_comp = latency == "on";
  o.rtde_port = static_cast<uint16_t>(rtde_port);
  o.script_port = static_cast<uint16_t>(script_port);
  o.connect_timeout_ms = static_cast<int>(connect_timeout * 1000);
  parse_target(target, &o);
  o.obstacle_port = parse_udp(obstacle);
  // The same checks and configuration as `evade eval --controller firmware:MODEL,APF[,filter=F]`:
  // a model other than the compiled one, or a bad parameter file, is refused here.
  std::string spec = "firmware:" + model + "," + apf + (filter.empty() ? "" : ",filter=" + filter);
  if (obstacle_age > 0) {
    char age[40];
    std::snprintf(age, sizeof age, ",obstacle_age=%.9g", obstacle_age);
    spec += age;
  }
  try {
    evade::parse_firmware_spec(spec, &o.config);
  } catch (const std::exception& e) {
    usage_error(std::string("--model/--apf/--filter: ") + e.what());
  }
  return evade::ur::run_ur(o);
}
