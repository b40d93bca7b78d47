// APF parameter files (models/apf_*.json): reading with clear errors, writing.
//
// Format: a JSON object. Only "params" is required: an object with exactly the seven parameter
// names of kApfParamInfo (runtime/apf.hpp), each a finite number within its admissible range.
// The fit and the tuners add provenance beside it, e.g.
//   {"format": "evade-apf-params", "version": 1, "dataset": "2d", "tuner": "ceres",
//    "params": {"k_att": 3.0, ...}, "seeds": [100000000, 100000001],
//    "validation": {"seeds": [...], "episodes_per_seed": 100, "success": 71.5, ...},
//    "wall_time_s": 123.4, ...}
// "dataset", if present, must name a dataset; other keys are kept but not interpreted.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "evade/runtime/apf.hpp"

namespace evade {

struct ApfParamFile {
  std::string path;
  ApfParams<double> params;
  std::string dataset;      // "" if the file names none
  nlohmann::json document;  // the whole file
};

// Reads and checks a parameter file. Throws std::invalid_argument with a message that names the
// file, the key and the offending value ("apf params 'models/x.json': params.d0 = -1 is outside
// the admissible range [0.01, 0.5] m").
ApfParamFile load_apf_param_file(const std::string& path);

// Checks a "params" object; `where` prefixes error messages (e.g. the file name).
ApfParams<double> apf_params_from_json(const nlohmann::json& params, const std::string& where);

// The "params" object for p (all seven keys, full double precision).
nlohmann::json apf_params_to_json(const ApfParams<double>& p);

// "k_att=3 v_max=1 ..." for logs.
std::string apf_params_to_string(const ApfParams<double>& p);

}  // namespace evade
