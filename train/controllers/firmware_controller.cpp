#include "controllers/firmware_controller.hpp"

#include <cmath>
#include <stdexcept>

#include "apf/apf_params_file.hpp"
#include "controllers/apf_supervised_controller.hpp"
#include "evade/codegen/safety_filter_params.hpp"
#include "evade/model_file/content_hash.hpp"
#include "evade/model_file/safetensors.hpp"

namespace evade {

FirmwareController::FirmwareController(const firmware::FirmwareConfig& config)
    : config_(config), state_(std::make_unique<firmware::FirmwareState>()) {
  reset();
}

void FirmwareController::reset() {
  firmware::firmware_reset(config_, state_.get());
  hal_.reset();
  cycle_ = 0;
}

void FirmwareController::step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) {
  hal_.set_inputs(in, cycle_ * 10000u);  // simulated 100 Hz clock, as policy+apf
  firmware::firmware_cycle(config_, state_.get(), hal_);
  for (int j = 0; j < ur5e::kNumJoints; ++j) qdot_cmd[j] = hal_.command()[j];
  ++cycle_;
}

firmware::FirmwareConfig firmware_config(const std::string& apf_params, float apf_clearance,
                                         int apf_hold_cycles, double obstacle_age) {
  firmware::FirmwareConfig config;
  if (obstacle_age > 0)
    config.supervisor.max_obstacle_age_us = static_cast<uint32_t>(std::ceil(obstacle_age * 1e6));
  config.supervisor.apf = apf_params_cast<float>(load_apf_param_file(apf_params).params);
  config.supervisor.apf_clearance = apf_clearance;
  config.supervisor.apf_hold_cycles = apf_hold_cycles;
  return config;
}

namespace {

// The firmware runs the code generated from one model: refuse any other file.
void check_compiled_model(const std::string& path) {
  std::string hash;
  try {
    hash = tensor_content_hash(read_safetensors(path).tensors);
  } catch (const std::exception& e) {
    throw std::invalid_argument("controller 'firmware': cannot read model file: " +
                                std::string(e.what()));
  }
  if (hash != firmware::policy::kContentHash)
    throw std::invalid_argument(
        "controller 'firmware': model file '" + path + "' has content hash " + hash +
        ", but the firmware is built with the generated code of '" + firmware::policy::kModelFile +
        "' (" + firmware::policy::kContentHash +
        "); use that file or rebuild the firmware for this model");
}

}  // namespace

bool parse_firmware_spec(const std::string& spec, firmware::FirmwareConfig* out) {
  const std::string kPrefix = "firmware:";
  if (spec.rfind(kPrefix, 0) != 0) return false;
  // The safety filter option (`filter` or `filter=FILE.json`, anywhere after MODEL,PARAMS) is the
  // firmware's own; the rest has the argument form of
  // policy+apf:MODEL,PARAMS[,clearance=M][,hold=N].
  std::string rest;
  bool filter = false;
  std::string filter_params;
  {
    const std::string args = spec.substr(kPrefix.size());
    size_t start = 0;
    bool first = true;
    while (true) {
      const size_t comma = args.find(',', start);
      const std::string part =
          args.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (part == "filter" || part.rfind("filter=", 0) == 0) {
        if (filter) throw std::invalid_argument("controller 'firmware': filter given twice");
        filter = true;
        filter_params = part.size() > 7 ? part.substr(7) : "";
        if (part.size() == 7)
          throw std::invalid_argument("controller 'firmware': filter= needs a parameter file");
      } else {
        rest += (first ? "" : ",") + part;
        first = false;
      }
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  SupervisedSpec s;
  try {
    parse_supervised_spec("policy+apf:" + rest, &s);
  } catch (const std::invalid_argument& e) {
    std::string msg = e.what();
    const std::string from = "'policy+apf'";
    const size_t at = msg.find(from);
    if (at != std::string::npos) msg.replace(at, from.size(), "'firmware'");
    throw std::invalid_argument(msg);
  }
  check_compiled_model(s.primary.substr(std::string("policy:").size()));
  const char* compiled = policy_arithmetic_name(firmware::policy::kArithmetic);
  if (!s.arithmetic.empty() && s.arithmetic != compiled)
    throw std::invalid_argument("controller 'firmware': arithmetic '" + s.arithmetic +
                                "', but the firmware is built with the " + compiled +
                                " arithmetic (docs/arithmetic.md)");
  firmware::FirmwareConfig config =
      firmware_config(s.apf_params, s.apf_clearance, s.apf_hold_cycles, s.obstacle_age);
  if (filter) {
    config.filter.enabled = true;
    if (!filter_params.empty()) config.filter.config = load_safety_filter_param_file(filter_params);
  }
  *out = config;
  return true;
}

bool make_firmware_factory(const std::string& spec, ControllerFactory* out) {
  firmware::FirmwareConfig config;
  if (!parse_firmware_spec(spec, &config)) return false;
  *out = [config] { return std::make_unique<FirmwareController>(config); };
  return true;
}

}  // namespace evade
