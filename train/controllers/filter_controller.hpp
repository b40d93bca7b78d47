// The predictive safety filter (runtime/safety_filter.hpp) around any controller, for
// `evade eval`:
//   filter:KIND[:ARG][,PARAMS.json]        e.g. filter:scripted, filter:apf:models/apf_2d.json
//   policy+filter:MODEL.safetensors[,PARAMS.json]
// policy+filter:M,P is filter:policy:M,P. The filter's parameters come from PARAMS.json
// (evade/codegen/safety_filter_params.hpp); without one, SafetyFilterConfig's defaults.
// The last comma-separated part is the parameter file when it ends in ".json"; the rest is the
// wrapped controller's spec (so to wrap supervised:..., which has commas, give PARAMS.json).
#pragma once

#include <atomic>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "controllers/controller.hpp"
#include "evade/runtime/safety_filter.hpp"

namespace evade {

// How often the filter acted, summed over every controller of a factory.
struct SafetyFilterUsage {
  std::atomic<long long> cycles{0};
  std::atomic<long long> acted{0};
  std::atomic<long long> active_constraints{0};  // sum over cycles
  std::atomic<long long> flag[kNumSafetyFilterFlags] = {};

  void add(const SafetyFilterOutput& out);
  // {"cycles": N, "acted": {"cycles": n, "percent": p}, "mean_active_constraints": m,
  //  "flags": {"active": {...}, ...}} (flags that never occurred are left out).
  nlohmann::json to_json() const;
  // "  Safety filter: acted on 3.10 % of N cycles, ..." for the table.
  std::string format() const;
};

class FilterController : public Controller {
 public:
  FilterController(std::unique_ptr<Controller> primary, const SafetyFilterConfig& config,
                   std::shared_ptr<SafetyFilterUsage> usage);
  void reset() override;
  void step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) override;
  bool attach_faults(FaultInjector* faults) override;
  void begin_episode(const EpisodeSpec& episode) override { primary_->begin_episode(episode); }
  const SafetyFilterOutput& last_output() const { return last_; }

 private:
  std::unique_ptr<Controller> primary_;
  SafetyFilterConfig config_;
  SafetyFilterState state_;
  std::shared_ptr<SafetyFilterUsage> usage_;
  SafetyFilterOutput last_ = {};
  FaultInjector* faults_ = nullptr;  // command faults between the primary and the filter
};

struct FilterSpec {
  std::string primary;      // the wrapped controller's spec
  std::string params_file;  // "" = SafetyFilterConfig defaults
};

// Parses the two syntaxes above. Returns false if `spec` is neither; throws
// std::invalid_argument naming the part for a malformed one.
bool parse_filter_spec(const std::string& spec, FilterSpec* out);

// Factory of filtered controllers; each adds its cycles to *usage (if non-null). Throws
// std::invalid_argument for a bad primary or parameter file (the message names file and key).
ControllerFactory make_filter_factory(const FilterSpec& spec,
                                      std::shared_ptr<SafetyFilterUsage> usage);

}  // namespace evade
