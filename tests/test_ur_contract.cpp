// The evade program's contract (firmware/ur/ur_contract.hpp): the shipped program reads as the
// contract says, and a program that breaks it is refused naming the line or constant.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "evade/ur/ur_contract.hpp"

namespace {

std::string shipped() {
  std::ifstream f(EVADE_SOURCE_DIR "/firmware/ur/evade_control.script");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string refusal(const std::string& text) {
  try {
    evade::ur::parse_script_contract(text, "p");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(UrContract, ShippedProgramHasTheBenchmarkLimits) {
  const evade::ur::ScriptContract c = evade::ur::parse_script_contract(shipped(), "shipped");
  EXPECT_EQ(c.version, 1);
  EXPECT_NEAR(c.speed_limit, 3.14159265, 1e-9);
  EXPECT_EQ(c.accel, 40.0);
  EXPECT_EQ(c.stop_decel, 40.0);
  EXPECT_EQ(c.speedj_time, 0.008);
  EXPECT_EQ(c.watchdog_hz, 10.0);
}

TEST(UrContract, BrokenProgramsAreRefusedByName) {
  const std::string s = shipped();
  EXPECT_EQ(refusal(replaced(s, "  EVADE_ACCEL = 40.0", "  EVADE_ACCEL = fast")),
            "program 'p': line 14: EVADE_ACCEL = 'fast' is not a finite positive number");
  EXPECT_EQ(refusal(replaced(s, "  EVADE_WATCHDOG_HZ = 10", "")),
            "program 'p': constant EVADE_WATCHDOG_HZ is missing");
  EXPECT_EQ(refusal(replaced(s, "\nevade_control()", "\n")),
            "program 'p': no 'evade_control()' call: the program would define itself and not run");
  EXPECT_NE(refusal(replaced(s, "rtde_set_watchdog(", "textmsg(")).find("rtde_set_watchdog"),
            std::string::npos);
  EXPECT_NE(refusal(replaced(s, "EVADE_CONTRACT_VERSION = 1", "EVADE_CONTRACT_VERSION = 2"))
                .find("expected 1"),
            std::string::npos);
  EXPECT_NE(refusal("def other():\nend\n").find("def evade_control():"), std::string::npos);
}

}  // namespace
