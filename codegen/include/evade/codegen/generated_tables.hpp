// Reads a table back out of generated source, for the checks that the generator wrote exactly the
// model's values (the generator's fuzz target and the code generation tests): the literals of
// "static const float NAME[...] = {...};" (hexfloat) or "static const int8_t NAME[...] = {...};"
// (decimal), in order, panel comment lines skipped. An empty vector if there is no such table.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

namespace evade {

// The text between the "{\n" and "\n};" of the table `type NAME[`, or "" without one.
inline std::string generated_table_body(const std::string& source, const std::string& type,
                                        const std::string& name) {
  const size_t start = source.find("static const " + type + " " + name + "[");
  if (start == std::string::npos) return "";
  const size_t open = source.find("{\n", start);
  const size_t close = open == std::string::npos ? open : source.find("\n};", open);
  if (close == std::string::npos) return "";
  return source.substr(open + 2, close - open - 2);
}

inline std::vector<float> generated_float_table(const std::string& source,
                                                const std::string& name) {
  const std::string body = generated_table_body(source, "float", name);
  std::vector<float> values;
  for (size_t at = 0; at < body.size();) {
    const size_t lit = body.find("0x", at);
    if (lit == std::string::npos) break;
    const size_t begin = lit > 0 && body[lit - 1] == '-' ? lit - 1 : lit;
    char* end = nullptr;
    values.push_back(std::strtof(body.c_str() + begin, &end));
    at = static_cast<size_t>(end - body.c_str());
  }
  return values;
}

inline std::vector<int> generated_int8_table(const std::string& source, const std::string& name) {
  const std::string body = generated_table_body(source, "int8_t", name);
  std::vector<int> values;
  for (size_t at = 0; at < body.size();) {
    const size_t line_end = std::min(body.find('\n', at), body.size());
    const std::string line = body.substr(at, line_end - at);
    at = line_end + 1;
    if (line.find("//") != std::string::npos) continue;  // a panel's comment line
    for (const char* p = line.c_str(); *p != '\0';) {
      char* end = nullptr;
      const long v = std::strtol(p, &end, 10);
      if (end == p) {
        ++p;
        continue;
      }
      values.push_back(static_cast<int>(v));
      p = end;
    }
  }
  return values;
}

}  // namespace evade
