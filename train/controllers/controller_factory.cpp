#include <stdexcept>

#include "apf/apf_params_file.hpp"
#include "controllers/apf_controller.hpp"
#include "controllers/apf_supervised_controller.hpp"
#include "controllers/controller.hpp"
#include "controllers/filter_controller.hpp"
#include "controllers/firmware_controller.hpp"
#include "controllers/oracle_controller.hpp"
#include "controllers/policy_controller.hpp"
#include "controllers/scripted_controller.hpp"

namespace evade {

ControllerFactory make_controller_factory(const std::string& spec) {
  SupervisedSpec supervised;  // policy+apf:MODEL,PARAMS / supervised:KIND[:ARG],PARAMS
  if (parse_supervised_spec(spec, &supervised)) return make_supervised_factory(supervised, nullptr);
  FilterSpec filter;  // filter:KIND[:ARG][,PARAMS] / policy+filter:MODEL[,PARAMS]
  if (parse_filter_spec(spec, &filter)) return make_filter_factory(filter, nullptr);
  ControllerFactory firmware;  // firmware:MODEL,PARAMS[,...]: the firmware in the loop
  if (make_firmware_factory(spec, &firmware)) return firmware;
  ControllerFactory oracle;  // oracle[:MODEL][,key=value...]: the privileged planner
  if (make_oracle_factory(spec, &oracle)) return oracle;
  const size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  auto no_arg = [&] {
    if (!arg.empty())
      throw std::invalid_argument("controller '" + kind + "' takes no argument, got '" + arg + "'");
  };
  if (kind == "scripted") {
    no_arg();
    return [] { return std::make_unique<ScriptedController>(); };
  }
  if (kind == "zero") {
    no_arg();
    return [] { return std::make_unique<ZeroController>(); };
  }
  if (kind == "apf") {  // apf: hand-picked parameters; apf:PARAMS.json: a parameter file
    const ApfParams<double> params =
        arg.empty() ? apf_hand_picked_params<double>() : load_apf_param_file(arg).params;
    return [params] { return std::make_unique<ApfController>(params); };
  }
  if (kind == "policy") {  // policy:MODEL.safetensors, run by the reference evaluator
    const std::shared_ptr<const PreparedPolicy> policy = load_policy_for_controller(arg);
    return [policy] { return std::make_unique<PolicyController>(policy); };
  }
  throw std::invalid_argument(
      "unknown controller kind '" + kind +
      "' (known: scripted, zero, apf, policy, policy+apf, supervised, firmware, filter, "
      "policy+filter, oracle)");
}

}  // namespace evade
