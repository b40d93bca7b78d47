#include "eval/evaluator.hpp"

#include <array>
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
  std::vector<std::unique_ptr<FaultInjector>> faults(pool.size());
  std::vector<char> faults_inside(pool.size(), 0);  // the controller applies command faults
  for (int w = 0; w < pool.size(); ++w) {
    envs[w] = std::make_unique<ReachEnv>(model, options.env);
    controllers[w] = factory();
    if (!options.faults.empty()) {
      faults[w] = std::make_unique<FaultInjector>(options.faults);
      faults_inside[w] = controllers[w]->attach_faults(faults[w].get());
    }
  }
  std::vector<std::array<long long, kNumFaultKinds>> fault_cycles(total);
  std::vector<long long> nonfinite(static_cast<size_t>(total), 0);
  const auto t0 = std::chrono::steady_clock::now();
  pool.parallel_for(total, [&](int item, int worker) {
    const uint64_t seed = options.seed_base + static_cast<uint64_t>(item / options.episodes);
    const int index = item % options.episodes;
    Rng rng = episode_rng(seed, static_cast<uint64_t>(index));
    const EpisodeSpec episode = sample_episode(options.dataset, rng, options.ranges);
    ReachEnv& env = *envs[worker];
    Controller& controller = *controllers[worker];
    env.reset(episode);
    controller.reset();
    controller.begin_episode(episode);  // ignored by all but the oracle
    FaultInjector* fault = faults[worker].get();
    if (fault) fault->reset(episode);
    double qdot[ur5e::kNumJoints];
    while (env.outcome() == Outcome::kRunning) {
      if (!fault) {
        controller.step(env.inputs(), qdot);
      } else {
        RawInputs in = env.inputs();
        fault->begin_cycle(&in);
        controller.step(in, qdot);
        if (!faults_inside[worker]) fault->corrupt_command(qdot);
      }
      for (int j = 0; j < ur5e::kNumJoints; ++j) nonfinite[item] += !std::isfinite(qdot[j]);
      env.step_velocity(qdot);
    }
    for (int k = 0; k < kNumFaultKinds; ++k)
      fault_cycles[item][k] = fault ? fault->active_cycles()[k] : 0;
    EpisodeResult& r = report.episodes[item];
    r.seed = seed;
    r.index = index;
    r.type = episode.motion.type;
    r.outcome = env.outcome();
    r.steps = env.steps();
    r.min_clearance = env.min_clearance();
    r.episode_return = env.episode_return();
    r.has_contact = env.contact() != nullptr;
    r.contact = r.has_contact ? *env.contact() : ContactReport{};
    if (options.env.record) r.trajectory = env.trajectory();
  });
  report.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  for (size_t i = 0; i < report.episodes.size(); ++i) {
    report.nonfinite_commands += nonfinite[i];
    for (int k = 0; k < kNumFaultKinds; ++k) report.fault_cycles[k] += fault_cycles[i][k];
  }
  summarise_episodes(&report);
  return report;
}

void summarise_episodes(EvalReport* report) {
  const EvalOptions& options = report->options;
  if (report->episodes.size() != static_cast<size_t>(options.seeds) * options.episodes)
    throw std::invalid_argument("summarise_episodes: " + std::to_string(report->episodes.size()) +
                                " episodes, expected seeds x episodes = " +
                                std::to_string(options.seeds * options.episodes));
  long total_steps = 0;
  report->seeds.clear();
  std::vector<double> success, collision, failure, length, moving, standstill;
  for (int s = 0; s < options.seeds; ++s) {
    SeedRates rates{options.seed_base + static_cast<uint64_t>(s), 0, 0, 0, 0, 0, 0};
    for (int e = 0; e < options.episodes; ++e) {
      const EpisodeResult& r = report->episodes[s * options.episodes + e];
      rates.success += r.outcome == Outcome::kSuccess;
      rates.collision += is_collision(r.outcome);
      rates.collision_moving += is_collision(r.outcome) && r.contact.moving;
      rates.collision_standstill += is_collision(r.outcome) && !r.contact.moving;
      rates.failure += is_failure(r.outcome);
      rates.episode_length += r.steps;
      total_steps += r.steps;
    }
    const double n = options.episodes;
    rates.success *= 100.0 / n;
    rates.collision *= 100.0 / n;
    rates.collision_moving *= 100.0 / n;
    rates.collision_standstill *= 100.0 / n;
    rates.failure *= 100.0 / n;
    rates.episode_length /= n;
    report->seeds.push_back(rates);
    success.push_back(rates.success);
    collision.push_back(rates.collision);
    failure.push_back(rates.failure);
    length.push_back(rates.episode_length);
    moving.push_back(rates.collision_moving);
    standstill.push_back(rates.collision_standstill);
  }
  report->success = mean_std(success);
  report->collision = mean_std(collision);
  report->failure = mean_std(failure);
  report->episode_length = mean_std(length);
  report->collision_moving = mean_std(moving);
  report->collision_standstill = mean_std(standstill);
  report->env_steps_per_s = report->wall_time_s > 0 ? total_steps / report->wall_time_s : 0.0;
  report->total_cycles = total_steps;
}

std::string format_table(const EvalReport& report, const std::string& title) {
  char buf[1024];
  const EvalOptions& o = report.options;
  std::snprintf(buf, sizeof buf,
                "%s — dataset %s, benchmark v%d, perception %s, %d seeds x %d episodes (seeds "
                "%llu..%llu)\n"
                "  Success Rate (%%)    %6.2f ± %5.2f\n"
                "  Collision Rate (%%)  %6.2f ± %5.2f  (moving %.2f, standstill %.2f)\n"
                "  Failure Rate (%%)    %6.2f ± %5.2f\n"
                "  Episode length      %7.1f ± %5.1f steps\n",
                title.c_str(), dataset_name(o.dataset), spec::kBenchmarkVersion,
                o.env.perception.text.c_str(), o.seeds, o.episodes,
                static_cast<unsigned long long>(o.seed_base),
                static_cast<unsigned long long>(o.seed_base + o.seeds - 1), report.success.mean,
                report.success.std, report.collision.mean, report.collision.std,
                report.collision_moving.mean, report.collision_standstill.mean, report.failure.mean,
                report.failure.std, report.episode_length.mean, report.episode_length.std);
  return buf;
}

}  // namespace evade
