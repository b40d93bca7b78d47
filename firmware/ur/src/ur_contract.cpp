#include "evade/ur/ur_contract.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace evade {
namespace ur {

namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

}  // namespace

ScriptContract parse_script_contract(const std::string& text, const std::string& source) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument("program '" + source + "': " + what);
  };
  struct Constant {
    const char* name;
    double* value;
    int seen;
  };
  ScriptContract c;
  double version = 0;
  Constant constants[] = {{"EVADE_CONTRACT_VERSION", &version, 0},
                          {"EVADE_SPEED_LIMIT", &c.speed_limit, 0},
                          {"EVADE_ACCEL", &c.accel, 0},
                          {"EVADE_STOP_DECEL", &c.stop_decel, 0},
                          {"EVADE_SPEEDJ_TIME", &c.speedj_time, 0},
                          {"EVADE_WATCHDOG_HZ", &c.watchdog_hz, 0}};
  bool header = false, call = false, watchdog = false, speedj = false, stopj = false;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    std::string s = trim(raw.substr(0, raw.find('#')));
    if (s.empty()) continue;
    if (s == "def evade_control():") header = true;
    if (s == "evade_control()") call = true;
    if (s.rfind("rtde_set_watchdog(\"input_int_register_24\", EVADE_WATCHDOG_HZ, \"stop\")", 0) ==
        0)
      watchdog = true;
    if (s.rfind("speedj(qd, EVADE_ACCEL, EVADE_SPEEDJ_TIME)", 0) == 0) speedj = true;
    if (s.rfind("stopj(EVADE_STOP_DECEL)", 0) == 0) stopj = true;
    for (Constant& k : constants) {
      const std::string prefix = std::string(k.name) + " =";
      if (s.rfind(prefix, 0) != 0) continue;
      if (++k.seen > 1) fail("line " + std::to_string(line) + ": " + k.name + " set twice");
      const std::string v = trim(s.substr(prefix.size()));
      char* end = nullptr;
      *k.value = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !std::isfinite(*k.value) || *k.value <= 0)
        fail("line " + std::to_string(line) + ": " + k.name + " = '" + v +
             "' is not a finite positive number");
    }
  }
  if (!header) fail("no 'def evade_control():' line (is this the evade program?)");
  if (!call) fail("no 'evade_control()' call: the program would define itself and not run");
  for (const Constant& k : constants)
    if (k.seen == 0) fail(std::string("constant ") + k.name + " is missing");
  c.version = static_cast<int>(version);
  if (version != 1) fail("EVADE_CONTRACT_VERSION " + std::to_string(version) + ", expected 1");
  if (!watchdog)
    fail("no rtde_set_watchdog(\"input_int_register_24\", EVADE_WATCHDOG_HZ, \"stop\") line");
  if (!speedj) fail("no speedj(qd, EVADE_ACCEL, EVADE_SPEEDJ_TIME) line");
  if (!stopj) fail("no stopj(EVADE_STOP_DECEL) line");
  return c;
}

}  // namespace ur
}  // namespace evade
