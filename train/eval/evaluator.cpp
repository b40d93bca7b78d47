#include "eval/evaluator.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common/thread_pool.hpp"

namespace evade {

namespace {

MeanStd mean_std(const std::vector<double>& v) {
  MeanStd r;
  for (double x : v) r.mean += x;
  r.mean /= static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0.0;
    for (double x : v) ss += (x - r.mean) * (x - r.mean);
    r.std = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return r;
}

}  // namespace

EvalReport evaluate(const ControllerFactory& factory, const EvalOptions& options,
                    std::shared_ptr<const SimModel> model) {
  if (options.seeds < 1)
    throw std::invalid_argument("seeds must be >= 1, got " + std::to_string(options.seeds));
  if (options.episodes < 1)
    throw std::invalid_argument("episodes must be >= 1, got " + std::to_string(options.episodes));
  if (options.threads < 1)
    throw std::invalid_argument("threads must be >= 1, got " + std::to_string(options.threads));

  EvalReport report;
  report.options = options;
  const int total = options.seeds * options.episodes;
  report.episodes.resize(total);
  ThreadPool pool(options.threads);
  // One environment and one controller per worker, reused across that worker's episodes.
  std::vector<std::unique_ptr<ReachEnv>> envs(pool.size());
  std::vector<std::unique_ptr<Controller>> controllers(pool.size());
  for (int w = 0; w < pool.size(); ++w) {
    envs[w] = std::make_unique<ReachEnv>(model, options.env);
    controllers[w] = factory();
  }
  const auto t0 = std::chrono::steady_clock::now();
  pool.parallel_for(total, [&](int item, int worker) {
    const uint64_t seed = options.seed_base + static_cast<uint64_t>(item / options.episodes);
    const int index = item % options.episodes;
    Rng rng = episode_rng(seed, static_cast<uint64_t>(index));
    const EpisodeSpec episode = sample_episode(options.dataset, rng);
    ReachEnv& env = *envs[worker];
    Controller& controller = *controllers[worker];
    env.reset(episode);
    controller.reset();
    double qdot[ur5e::kNumJoints];
    while (env.outcome() == Outcome::kRunning) {
      controller.step(env.inputs(), qdot);
      env.step_velocity(qdot);
    }
    EpisodeResult& r = report.episodes[item];
    r.seed = seed;
    r.index = index;
    r.type = episode.motion.type;
    r.outcome = env.outcome();
    r.steps = env.steps();
    r.min_clearance = env.min_clearance();
    r.episode_return = env.episode_return();
    if (options.env.record) r.trajectory = env.trajectory();
  });
  report.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  long total_steps = 0;
  std::vector<double> success, collision, failure, length;
  for (int s = 0; s < options.seeds; ++s) {
    SeedRates rates{options.seed_base + static_cast<uint64_t>(s), 0, 0, 0, 0};
    for (int e = 0; e < options.episodes; ++e) {
      const EpisodeResult& r = report.episodes[s * options.episodes + e];
      rates.success += r.outcome == Outcome::kSuccess;
      rates.collision += is_collision(r.outcome);
      rates.failure += is_failure(r.outcome);
      rates.episode_length += r.steps;
      total_steps += r.steps;
    }
    const double n = options.episodes;
    rates.success *= 100.0 / n;
    rates.collision *= 100.0 / n;
    rates.failure *= 100.0 / n;
    rates.episode_length /= n;
    report.seeds.push_back(rates);
    success.push_back(rates.success);
    collision.push_back(rates.collision);
    failure.push_back(rates.failure);
    length.push_back(rates.episode_length);
  }
  report.success = mean_std(success);
  report.collision = mean_std(collision);
  report.failure = mean_std(failure);
  report.episode_length = mean_std(length);
  report.env_steps_per_s = report.wall_time_s > 0 ? total_steps / report.wall_time_s : 0.0;
  return report;
}

std::string format_table(const EvalReport& report, const std::string& title) {
  char buf[1024];
  const EvalOptions& o = report.options;
  std::snprintf(buf, sizeof buf,
                "%s — dataset %s, %d seeds x %d episodes (seeds %llu..%llu)\n"
                "  Success Rate (%%)    %6.2f ± %5.2f\n"
                "  Collision Rate (%%)  %6.2f ± %5.2f\n"
                "  Failure Rate (%%)    %6.2f ± %5.2f\n"
                "  Episode length      %7.1f ± %5.1f steps\n",
                title.c_str(), dataset_name(o.dataset), o.seeds, o.episodes,
                static_cast<unsigned long long>(o.seed_base),
                static_cast<unsigned long long>(o.seed_base + o.seeds - 1), report.success.mean,
                report.success.std, report.collision.mean, report.collision.std,
                report.failure.mean, report.failure.std, report.episode_length.mean,
                report.episode_length.std);
  return buf;
}

}  // namespace evade
