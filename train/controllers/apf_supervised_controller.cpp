#include "controllers/apf_supervised_controller.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "apf/apf_params_file.hpp"
#include "evade/runtime/policy_kernels.hpp"
#include "eval/fault_injection.hpp"

namespace evade {

void SupervisorUsage::add(const SupervisorOutput& out) {
  ++cycles;
  ++source[static_cast<int>(out.source)];
  ++reason[static_cast<int>(out.reason)];
  for (int b = 0; b < kNumSupervisorFlags; ++b)
    if (out.flags & (1u << b)) ++flag[b];
}

nlohmann::json SupervisorUsage::to_json() const {
  const long long n = cycles.load();
  auto entry = [n](long long c) {
    return nlohmann::json{
        {"cycles", c},
        {"percent", n > 0 ? 100.0 * static_cast<double>(c) / static_cast<double>(n) : 0.0}};
  };
  nlohmann::json j;
  j["cycles"] = n;
  for (int s = 0; s < kNumSupervisorSources; ++s)
    j["source"][supervisor_source_name(static_cast<SupervisorSource>(s))] = entry(source[s].load());
  j["reason"] = nlohmann::json::object();
  for (int r = 0; r < kNumSupervisorReasons; ++r)
    if (reason[r].load() > 0)
      j["reason"][supervisor_reason_name(static_cast<SupervisorReason>(r))] =
          entry(reason[r].load());
  j["flags"] = nlohmann::json::object();
  for (int b = 0; b < kNumSupervisorFlags; ++b)
    if (flag[b].load() > 0) j["flags"][supervisor_flag_name(b)] = entry(flag[b].load());
  return j;
}

std::string SupervisorUsage::format() const {
  const long long n = cycles.load();
  auto pct = [n](long long c) {
    return n > 0 ? 100.0 * static_cast<double>(c) / static_cast<double>(n) : 0.0;
  };
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "  Supervisor: policy %.2f %%, apf %.2f %%, stop %.2f %% of %lld cycles\n",
                pct(source[0].load()), pct(source[1].load()), pct(source[2].load()), n);
  std::string s = buf;
  std::string reasons;
  for (int r = 0; r < kNumSupervisorReasons; ++r) {
    if (reason[r].load() == 0) continue;
    std::snprintf(buf, sizeof buf, "%s%s %.2f %%", reasons.empty() ? "" : ", ",
                  supervisor_reason_name(static_cast<SupervisorReason>(r)), pct(reason[r].load()));
    reasons += buf;
  }
  return s + "  Supervisor reasons: " + reasons + "\n";
}

ApfSupervisedController::ApfSupervisedController(std::unique_ptr<Controller> primary,
                                                 const SupervisorConfig& config,
                                                 std::shared_ptr<SupervisorUsage> usage)
    : primary_(std::move(primary)), config_(config), usage_(std::move(usage)) {
  supervisor_reset(&state_, config_);
}

void ApfSupervisedController::reset() {
  primary_->reset();
  supervisor_reset(&state_, config_);
  obstacle_stamper_.reset();
  cycle_ = 0;
}

bool ApfSupervisedController::attach_faults(FaultInjector* faults) {
  faults_ = faults;
  return true;
}

void ApfSupervisedController::step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) {
  double primary[ur5e::kNumJoints];
  primary_->step(in, primary);
  if (faults_) faults_->corrupt_command(primary);  // a faulty primary, seen by the supervisor
  float policy[ur5e::kNumJoints];
  for (int j = 0; j < ur5e::kNumJoints; ++j) policy[j] = static_cast<float>(primary[j]);
  SupervisorInputs si;
  si.raw = in;
  si.now_us = cycle_ * 10000u;  // simulated 100 Hz clock; the inputs are this cycle's
  si.joint_stamp_us = si.now_us;
  // Captured obstacle_age ago when it arrived (perception profile; 0 under ideal), as the SIL HAL.
  si.obstacle_stamp_us = obstacle_stamper_.stamp_us(in, si.now_us);
  if (faults_) {  // the injector's clock: stale faults hold a stamp
    si.now_us = faults_->stamps().now_us;
    si.joint_stamp_us = faults_->stamps().joint_us;
    si.obstacle_stamp_us = faults_->stamps().obstacle_us;
  }
  si.policy_qdot = policy;
  last_ = supervisor_step(config_, &state_, si);
  for (int j = 0; j < ur5e::kNumJoints; ++j) qdot_cmd[j] = last_.qdot[j];
  if (usage_) usage_->add(last_);
  ++cycle_;
}

bool parse_supervised_spec(const std::string& spec, SupervisedSpec* out) {
  std::string rest;
  std::string prefix;
  if (spec.rfind("policy+apf:", 0) == 0) {
    prefix = "policy:";
    rest = spec.substr(11);
  } else if (spec.rfind("supervised:", 0) == 0) {
    rest = spec.substr(11);
  } else {
    return false;
  }
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const size_t comma = rest.find(',', start);
    parts.push_back(
        rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  const std::string kind = prefix.empty() ? "supervised" : "policy+apf";
  if (parts.size() < 2 || parts[0].empty() || parts[1].empty())
    throw std::invalid_argument(
        "controller '" + kind + "' needs " +
        (prefix.empty() ? "PRIMARY,PARAMS.json" : "MODEL.safetensors,PARAMS.json") + ", got '" +
        rest + "'");
  SupervisedSpec s;
  s.primary = prefix + parts[0];
  s.apf_params = parts[1];
  for (size_t i = 2; i < parts.size(); ++i) {
    const std::string& opt = parts[i];
    const size_t eq = opt.find('=');
    const std::string key = opt.substr(0, eq),
                      value = eq == std::string::npos ? "" : opt.substr(eq + 1);
    char* end = nullptr;
    if (key == "clearance") {
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !std::isfinite(v) || v < 0)
        throw std::invalid_argument("controller '" + kind + "': clearance=" + value +
                                    " is not a distance >= 0 [m]");
      s.apf_clearance = static_cast<float>(v);
    } else if (key == "hold") {
      const long v = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || v < 0 || v > 100000)
        throw std::invalid_argument("controller '" + kind + "': hold=" + value +
                                    " is not a cycle count >= 0");
      s.apf_hold_cycles = static_cast<int>(v);
    } else if (key == "obstacle_age") {
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !std::isfinite(v) || v <= 0 || v > 4000)
        throw std::invalid_argument("controller '" + kind + "': obstacle_age=" + value +
                                    " is not a time > 0 [s]");
      s.obstacle_age = v;
    } else if (key == "arithmetic" && !prefix.empty()) {
      PolicyArithmetic a;
      if (!find_policy_arithmetic(value.c_str(), &a))
        throw std::invalid_argument("controller '" + kind + "': arithmetic '" + value +
                                    "' is not strict or fma");
      s.arithmetic = value;
    } else {
      throw std::invalid_argument("controller '" + kind + "': unknown option '" + opt +
                                  "' (known: clearance=M, hold=N, obstacle_age=S" +
                                  (prefix.empty() ? ")" : ", arithmetic=strict|fma)"));
    }
  }
  *out = s;
  return true;
}

ControllerFactory make_supervised_factory(const SupervisedSpec& spec,
                                          std::shared_ptr<SupervisorUsage> usage) {
  const ControllerFactory primary = make_controller_factory(
      spec.arithmetic.empty() ? spec.primary : spec.primary + ",arithmetic=" + spec.arithmetic);
  SupervisorConfig config;
  config.apf = apf_params_cast<float>(load_apf_param_file(spec.apf_params).params);
  config.apf_clearance = spec.apf_clearance;
  config.apf_hold_cycles = spec.apf_hold_cycles;
  if (spec.obstacle_age > 0)
    config.max_obstacle_age_us = static_cast<uint32_t>(std::ceil(spec.obstacle_age * 1e6));
  return [primary, config, usage] {
    return std::make_unique<ApfSupervisedController>(primary(), config, usage);
  };
}

}  // namespace evade
