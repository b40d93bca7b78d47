#include "evade/codegen/ranged_param.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace evade {

std::string param_number_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double read_ranged_param(const nlohmann::json& params, const char* name, double lower, double upper,
                         const char* unit, const std::string& prefix) {
  const std::string key = std::string("params.") + name;
  if (!params.contains(name)) throw std::invalid_argument(prefix + "missing key " + key);
  const nlohmann::json& v = params.at(name);
  if (!v.is_number())
    throw std::invalid_argument(prefix + key + " must be a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lower || x > upper)
    throw std::invalid_argument(prefix + key + " = " + param_number_text(x) +
                                " is outside the admissible range [" + param_number_text(lower) +
                                ", " + param_number_text(upper) + "] " + unit);
  return x;
}

}  // namespace evade
