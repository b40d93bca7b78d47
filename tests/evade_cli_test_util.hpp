// Runs the `evade` CLI from a test and captures what it printed (stdout and stderr together).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace evade_test {

struct CommandResult {
  int status;       // exit status, -1 if the command could not run or was killed
  std::string out;  // stdout and stderr
};

// `build/bin/evade ARGS` (EVADE_BIN_DIR is set by the test's CMake target).
inline CommandResult run_evade(const std::string& args) {
  const std::string cmd = std::string(EVADE_BIN_DIR) + "/evade " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  CommandResult r{-1, ""};
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace evade_test
