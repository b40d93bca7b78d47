#include <algorithm>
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
  if (kind == "policy") {
    // policy:MODEL.safetensors[,latency_comp=on|off][,arithmetic=strict|fma]: the reference
    // evaluator; arithmetic=fma gives the bits of code generated with --arithmetic fma.
    std::string path = arg;
    bool latency_comp = false;
    PolicyArithmetic arithmetic = PolicyArithmetic::kStrict;
    const size_t comma = arg.find(',');
    if (comma != std::string::npos) {
      path = arg.substr(0, comma);
      size_t start = comma + 1;
      while (start <= arg.size()) {
        const size_t end = std::min(arg.find(',', start), arg.size());
        const std::string option = arg.substr(start, end - start);
        start = end + 1;
        if (option == "latency_comp=on" || option == "latency_comp=off") {
          latency_comp = option == "latency_comp=on";
        } else if (option.rfind("arithmetic=", 0) == 0) {
          const std::string name = option.substr(std::string("arithmetic=").size());
          if (!find_policy_arithmetic(name.c_str(), &arithmetic))
            throw std::invalid_argument("controller 'policy': arithmetic '" + name +
                                        "' is not strict or fma");
        } else {
          throw std::invalid_argument("controller 'policy': unknown option '" + option +
                                      "' (known: latency_comp=on|off, arithmetic=strict|fma)");
        }
      }
    }
    const std::shared_ptr<const PreparedPolicy> policy = load_policy_for_controller(path);
    const ObsLayout layout = policy->view().layout;
    if (latency_comp && latency_compensated(layout) == layout)
      throw std::invalid_argument(
          "controller 'policy': latency_comp=on needs a model of layout rich (its compensated "
          "form is rich_stamped); '" +
          path + "' has layout " + obs_layout_info(layout).name);
    return [policy, latency_comp, arithmetic] {
      return std::make_unique<PolicyController>(policy, latency_comp, arithmetic);
    };
  }
  throw std::invalid_argument(
      "unknown controller kind '" + kind +
      "' (known: scripted, zero, apf, policy, policy+apf, supervised, firmware, filter, "
      "policy+filter, oracle)");
}

}  // namespace evade
