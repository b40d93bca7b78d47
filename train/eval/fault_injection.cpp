#include "eval/fault_injection.hpp"

#include <limits>
#include <stdexcept>

#include "evade/runtime/benchmark_spec.hpp"

namespace evade {

namespace {

constexpr const char* kKindNames[kNumFaultKinds] = {"policy-nan",     "policy-range",
                                                    "obstacle-stale", "obstacle-frozen",
                                                    "joints-stale",   "joints-frozen"};
constexpr uint32_t kCycleUs = 10000;  // 100 Hz
// The out-of-range values' own stream, beside the schedule's (NoiseStream::kFaults).
constexpr uint64_t kValueStream = 0x100 + static_cast<uint64_t>(NoiseStream::kFaults);

std::string known_kinds() {
  std::string s;
  for (const char* name : kKindNames) s += std::string(s.empty() ? "" : ", ") + name;
  return s;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const size_t at = text.find(sep, start);
    parts.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return parts;
    start = at + 1;
  }
}

double parse_number(const std::string& text, const std::string& what) {
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw std::invalid_argument(what + ": '" + text + "' is not a number");
  return v;
}

}  // namespace

const char* fault_kind_name(FaultKind kind) {
  const int i = static_cast<int>(kind);
  return i >= 0 && i < kNumFaultKinds ? kKindNames[i] : "unknown";
}

std::vector<FaultSpec> parse_faults(const std::string& text) {
  std::vector<FaultSpec> faults;
  for (const std::string& item : split(text, ',')) {
    const std::vector<std::string> f = split(item, ':');
    if (f.size() > 3)
      throw std::invalid_argument("fault '" + item + "': expected KIND[:RATE[:CYCLES]]");
    FaultSpec spec{};
    bool known = false;
    for (int k = 0; k < kNumFaultKinds; ++k)
      if (f[0] == kKindNames[k]) spec.kind = static_cast<FaultKind>(k), known = true;
    if (!known)
      throw std::invalid_argument("unknown fault kind '" + f[0] + "' (known: " + known_kinds() +
                                  ")");
    for (const FaultSpec& other : faults)
      if (other.kind == spec.kind) throw std::invalid_argument("fault '" + f[0] + "' given twice");
    if (f.size() > 1) {
      spec.rate = parse_number(f[1], "fault '" + item + "' RATE");
      if (!(spec.rate > 0.0 && spec.rate <= 100.0))
        throw std::invalid_argument("fault '" + item + "': RATE must be in (0, 100] bursts/s");
    }
    if (f.size() > 2) {
      const double cycles = parse_number(f[2], "fault '" + item + "' CYCLES");
      if (!(cycles >= 1 && cycles <= spec::kMaxSteps) || cycles != static_cast<int>(cycles))
        throw std::invalid_argument("fault '" + item + "': CYCLES must be an integer in [1, " +
                                    std::to_string(spec::kMaxSteps) + "]");
      spec.cycles = static_cast<int>(cycles);
    }
    faults.push_back(spec);
  }
  return faults;
}

FaultInjector::FaultInjector(std::vector<FaultSpec> faults) : faults_(std::move(faults)) {}

void FaultInjector::reset(const EpisodeSpec& episode) {
  schedule_rng_ = noise_rng(episode, NoiseStream::kFaults);
  value_rng_ = Rng::stream(episode.noise_seed, kValueStream);
  cycle_ = 0;
  stamps_ = {};
  for (int k = 0; k < kNumFaultKinds; ++k) remaining_[k] = 0, active_cycles_[k] = 0;
}

void FaultInjector::begin_cycle(RawInputs* in) {
  const uint32_t now = cycle_ * kCycleUs;
  for (const FaultSpec& f : faults_) {
    // One draw per kind and cycle whatever is active, so the schedule of one kind never
    // depends on another's.
    const double u = schedule_rng_.uniform();
    int& left = remaining_[static_cast<int>(f.kind)];
    if (left > 0) {
      --left;
    } else if (u < f.rate * spec::kControlDt) {
      left = f.cycles;
    }
  }
  // A held input repeats what the controller got last cycle (its values, and for a stale one
  // its stamp too); in the first cycle there is nothing older, so it is this cycle's.
  const bool first = cycle_ == 0;
  if (!first && (active(FaultKind::kObstacleStale) || active(FaultKind::kObstacleFrozen))) {
    for (int a = 0; a < 3; ++a) in->obstacle_centre[a] = delivered_.obstacle_centre[a];
    in->obstacle_radius = delivered_.obstacle_radius;
  }
  if (!first && (active(FaultKind::kJointsStale) || active(FaultKind::kJointsFrozen)))
    for (int j = 0; j < ur5e::kNumJoints; ++j) in->q[j] = delivered_.q[j];
  stamps_.now_us = now;
  if (first || !active(FaultKind::kObstacleStale)) stamps_.obstacle_us = now;
  if (first || !active(FaultKind::kJointsStale)) stamps_.joint_us = now;
  delivered_ = *in;
  for (int k = 0; k < kNumFaultKinds; ++k) active_cycles_[k] += remaining_[k] > 0;
  ++cycle_;
}

void FaultInjector::corrupt_command(double qdot[ur5e::kNumJoints]) {
  if (active(FaultKind::kPolicyNan))
    for (int j = 0; j < ur5e::kNumJoints; ++j) qdot[j] = std::numeric_limits<double>::quiet_NaN();
  if (active(FaultKind::kPolicyRange)) {
    for (int j = 0; j < ur5e::kNumJoints; ++j) qdot[j] = value_rng_.uniform(-3.0, 3.0) * spec::kPi;
    const double sign = qdot[0] < 0.0 ? -1.0 : 1.0;
    qdot[0] = sign * value_rng_.uniform(1.5, 3.0) * spec::kPi;
  }
}

}  // namespace evade
