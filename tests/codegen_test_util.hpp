// Helpers for the code generator tests: scratch directories, running the tools, model files.
#pragma once

#include <sys/wait.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "evade/model_file/policy_model.hpp"
#include "evade/model_file/random_policy.hpp"
#include "evade/model_file/safetensors.hpp"

namespace codegen_test {

// A fresh directory under the test temp dir, removed with its contents at scope exit.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = std::filesystem::temp_directory_path().string() + "/evade_codegen_XXXXXX";
    path_ = ::mkdtemp(pattern.data());
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::permissions(path_, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ignored);
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  // Names of the entries in the directory, sorted.
  std::vector<std::string> entries(const std::string& sub = "") const {
    std::vector<std::string> names;
    for (const auto& e :
         std::filesystem::directory_iterator(path_ + (sub.empty() ? "" : "/" + sub)))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::string path_;
};

struct RunResult {
  int status;
  std::string output;  // stdout and stderr
};

// Runs a shell command line, capturing its output in log_path.
inline RunResult run(const std::string& command, const std::string& log_path) {
  const int raw = std::system((command + " > '" + log_path + "' 2>&1").c_str());
  std::ifstream in(log_path);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::remove(log_path);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text.str()};
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

// A valid small model file image, and the same file with one change.
inline evade::SafetensorsFile small_file(const std::string& layout = "paper",
                                         bool obs_norm = false) {
  return evade::policy_to_safetensors(evade::make_random_policy(layout, {8, 4}, 3, obs_norm));
}

inline std::vector<uint8_t> bytes_of(const evade::SafetensorsFile& file) {
  return evade::serialize_safetensors(file);
}

inline float from_bits(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

// The values of the generated array `static const float NAME[...] = {...}` in source, parsed
// back from their hexfloat literals (separated by ", " and line breaks; strtof reads each up to
// its 'f'). Empty if there is no such array.
inline std::vector<float> float_array_literals(const std::string& source, const std::string& name) {
  std::vector<float> values;
  const size_t start = source.find("static const float " + name + "[");
  if (start == std::string::npos) return values;
  const size_t open = source.find("{\n", start);
  const size_t close = source.find("\n};", open);
  const std::string body = source.substr(open + 2, close - open - 2);
  const char* at = body.c_str();
  while (const char* hex = std::strstr(at, "0x")) {
    const char* begin = hex > body.c_str() && hex[-1] == '-' ? hex - 1 : hex;
    char* end = nullptr;
    values.push_back(std::strtof(begin, &end));
    at = end;
  }
  return values;
}

}  // namespace codegen_test
