// Perception profiles (benchmark v2, item 4) and the stamped observation (issue 15): the parser's
// rules, the measurement timing against a known path, ideal = version 1, determinism, and the
// rich_stamped velocity estimate and latency compensation.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "evade/runtime/observation.hpp"
#include "evade/runtime/supervisor.hpp"
#include "sim/perception.hpp"
#include "sim/reach_env.hpp"
#include "sim/sim_model.hpp"
#include "sim/task_sampler.hpp"

namespace evade {
namespace {

std::shared_ptr<const SimModel> model() {
  static const std::shared_ptr<const SimModel> m = SimModel::load();
  return m;
}

EpisodeSpec episode_of(uint64_t seed, int index) {
  Rng rng = episode_rng(seed, static_cast<uint64_t>(index));
  return sample_episode(Dataset::kCombined, rng);
}

std::string parse_error(const std::string& text) {
  try {
    parse_perception(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(PerceptionSpec, ProfilesAreTheBenchmarkTable) {
  const PerceptionSpec ideal = parse_perception("ideal");
  EXPECT_EQ(ideal.lo.rate_hz, 100.0);
  EXPECT_EQ(ideal.lo.latency_s, 0.0);
  EXPECT_EQ(ideal.lo.noise_m, spec::kObstacleObsNoise);
  EXPECT_EQ(ideal.lo.dropout, 0.0);
  EXPECT_TRUE(is_every_step(ideal.lo));
  const PerceptionSpec camera = parse_perception("camera");
  EXPECT_EQ(camera.lo.rate_hz, 30.0);
  EXPECT_EQ(camera.lo.latency_s, 0.040);
  EXPECT_EQ(camera.lo.noise_m, 0.010);
  EXPECT_EQ(camera.lo.dropout, 0.02);
  EXPECT_FALSE(camera.randomised());
  const PerceptionSpec degraded = parse_perception("degraded");
  EXPECT_EQ(degraded.lo.rate_hz, 15.0);
  EXPECT_EQ(degraded.lo.latency_s, 0.080);
  EXPECT_EQ(degraded.lo.noise_m, 0.015);
  EXPECT_EQ(degraded.lo.dropout, 0.10);
}

TEST(PerceptionSpec, KeysOverrideAndRanges) {
  const PerceptionSpec s = parse_perception("camera,latency=0.06");
  EXPECT_EQ(s.lo.rate_hz, 30.0);
  EXPECT_EQ(s.lo.latency_s, 0.06);
  const PerceptionSpec k = parse_perception("rate=50,dropout=0.05");
  EXPECT_EQ(k.lo.rate_hz, 50.0);
  EXPECT_EQ(k.lo.latency_s, 0.0);  // unset keys are ideal's
  EXPECT_EQ(k.lo.dropout, 0.05);
  const PerceptionSpec r = parse_perception("rate=15..100,latency=0..0.1");
  EXPECT_TRUE(r.randomised());
  EXPECT_EQ(r.lo.rate_hz, 15.0);
  EXPECT_EQ(r.hi.rate_hz, 100.0);
  EXPECT_EQ(r.hi.latency_s, 0.1);
}

TEST(PerceptionSpec, BadInputNamesTheTokenAndListsWhatIsValid) {
  for (const char* bad :
       {"webcam", "latency=-0.01", "rate=120", "rate=0", "dropout=1", "dropout=-0.1", "noise=-1",
        "speed=3", "rate=abc", "latency=0.1..0.05", "rate=30,camera", ""}) {
    const std::string e = parse_error(bad);
    EXPECT_NE(e.find("valid: a profile (ideal, camera, degraded)"), std::string::npos)
        << bad << ": " << e;
    EXPECT_NE(e.find(std::string("\"") + bad + "\""), std::string::npos) << e;
  }
  EXPECT_NE(parse_error("rate=120").find("rate = 120 is out of range"), std::string::npos);
  EXPECT_NE(parse_error("webcam").find("unknown profile \"webcam\""), std::string::npos);
}

// The obstacle on a known path x = t (m, s): every measurement's centre is the path at its
// capture time, so centre.x == now - age exactly (no noise), ages stay within latency and
// latency + one period (no dropout), and a measurement is new at the profile's rate.
struct LinePath : ObstaclePerception::PathAt {
  void centre(double t, double out[3]) const override {
    out[0] = t;
    out[1] = 2.0 * t;
    out[2] = 0.5;
  }
};

// Runs perception over control cycles 0..steps of `path` (the capture over each cycle, then the
// observation at its end) and calls seen(k, now, centre, age, is_new) for each.
template <class Seen>
void observe_cycles(ObstaclePerception* p, const LinePath& path, int steps, Seen seen) {
  for (int k = 0; k <= steps; ++k) {
    const double now = k * spec::kControlDt;
    if (k > 0) p->capture((k - 1) * spec::kControlDt, now, path);
    float c[3], age;
    uint32_t is_new;
    p->observe(now, c, &age, &is_new);
    seen(k, now, c, age, is_new);
  }
}

TEST(ObstaclePerception, MeasurementsAreThePathAtTheirCaptureTime) {
  const LinePath path;
  ObstaclePerception p;
  p.reset(parse_perception("rate=30,latency=0.045,dropout=0"), Rng(1), Rng(2), path, false);
  int arrivals = 0;
  const int steps = 300;
  observe_cycles(&p, path, steps,
                 [&](int k, double now, const float* c, float age, uint32_t is_new) {
                   EXPECT_NEAR(c[0], now - age, 2e-6) << k;
                   EXPECT_NEAR(c[1], 2.0 * (now - age), 4e-6) << k;
                   EXPECT_GE(age, 0.045 - 1e-6) << k;
                   EXPECT_LE(age, 0.045 + 1.0 / 30.0 + 1e-6) << k;
                   arrivals += static_cast<int>(is_new);
                 });
  EXPECT_NEAR(arrivals, 30.0 * steps * spec::kControlDt, 2.0);
}

TEST(ObstaclePerception, DropoutLosesThatShareAndAgesGrow) {
  const LinePath path;
  ObstaclePerception p;
  p.reset(parse_perception("rate=100,latency=0.02,dropout=0.3"), Rng(3), Rng(4), path, false);
  int arrivals = 0;
  float max_age = 0;
  const int steps = 4000;
  observe_cycles(&p, path, steps, [&](int, double, const float*, float age, uint32_t is_new) {
    arrivals += static_cast<int>(is_new);
    max_age = std::fmax(max_age, age);
  });
  EXPECT_NEAR(arrivals / static_cast<double>(steps), 0.7, 0.03);
  EXPECT_GT(max_age, 0.02 + 0.025);  // a few lost in a row happen
}

// The environment: ideal gives age 0 and a new measurement every step; camera stamps follow the
// profile; an episode is the same episode on every run (its own streams).
TEST(ReachEnvPerception, IdealIsFreshEveryStepAndCameraIsLate) {
  const EpisodeSpec episode = episode_of(1000000000ull, 3);
  for (const char* profile : {"ideal", "camera"}) {
    EnvOptions o;
    o.perception = parse_perception(profile);
    ReachEnv env(model(), o);
    env.reset(episode);
    int arrivals = 0, steps = 0;
    float min_age = 1e9f, max_age = 0;
    const double zero[6] = {};
    while (env.outcome() == Outcome::kRunning && steps < 200) {
      const RawInputs& in = env.inputs();
      arrivals += static_cast<int>(in.obstacle_new);
      min_age = std::fmin(min_age, in.obstacle_age);
      max_age = std::fmax(max_age, in.obstacle_age);
      env.step_velocity(zero);
      ++steps;
    }
    if (std::string(profile) == "ideal") {
      EXPECT_EQ(arrivals, steps);
      EXPECT_EQ(max_age, 0.0f);
    } else {
      EXPECT_GE(min_age, 0.04f - 1e-6f);
      EXPECT_NEAR(arrivals, steps * 0.3, 3.0);
    }
  }
}

TEST(ReachEnvPerception, SameEpisodeSameMeasurements) {
  const EpisodeSpec episode = episode_of(1000000001ull, 7);
  auto trace = [&] {
    EnvOptions o;
    o.perception = parse_perception("degraded");
    ReachEnv env(model(), o);
    env.reset(episode);
    std::vector<float> t;
    const double qdot[6] = {0.2, -0.1, 0.1, 0.0, 0.1, 0.0};
    for (int k = 0; k < 100 && env.outcome() == Outcome::kRunning; ++k) {
      const RawInputs& in = env.inputs();
      t.insert(t.end(), {in.obstacle_centre[0], in.obstacle_centre[1], in.obstacle_centre[2],
                         in.obstacle_age, static_cast<float>(in.obstacle_new)});
      env.step_velocity(qdot);
    }
    return t;
  };
  EXPECT_EQ(trace(), trace());
}

// rich_stamped on camera-like stamps of a line at 1.5 m/s: the velocity fitted over capture
// times and the centre extrapolated to now are far closer to the truth than rich's, which
// assumes a sample every 10 ms and no delay.
TEST(StampedObservation, VelocityAndLatencyCompensationOnALine) {
  const float v = 1.5f;
  ObsState rich, stamped;
  obs_state_reset(&rich);
  obs_state_reset(&stamped);
  RawInputs in{};
  for (int j = 0; j < 6; ++j) in.q[j] = static_cast<float>(spec::kStartPose[j]);
  in.obstacle_radius = 0.05f;
  float obs_rich[kRichObsDim], obs_stamped[kRichObsDim];
  FkResult<float> fk;
  double err_rich = 0, err_stamped = 0, verr_rich = 0, verr_stamped = 0;
  for (int k = 0; k < 60; ++k) {
    const double now = k * 0.01;
    // 30 Hz camera (captures at 0, 1/30, ...), 40 ms latency.
    const int n = static_cast<int>(std::floor((now - 0.04 + 1e-9) * 30.0));
    const double capture = n / 30.0;
    const int prev = static_cast<int>(std::floor((now - 0.01 - 0.04 + 1e-9) * 30.0));
    in.obstacle_centre[0] = static_cast<float>(0.2 + v * capture);
    in.obstacle_centre[1] = 0.3f;
    in.obstacle_centre[2] = 0.4f;
    in.obstacle_age = static_cast<float>(now - capture);
    in.obstacle_new = k == 0 || n != prev ? 1u : 0u;
    build_observation(ObsLayout::kRich, in, &rich, obs_rich, &fk);
    build_observation(ObsLayout::kRichStamped, in, &stamped, obs_stamped, &fk);
    if (k < 30) continue;  // windows full
    const double true_x = 0.2 + v * now;
    const float ee_x = fk.frame[6].p.x;
    err_rich += std::fabs(obs_rich[kPaperObsDim] + ee_x - true_x);
    err_stamped += std::fabs(obs_stamped[kPaperObsDim] + ee_x - true_x);
    verr_rich += std::fabs(obs_rich[kPaperObsDim + 3] - v);
    verr_stamped += std::fabs(obs_stamped[kPaperObsDim + 3] - v);
  }
  EXPECT_LT(err_stamped / 30, 2e-3);   // m: extrapolation is exact on a line
  EXPECT_GT(err_rich / 30, 0.05);      // >= 40 ms late at 1.5 m/s
  EXPECT_LT(verr_stamped / 30, 0.01);  // m/s
  EXPECT_GT(verr_rich / 30, 0.1);      // held samples read as stops, then as jumps (0.14)
  EXPECT_GT(verr_rich, 10 * verr_stamped);
}

TEST(StampedObservation, IdealStampsReadAsRich) {
  ObsState rich, stamped;
  obs_state_reset(&rich);
  obs_state_reset(&stamped);
  RawInputs in{};
  for (int j = 0; j < 6; ++j) in.q[j] = static_cast<float>(spec::kStartPose[j]);
  in.obstacle_radius = 0.07f;
  in.obstacle_new = 1u;
  float a[kRichObsDim], b[kRichObsDim];
  FkResult<float> fk;
  for (int k = 0; k < 40; ++k) {
    in.obstacle_centre[0] = 0.3f + 0.8f * std::sin(0.3f * k);
    in.obstacle_centre[1] = -0.2f + 0.01f * k;
    in.obstacle_centre[2] = 0.5f;
    build_observation(ObsLayout::kRich, in, &rich, a, &fk);
    build_observation(ObsLayout::kRichStamped, in, &stamped, b, &fk);
    for (int i = 0; i < kRichObsDim; ++i) EXPECT_NEAR(a[i], b[i], 2e-3f * (1 + std::fabs(a[i])));
  }
}

TEST(StampedObservation, NonFiniteOrHugeAgeNeverExtrapolatesFar) {
  ObsState s;
  obs_state_reset(&s);
  RawInputs in{};
  in.obstacle_new = 1u;
  float v[3], c[3];
  for (int k = 0; k < 8; ++k) {
    in.obstacle_centre[0] = 0.01f * k;  // 1 m/s
    obs_update_velocity_stamped(&s, in, v, c);
  }
  in.obstacle_new = 0u;
  in.obstacle_age = 100.0f;  // a measurement 100 s old
  obs_update_velocity_stamped(&s, in, v, c);
  EXPECT_NEAR(c[0], 0.07f + v[0] * kMaxExtrapolation, 1e-5f);
  in.obstacle_age = std::nanf("");
  obs_update_velocity_stamped(&s, in, v, c);
  EXPECT_EQ(c[0], 0.07f);  // no extrapolation from a NaN age
}

// Supervisor rule 2 on the obstacle's own watchdog: late within the limit is fresh; older, or
// from the future, is stale.
TEST(StampedSupervisor, ObstacleWatchdog) {
  SupervisorConfig cfg;
  cfg.max_obstacle_age_us = 140000;
  EXPECT_FALSE(supervisor_detail::stale(1000000, 1000000 - 100000, cfg.max_obstacle_age_us));
  EXPECT_TRUE(supervisor_detail::stale(1000000, 1000000 - 150000, cfg.max_obstacle_age_us));
  EXPECT_TRUE(supervisor_detail::stale(1000000, 1000000 + 10, cfg.max_obstacle_age_us));
  EXPECT_DOUBLE_EQ(obstacle_watchdog(parse_perception("ideal")), 0.03);
  EXPECT_NEAR(obstacle_watchdog(parse_perception("camera")), 0.04 + 0.1, 1e-12);
  EXPECT_NEAR(obstacle_watchdog(parse_perception("degraded")), 0.08 + 0.2, 1e-12);
}

}  // namespace
}  // namespace evade
