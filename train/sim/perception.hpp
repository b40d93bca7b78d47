// The perception system that measures the obstacle (shared/benchmark.md version 2, item 4).
//
// A measurement is captured at the profile's rate (phase random per episode), carries its
// capture time, and becomes visible once its latency has passed; a dropped one never arrives. At
// every control step the controller sees the latest arrived measurement: its centre (true centre
// at the capture instant + N(0, noise) per axis), the exact radius, its age and whether it is new
// this step. The profile `ideal` is version 1's observation exactly (a measurement at every
// control step, no delay): same noise draws, same bits.
//
// Profiles: ideal (100 Hz, 0 s, 0.005 m, 0), camera (30 Hz, 0.040 s, 0.010 m, 2 %),
// degraded (15 Hz, 0.080 s, 0.015 m, 10 %). A spec string names a profile, sets keys, or both
// ("camera,latency=0.06"); a key's value may be a range LO..HI drawn uniformly per episode from
// the episode's own stream, so episode k of seed s is the same whatever ran before it.
#pragma once

#include <string>
#include <vector>

#include "evade/runtime/benchmark_spec.hpp"
#include "sim/rng.hpp"

namespace evade {

class BinaryReader;
class BinaryWriter;

struct PerceptionConfig {
  double rate_hz = 100.0;  // measurements per second, (0, 100]
  double latency_s = 0.0;  // capture to arrival [s], >= 0
  double noise_m =
      spec::kObstacleObsNoise;  // per-axis standard deviation of the measured centre [m], >= 0
  double dropout = 0.0;         // probability that a measurement never arrives, [0, 1)
};

// Version 1's observation: a measurement captured at every control step and seen at once.
bool is_every_step(const PerceptionConfig& c);

// What `evade eval --perception`, `evade stress` and the training config's `perception` accept.
struct PerceptionSpec {
  std::string text = "ideal";  // canonical form: profile name, or key=value list
  PerceptionConfig lo, hi;     // per key: fixed when lo == hi
  bool randomised() const;
};

// Parses "ideal" | "camera" | "degraded" | "k=v,..." | "PROFILE,k=v,..." with keys rate [Hz],
// latency [s], noise [m], dropout [probability]; a value is a number or LO..HI. Throws
// std::invalid_argument naming the bad token and listing what is valid.
PerceptionSpec parse_perception(const std::string& text);

// The supervisor's obstacle watchdog that fits a profile [s]: its largest latency plus three of
// its slowest periods (two measurements in a row may be lost), at least ideal's 30 ms.
double obstacle_watchdog(const PerceptionSpec& spec);

// "rate=30 Hz, latency=0.040 s, noise=0.010 m, dropout=0.02" (for tables and JSON).
std::string describe_perception(const PerceptionConfig& c);

// The obstacle measurements of one episode. The environment calls capture() with every control
// step's obstacle path and observe() at the end of the step.
class ObstaclePerception {
 public:
  // The true obstacle centre at time t within the step being simulated [s].
  struct PathAt {
    virtual ~PathAt() = default;
    virtual void centre(double t, double out[3]) const = 0;
  };

  // Draws the episode's configuration (ranges) and phase from `stream`; noise comes from `noise`
  // (the episode's obstacle-observation stream, as in version 1). Measurements captured before
  // the episode (t <= 0) see the obstacle on its path with the start offset; the newest one that
  // has arrived by t = 0 always arrives (an episode starts with a measurement).
  void reset(const PerceptionSpec& spec, Rng stream, Rng noise, const PathAt& before_start,
             bool noisy);
  // Captures the measurements due in (t0, t1] from the path of that interval.
  void capture(double t0, double t1, const PathAt& path);
  // Version 1: the measurement captured at t, centre given (only when is_every_step()).
  void capture_now(double t, const double centre[3]);
  // The latest measurement arrived by t: centre, age [s], new since the previous observe().
  void observe(double t, float centre[3], float* age, uint32_t* is_new);

  const PerceptionConfig& config() const { return config_; }

  void save(BinaryWriter* w) const;
  void load(BinaryReader* r);

 private:
  struct Measurement {
    double capture_time;
    double centre[3];
    bool dropped;
  };
  double capture_time(long n) const { return phase_ + static_cast<double>(n) / config_.rate_hz; }
  void add(double t, const double centre[3], bool may_drop);

  PerceptionConfig config_;
  double phase_ = 0.0;
  long next_capture_ = 0;  // index n of the next capture, at phase + n / rate
  bool noisy_ = true;
  Rng stream_{0}, noise_{0};
  std::vector<Measurement> in_flight_;  // captured, not yet arrived (oldest first)
  Measurement latest_ = {};             // the newest arrived
  long latest_serial_ = -1, seen_serial_ = -1, serial_ = 0;
};

}  // namespace evade
