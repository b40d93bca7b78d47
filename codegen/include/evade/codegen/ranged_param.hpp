// One bounded number of a parameter file's "params" object (models/apf_*.json,
// models/safety_filter.json): both readers check their keys the same way, with the same messages.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace evade {

// params[name] as a finite number in [lower, upper] (unit names the range's unit in the message).
// Throws std::invalid_argument starting with prefix and naming "params.NAME" when it is missing,
// not a number, non-finite or out of range.
double read_ranged_param(const nlohmann::json& params, const char* name, double lower, double upper,
                         const char* unit, const std::string& prefix);

// A number as messages show it: shortest form that reads back ("%.17g").
std::string param_number_text(double v);

}  // namespace evade
