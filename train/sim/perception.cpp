#include "sim/perception.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "common/binary_io.hpp"
#include "evade/runtime/benchmark_spec.hpp"

namespace evade {
namespace {

struct NamedProfile {
  const char* name;
  PerceptionConfig config;
};

// shared/benchmark.md version 2, item 4.
const NamedProfile kProfiles[] = {
    {"ideal", {100.0, 0.0, spec::kObstacleObsNoise, 0.0}},
    {"camera", {30.0, 0.040, 0.010, 0.02}},
    {"degraded", {15.0, 0.080, 0.015, 0.10}},
};

const char* const kValid =
    "valid: a profile (ideal, camera, degraded), keys rate=HZ (0 < rate <= 100), latency=S "
    "(>= 0), noise=M (>= 0), dropout=P (0 <= P < 1), or a profile followed by keys "
    "(camera,latency=0.06); a key's value is a number or a range LO..HI";

[[noreturn]] void fail(const std::string& text, const std::string& what) {
  throw std::invalid_argument("perception \"" + text + "\": " + what + "; " + kValid);
}

double parse_number(const std::string& text, const std::string& key, const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    fail(text, key + " = \"" + s + "\" is not a number");
  return v;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void check_range(const std::string& text, const std::string& key, double v) {
  bool ok = true;
  if (key == "rate") ok = v > 0.0 && v <= 100.0;
  if (key == "latency" || key == "noise") ok = v >= 0.0;
  if (key == "dropout") ok = v >= 0.0 && v < 1.0;
  if (!ok) fail(text, key + " = " + number(v) + " is out of range");
}

double* field(PerceptionConfig* c, const std::string& key) {
  if (key == "rate") return &c->rate_hz;
  if (key == "latency") return &c->latency_s;
  if (key == "noise") return &c->noise_m;
  if (key == "dropout") return &c->dropout;
  return nullptr;
}

}  // namespace

bool is_every_step(const PerceptionConfig& c) {
  return c.rate_hz == 100.0 && c.latency_s == 0.0 && c.dropout == 0.0;
}

bool PerceptionSpec::randomised() const {
  return lo.rate_hz != hi.rate_hz || lo.latency_s != hi.latency_s || lo.noise_m != hi.noise_m ||
         lo.dropout != hi.dropout;
}

PerceptionSpec parse_perception(const std::string& text) {
  PerceptionSpec spec;
  spec.text = text;
  if (text.empty()) fail(text, "empty");
  size_t start = 0;
  bool first = true;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string token =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    start = comma == std::string::npos ? text.size() + 1 : comma + 1;
    const size_t eq = token.find('=');
    if (eq == std::string::npos) {
      bool known = false;
      for (const NamedProfile& p : kProfiles) {
        if (token == p.name) {
          known = true;
          spec.lo = spec.hi = p.config;
        }
      }
      if (!known) fail(text, "unknown profile \"" + token + "\"");
      if (!first) fail(text, "the profile \"" + token + "\" must come first");
      first = false;
      continue;
    }
    first = false;
    const std::string key = token.substr(0, eq);
    const std::string value = token.substr(eq + 1);
    double* lo = field(&spec.lo, key);
    double* hi = field(&spec.hi, key);
    if (!lo) fail(text, "unknown key \"" + key + "\"");
    const size_t dots = value.find("..");
    if (dots == std::string::npos) {
      *lo = *hi = parse_number(text, key, value);
    } else {
      *lo = parse_number(text, key, value.substr(0, dots));
      *hi = parse_number(text, key, value.substr(dots + 2));
      if (*lo > *hi) fail(text, key + " range " + value + " has LO > HI");
    }
    check_range(text, key, *lo);
    check_range(text, key, *hi);
  }
  return spec;
}

double obstacle_watchdog(const PerceptionSpec& spec) {
  return std::max(0.03, spec.hi.latency_s + 3.0 / spec.lo.rate_hz);
}

std::string describe_perception(const PerceptionConfig& c) {
  return "rate=" + number(c.rate_hz) + " Hz, latency=" + number(c.latency_s) +
         " s, noise=" + number(c.noise_m) + " m, dropout=" + number(c.dropout);
}

void ObstaclePerception::reset(const PerceptionSpec& spec, Rng stream, Rng noise,
                               const PathAt& before_start, bool noisy) {
  stream_ = stream;
  noise_ = noise;
  noisy_ = noisy;
  config_ = spec.lo;
  if (spec.randomised()) {
    config_.rate_hz = stream_.uniform(spec.lo.rate_hz, spec.hi.rate_hz);
    config_.latency_s = stream_.uniform(spec.lo.latency_s, spec.hi.latency_s);
    config_.noise_m = stream_.uniform(spec.lo.noise_m, spec.hi.noise_m);
    config_.dropout = stream_.uniform(spec.lo.dropout, spec.hi.dropout);
  }
  in_flight_.clear();
  latest_serial_ = seen_serial_ = -1;
  serial_ = 0;
  if (is_every_step(config_)) {
    phase_ = 0.0;
    next_capture_ = 1;  // the environment captures t = 0 itself (capture_now)
    return;
  }
  phase_ = stream_.uniform() / config_.rate_hz;
  // The newest capture that has arrived by t = 0, and those in flight then.
  const long first = static_cast<long>(std::floor((-config_.latency_s - phase_) * config_.rate_hz));
  double c[3];
  for (long n = first; capture_time(n) <= 0.0; ++n) {
    before_start.centre(capture_time(n), c);
    add(capture_time(n), c, n != first);
    next_capture_ = n + 1;
  }
}

void ObstaclePerception::add(double t, const double centre[3], bool may_drop) {
  Measurement m;
  m.capture_time = t;
  const double std = noisy_ ? config_.noise_m : 0.0;
  for (int a = 0; a < 3; ++a) m.centre[a] = centre[a] + std * noise_.normal();
  m.dropped = may_drop && config_.dropout > 0.0 && stream_.uniform() < config_.dropout;
  in_flight_.push_back(m);
}

void ObstaclePerception::capture(double t0, double t1, const PathAt& path) {
  double c[3];
  for (; capture_time(next_capture_) <= t1; ++next_capture_) {
    const double t = capture_time(next_capture_);
    if (t <= t0) continue;  // cannot happen once started; guards a reset at t0 > 0
    path.centre(t, c);
    add(t, c, true);
  }
}

void ObstaclePerception::capture_now(double t, const double centre[3]) {
  add(t, centre, false);
}

void ObstaclePerception::observe(double t, float centre[3], float* age, uint32_t* is_new) {
  // Arrivals by t (a hair of slack: latency 0.04 s at a step boundary arrives on that step).
  size_t arrived = 0;
  while (arrived < in_flight_.size() &&
         in_flight_[arrived].capture_time + config_.latency_s <= t + 1e-9) {
    if (!in_flight_[arrived].dropped) {
      latest_ = in_flight_[arrived];
      latest_serial_ = serial_;
    }
    ++serial_;
    ++arrived;
  }
  in_flight_.erase(in_flight_.begin(), in_flight_.begin() + static_cast<long>(arrived));
  for (int a = 0; a < 3; ++a) centre[a] = static_cast<float>(latest_.centre[a]);
  *age = static_cast<float>(t - latest_.capture_time);
  *is_new = latest_serial_ != seen_serial_ ? 1u : 0u;
  seen_serial_ = latest_serial_;
}

void ObstaclePerception::save(BinaryWriter* w) const {
  w->put(config_);
  w->put(phase_);
  w->put(next_capture_);
  w->put(noisy_);
  w->put(stream_);
  w->put(noise_);
  w->put_vector(in_flight_);
  w->put(latest_);
  w->put(latest_serial_);
  w->put(seen_serial_);
  w->put(serial_);
}

void ObstaclePerception::load(BinaryReader* r) {
  r->get_into(&config_);
  r->get_into(&phase_);
  r->get_into(&next_capture_);
  r->get_into(&noisy_);
  r->get_into(&stream_);
  r->get_into(&noise_);
  in_flight_ = r->get_vector<Measurement>();
  r->get_into(&latest_);
  r->get_into(&latest_serial_);
  r->get_into(&seen_serial_);
  r->get_into(&serial_);
}

}  // namespace evade
