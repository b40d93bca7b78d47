// Safety filter parameter files (models/safety_filter.json): reading with clear errors. Used by
// evade-codegen --safety-filter-params and by evade eval (train/controllers/filter_controller.cpp).
//
// Format: a JSON object whose "params" object holds the keys of kSafetyFilterParamInfo and no
// others, each a finite number within its admissible range (integers where the table says so).
// A key marked optional may be left out: its default (SafetyFilterConfig's) is the behaviour of
// the files written before the key existed. Other top-level keys (provenance: tuning seeds,
// results) are kept, not read:
//   {"format": "evade-safety-filter-params", "version": 1,
//    "params": {"activation_distance": 0.1, "margin": 0.02, ...}, "tuning": {...}}
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "evade/runtime/safety_filter.hpp"

namespace evade {

// One parameter: its key, admissible range and the config field it sets (exactly one of real
// and integer is non-null; an integer parameter must be a whole number); optional: may be
// missing (the config's default).
struct SafetyFilterParamInfo {
  const char* name;
  double lower, upper;
  const char* unit;
  float SafetyFilterConfig::*real;
  int SafetyFilterConfig::*integer;
  bool optional = false;
};

constexpr int kSafetyFilterNumParams = 27;
extern const SafetyFilterParamInfo kSafetyFilterParamInfo[kSafetyFilterNumParams];

// Throws std::invalid_argument naming the file and the key ("safety filter params 'x.json':
// params.margin = -1 is outside the admissible range [0, 0.2] m").
SafetyFilterConfig load_safety_filter_param_file(const std::string& path);

// Checks a "params" object; `where` prefixes error messages.
SafetyFilterConfig safety_filter_params_from_json(const nlohmann::json& params,
                                                  const std::string& where);

// The "params" object of a config (every key of kSafetyFilterParamInfo).
nlohmann::json safety_filter_params_to_json(const SafetyFilterConfig& c);

}  // namespace evade
