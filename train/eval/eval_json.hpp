// The `evade eval` run as a library: the controller of a --controller spec with the usage counters
// its report carries, and the report as the JSON `evade eval --json` writes. The CLI and the Python
// package (python/src/evaluate_binding.cpp) both call these, so both give the same document.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "controllers/apf_supervised_controller.hpp"
#include "controllers/filter_controller.hpp"
#include "eval/evaluator.hpp"

namespace evade {

struct EvalController {
  ControllerFactory factory;
  std::shared_ptr<SupervisorUsage> supervisor_usage;  // policy+apf: / supervised:, else null
  std::shared_ptr<SafetyFilterUsage> filter_usage;    // policy+filter: / filter:, else null
};

// The controller of `evade eval --controller SPEC`; throws std::invalid_argument naming the kind or
// argument on bad input (as make_controller_factory). Under a perception profile slower than
// ideal, a supervised controller (policy+apf:, supervised:, firmware:) without its own
// obstacle_age= gets the profile's obstacle_watchdog(), so that the profile's normal delay is
// not a stale input.
// Refuses fault injection where it cannot act: a firmware: controller (the fault would have to
// enter the firmware between its policy and its supervisor). Throws std::invalid_argument.
void check_faults_supported(const std::string& spec, const std::vector<FaultSpec>& faults);

EvalController make_eval_controller(const std::string& spec,
                                    const PerceptionSpec& perception = PerceptionSpec());

// One episode of the report's "episodes" (evade-ursim writes its outcome log with it too).
nlohmann::json episode_json(const EpisodeResult& episode);

// Benchmark v2's contact report of one collision (the "contact" of an episode in the report).
nlohmann::json contact_report_json(const ContactReport& contact);

// The profile as given and, per key, its value or [lo, hi] range (the report's "perception").
nlohmann::json perception_json(const PerceptionSpec& perception);

// Mean and std over the seeds of every rate and the episode length (the report's "summary").
nlohmann::json summary_json(const EvalReport& report);

// The whole report (benchmark v2's contact reports included); `controller` is the spec it ran.
nlohmann::json eval_report_json(const EvalReport& report, const std::string& controller,
                                const EvalController& used);

}  // namespace evade
