#include "apf/apf_params_file.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "evade/codegen/ranged_param.hpp"
#include "sim/obstacle_motion.hpp"

namespace evade {

namespace {

std::string known_names() {
  std::string s;
  for (const ApfParamInfo& info : kApfParamInfo)
    s += (s.empty() ? "" : ", ") + std::string(info.name);
  return s;
}

}  // namespace

ApfParams<double> apf_params_from_json(const nlohmann::json& params, const std::string& where) {
  const std::string prefix = where + ": ";
  if (!params.is_object())
    throw std::invalid_argument(
        prefix + "\"params\" must be an object of the APF parameters, got " + params.dump());
  for (auto it = params.begin(); it != params.end(); ++it) {
    bool known = false;
    for (const ApfParamInfo& info : kApfParamInfo) known = known || it.key() == info.name;
    if (!known)
      throw std::invalid_argument(prefix + "unknown key params." + it.key() +
                                  " (known: " + known_names() + ")");
  }
  ApfParams<double> p = apf_hand_picked_params<double>();
  for (int i = 0; i < kApfNumParams; ++i) {
    const ApfParamInfo& info = kApfParamInfo[i];
    const double x =
        read_ranged_param(params, info.name, info.lower, info.upper, info.unit, prefix);
    apf_param(p, i) = x;
  }
  return p;
}

ApfParamFile load_apf_param_file(const std::string& path) {
  const std::string where = "apf params '" + path + "'";
  std::ifstream f(path);
  if (!f) throw std::invalid_argument(where + ": cannot open the file");
  std::stringstream text;
  text << f.rdbuf();
  ApfParamFile out;
  out.path = path;
  try {
    out.document = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {  // parse errors, number overflow
    throw std::invalid_argument(where + ": not valid JSON (" + e.what() + ")");
  }
  if (!out.document.is_object())
    throw std::invalid_argument(where + ": the top level must be a JSON object");
  if (!out.document.contains("params")) throw std::invalid_argument(where + ": missing key params");
  out.params = apf_params_from_json(out.document.at("params"), where);
  if (out.document.contains("dataset")) {
    const nlohmann::json& d = out.document.at("dataset");
    Dataset dataset;
    if (!d.is_string() || !parse_dataset(d.get<std::string>(), &dataset))
      throw std::invalid_argument(where + ": dataset = " + d.dump() +
                                  " is not one of \"1d\", \"2d\", \"3d\", \"combined\"");
    out.dataset = d.get<std::string>();
  }
  return out;
}

nlohmann::json apf_params_to_json(const ApfParams<double>& p) {
  nlohmann::json j = nlohmann::json::object();
  for (int i = 0; i < kApfNumParams; ++i) j[kApfParamInfo[i].name] = apf_param(p, i);
  return j;
}

std::string apf_params_to_string(const ApfParams<double>& p) {
  std::string s;
  char buf[64];
  for (int i = 0; i < kApfNumParams; ++i) {
    std::snprintf(buf, sizeof buf, "%s%s=%.4g", i ? " " : "", kApfParamInfo[i].name,
                  apf_param(p, i));
    s += buf;
  }
  return s;
}

}  // namespace evade
