#include "eval/eval_json.hpp"

namespace evade {

nlohmann::json episode_json(const EpisodeResult& e) {
  nlohmann::json ep = {{"seed", e.seed},
                       {"index", e.index},
                       {"outcome", outcome_name(e.outcome)},
                       {"type", motion_type_name(e.type)},
                       {"steps", e.steps},
                       {"min_clearance", e.min_clearance},
                       {"return", e.episode_return}};
  if (e.has_contact) ep["contact"] = contact_report_json(e.contact);
  return ep;
}

nlohmann::json contact_report_json(const ContactReport& c) {
  nlohmann::json j = {{"kind", contact_kind_name(c.kind)},
                      {"geometry", ur5e::kCapsules[c.capsule].name},
                      {"time", c.time},
                      {"step", c.step},
                      {"substep", c.substep},
                      {"depth", c.depth},
                      {"point", {c.point[0], c.point[1], c.point[2]}},
                      {"robot_speed", c.robot_speed},
                      {"relative_speed", c.relative_speed},
                      {"moving", c.moving}};
  if (c.other_capsule >= 0) j["other_geometry"] = ur5e::kCapsules[c.other_capsule].name;
  return j;
}

nlohmann::json perception_json(const PerceptionSpec& p) {
  auto key = [](double lo, double hi) {
    return lo == hi ? nlohmann::json(lo) : nlohmann::json::array({lo, hi});
  };
  return {{"spec", p.text},
          {"rate_hz", key(p.lo.rate_hz, p.hi.rate_hz)},
          {"latency_s", key(p.lo.latency_s, p.hi.latency_s)},
          {"noise_m", key(p.lo.noise_m, p.hi.noise_m)},
          {"dropout", key(p.lo.dropout, p.hi.dropout)}};
}

nlohmann::json summary_json(const EvalReport& r) {
  auto ms = [](const MeanStd& m) { return nlohmann::json{{"mean", m.mean}, {"std", m.std}}; };
  return {{"success", ms(r.success)},
          {"collision", ms(r.collision)},
          {"collision_moving", ms(r.collision_moving)},
          {"collision_standstill", ms(r.collision_standstill)},
          {"failure", ms(r.failure)},
          {"episode_length", ms(r.episode_length)}};
}

namespace {

nlohmann::json report_json(const EvalReport& r, const std::string& controller) {
  nlohmann::json j;
  j["controller"] = controller;
  j["dataset"] = dataset_name(r.options.dataset);
  j["benchmark_version"] = spec::kBenchmarkVersion;
  j["seed_base"] = r.options.seed_base;
  j["episodes_per_seed"] = r.options.episodes;
  j["perception"] = perception_json(r.options.env.perception);
  if (!r.options.ranges.is_benchmark())
    j["ranges"] = {{"speed_scale", r.options.ranges.speed_scale},
                   {"radius_max", r.options.ranges.radius_max}};
  j["summary"] = summary_json(r);
  j["seeds"] = nlohmann::json::array();
  for (const SeedRates& s : r.seeds)
    j["seeds"].push_back({{"seed", s.seed},
                          {"success", s.success},
                          {"collision", s.collision},
                          {"collision_moving", s.collision_moving},
                          {"collision_standstill", s.collision_standstill},
                          {"failure", s.failure},
                          {"episode_length", s.episode_length}});
  j["episodes"] = nlohmann::json::array();
  for (const EpisodeResult& e : r.episodes) j["episodes"].push_back(episode_json(e));
  j["nonfinite_commands"] = r.nonfinite_commands;
  j["wall_time_s"] = r.wall_time_s;
  j["steps_per_s_time"] = r.env_steps_per_s;
  j["threads"] = r.options.threads;
  return j;
}

// Each injected kind: its parameters and the share of cycles it was active.
nlohmann::json faults_json(const EvalReport& r) {
  nlohmann::json j = nlohmann::json::object();
  for (const FaultSpec& f : r.options.faults) {
    const long long n = r.fault_cycles[static_cast<int>(f.kind)];
    j[fault_kind_name(f.kind)] = {
        {"rate_per_s", f.rate},
        {"burst_cycles", f.cycles},
        {"active_cycles", n},
        {"active_percent", r.total_cycles > 0 ? 100.0 * n / r.total_cycles : 0.0}};
  }
  return j;
}

}  // namespace

void check_faults_supported(const std::string& spec, const std::vector<FaultSpec>& faults) {
  if (!faults.empty() && spec.rfind("firmware:", 0) == 0)
    throw std::invalid_argument(
        "not supported for firmware: controllers (the fault would have to enter the firmware "
        "between its policy and its supervisor); use policy+apf: instead");
}

EvalController make_eval_controller(const std::string& given, const PerceptionSpec& perception) {
  std::string spec = given;
  const bool has_supervisor = spec.rfind("policy+apf:", 0) == 0 ||
                              spec.rfind("supervised:", 0) == 0 || spec.rfind("firmware:", 0) == 0;
  if (has_supervisor && spec.find("obstacle_age=") == std::string::npos &&
      obstacle_watchdog(perception) > 0.03) {
    char buf[48];
    std::snprintf(buf, sizeof buf, ",obstacle_age=%.6g", obstacle_watchdog(perception));
    spec += buf;
  }
  EvalController c;
  SupervisedSpec supervised;  // policy+apf / supervised: count the sources it used
  FilterSpec filtered;        // policy+filter / filter: count the cycles it acted
  if (parse_supervised_spec(spec, &supervised)) {
    c.supervisor_usage = std::make_shared<SupervisorUsage>();
    c.factory = make_supervised_factory(supervised, c.supervisor_usage);
  } else if (parse_filter_spec(spec, &filtered)) {
    c.filter_usage = std::make_shared<SafetyFilterUsage>();
    c.factory = make_filter_factory(filtered, c.filter_usage);
  } else {
    c.factory = make_controller_factory(spec);
  }
  return c;
}

nlohmann::json eval_report_json(const EvalReport& report, const std::string& controller,
                                const EvalController& used) {
  nlohmann::json j = report_json(report, controller);
  if (used.supervisor_usage) j["supervisor"] = used.supervisor_usage->to_json();
  if (used.filter_usage) j["safety_filter"] = used.filter_usage->to_json();
  if (!report.options.faults.empty()) j["faults"] = faults_json(report);
  return j;
}

}  // namespace evade
