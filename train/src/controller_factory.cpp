#include <stdexcept>

#include "evade/train/controller.hpp"
#include "evade/train/scripted_controller.hpp"

namespace evade {

ControllerFactory make_controller_factory(const std::string& spec) {
  const size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  auto no_arg = [&] {
    if (!arg.empty()) throw std::invalid_argument("controller '" + kind + "' takes no argument, got '" + arg + "'");
  };
  if (kind == "scripted") {
    no_arg();
    return [] { return std::make_unique<ScriptedController>(); };
  }
  if (kind == "zero") {
    no_arg();
    return [] { return std::make_unique<ZeroController>(); };
  }
  throw std::invalid_argument("unknown controller kind '" + kind + "' (known: scripted, zero)");
}

}  // namespace evade
