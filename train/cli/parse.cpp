#include "parse.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "commands.hpp"

namespace evade::cli {

double parse_double(const std::string& text, const std::string& what) {
  if (text.empty()) throw CliError(what + ": empty value");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE)
    throw CliError(what + ": '" + text + "' is not a number");
  if (!std::isfinite(v)) throw CliError(what + ": '" + text + "' is not finite");
  return v;
}

std::vector<double> parse_double_list(const std::string& text, size_t count,
                                      const std::string& what) {
  std::vector<double> out;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    out.push_back(parse_double(item, what + " value " + std::to_string(out.size() + 1)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (out.size() != count)
    throw CliError(what + ": expected " + std::to_string(count) + " comma-separated values, got " +
                   std::to_string(out.size()));
  return out;
}

}  // namespace evade::cli
