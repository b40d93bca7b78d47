#include "apf/apf_fit.hpp"

#include <ceres/ceres.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "apf/apf_params_file.hpp"
#include "common/thread_pool.hpp"
#include "controllers/apf_controller.hpp"
#include "eval/evaluator.hpp"
#include "sim/rng.hpp"

namespace evade {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of the process (all threads), user + system: the tuners' cost on a shared machine.
double process_cpu_seconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The parameters are optimised as x = log(p): positive by construction, and one step size
// fits gains that span decades (k_rep ~ 1e-3 vs d0 ~ 0.1).
template <class T>
ApfParams<T> params_from_log(const T* x) {
  using std::exp;
  ApfParams<T> p;
  for (int i = 0; i < kApfNumParams; ++i) apf_param(p, i) = exp(x[i]);
  return p;
}

double clip_to_range(double v, int i) {
  const ApfParamInfo& info = kApfParamInfo[i];
  return v < info.lower ? info.lower : (v > info.upper ? info.upper : v);
}

// Every parameter clipped to its admissible range (kApfParamInfo).
ApfParams<double> clipped_to_ranges(ApfParams<double> p) {
  for (int i = 0; i < kApfNumParams; ++i) apf_param(p, i) = clip_to_range(apf_param(p, i), i);
  return p;
}

void set_log_bounds(ceres::Problem* problem, double* x) {
  for (int i = 0; i < kApfNumParams; ++i) {
    problem->SetParameterLowerBound(x, i, std::log(kApfParamInfo[i].lower));
    problem->SetParameterUpperBound(x, i, std::log(kApfParamInfo[i].upper));
  }
}

// All episodes in one residual block, rolled out in parallel: each episode writes its own slice,
// so the residuals (and Ceres' single-threaded sum over them) do not depend on the thread count.
struct RolloutBatchResidual {
  const std::vector<ApfRolloutEpisode>* episodes;
  std::vector<int> offsets;  // first residual of each episode
  ApfRolloutCost cost;
  ThreadPool* pool;
  template <class T>
  bool operator()(const T* x, T* residuals) const {
    const ApfParams<T> p = params_from_log(x);
    pool->parallel_for(static_cast<int>(episodes->size()), [&](int e, int) {
      apf_rollout(p, (*episodes)[e], cost, residuals + offsets[e]);
    });
    return true;
  }
};

struct ImitationResidual {
  const ApfDemoStep* demo;
  template <class T>
  bool operator()(const T* x, T* residuals) const {
    const ApfParams<T> p = params_from_log(x);
    T q[ur5e::kNumJoints], target[3], centre[3], velocity[3], qdot[ur5e::kNumJoints];
    for (int j = 0; j < ur5e::kNumJoints; ++j) q[j] = T(demo->q[j]);
    for (int a = 0; a < 3; ++a) {
      target[a] = T(demo->target[a]);
      centre[a] = T(demo->centre[a]);
      velocity[a] = T(demo->velocity[a]);
    }
    apf_joint_velocity(p, q, target, centre, T(demo->radius), velocity, qdot);
    for (int j = 0; j < ur5e::kNumJoints; ++j) residuals[j] = qdot[j] - T(demo->qdot[j]);
    return true;
  }
};

// Stops a solve that has stalled: less than stall_decrease relative cost decrease over the last
// stall_iterations iterations. On the rough rollout cost LM otherwise spends its remaining
// iterations on rejected or tiny steps.
class StallCallback : public ceres::IterationCallback {
 public:
  StallCallback(int iterations, double decrease) : iterations_(iterations), decrease_(decrease) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    const double best = best_.empty() ? it.cost : std::min(best_.back(), it.cost);
    best_.push_back(best);
    const int n = static_cast<int>(best_.size());
    if (iterations_ > 0 && n > iterations_ && best > (1.0 - decrease_) * best_[n - 1 - iterations_])
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    return ceres::SOLVER_CONTINUE;
  }

 private:
  int iterations_;
  double decrease_;
  std::vector<double> best_;
};

ApfSolveResult solve(ceres::Problem* problem, double* x, const ApfSolveOptions& options,
                     Clock::time_point t0) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.num_threads = 1;  // deterministic: residual blocks are summed in one fixed order
  // The rollout cost is rough (contacts and arrivals switch on and off between iterations);
  // accepting a few uphill steps keeps LM from stalling on the first bump.
  so.use_nonmonotonic_steps = options.nonmonotonic_steps;
  so.max_consecutive_nonmonotonic_steps = 5;
  StallCallback stall(options.stall_iterations, options.stall_decrease);
  so.callbacks.push_back(&stall);
  so.minimizer_progress_to_stdout = options.verbose;
  so.logging_type = options.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  ApfSolveResult r;
  // exp(log(bound)) can round just outside the admissible range.
  r.params = clipped_to_ranges(params_from_log(x));
  r.initial_cost = summary.initial_cost;
  r.final_cost = summary.final_cost;
  r.iterations = static_cast<int>(summary.iterations.size()) - 1;
  r.termination = ceres::TerminationTypeToString(summary.termination_type) + std::string(": ") +
                  summary.message;
  r.usable = summary.IsSolutionUsable();
  r.time_s = seconds_since(t0);
  return r;
}

void start_to_log(const ApfParams<double>& start, double x[kApfNumParams]) {
  for (int i = 0; i < kApfNumParams; ++i) x[i] = std::log(clip_to_range(apf_param(start, i), i));
}

}  // namespace

ApfSolveResult solve_apf_rollouts(const std::vector<ApfRolloutEpisode>& episodes,
                                  const ApfRolloutCost& cost, const ApfParams<double>& start,
                                  const ApfSolveOptions& options) {
  const auto t0 = Clock::now();
  double x[kApfNumParams];
  start_to_log(start, x);
  ThreadPool pool(options.threads);
  auto* functor = new RolloutBatchResidual{&episodes, {}, cost, &pool};
  int total = 0;
  for (const ApfRolloutEpisode& ep : episodes) {
    functor->offsets.push_back(total);
    total += apf_rollout_num_residuals(ep);
  }
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<RolloutBatchResidual, ceres::DYNAMIC, kApfNumParams>(functor,
                                                                                           total),
      nullptr, x);
  set_log_bounds(&problem, x);
  return solve(&problem, x, options, t0);
}

ApfRolloutStats apf_rollout_stats(const std::vector<ApfRolloutEpisode>& episodes,
                                  const ApfRolloutCost& cost, const ApfParams<double>& p,
                                  ThreadPool* pool) {
  const int n = static_cast<int>(episodes.size());
  std::vector<double> costs(n, 0.0);
  std::vector<ApfRolloutInfo> infos(n);
  auto one = [&](int e, int) {
    std::vector<double> r(apf_rollout_num_residuals(episodes[e]), 0.0);
    apf_rollout(p, episodes[e], cost, r.data(), &infos[e]);
    for (double v : r) costs[e] += 0.5 * v * v;
  };
  if (pool) {
    pool->parallel_for(n, one);
  } else {
    for (int e = 0; e < n; ++e) one(e, 0);
  }
  ApfRolloutStats s;  // summed in episode order: independent of the thread count
  for (int e = 0; e < n; ++e) {
    s.cost += costs[e];
    s.success += infos[e].outcome == RolloutOutcome::kSuccess;
    s.collision += infos[e].outcome == RolloutOutcome::kCollision;
    s.running += infos[e].outcome == RolloutOutcome::kRunning;
  }
  return s;
}

ApfSolveResult fit_apf_imitation(const std::vector<ApfDemoStep>& demos,
                                 const ApfParams<double>& start, const ApfSolveOptions& options) {
  const auto t0 = Clock::now();
  double x[kApfNumParams];
  start_to_log(start, x);
  ceres::Problem problem;
  for (const ApfDemoStep& d : demos) {
    auto* f = new ceres::AutoDiffCostFunction<ImitationResidual, ur5e::kNumJoints, kApfNumParams>(
        new ImitationResidual{&d});
    problem.AddResidualBlock(f, nullptr, x);
  }
  set_log_bounds(&problem, x);
  return solve(&problem, x, options, t0);
}

std::vector<ApfRolloutEpisode> apf_training_episodes(const ApfFitOptions& o) {
  std::vector<ApfRolloutEpisode> episodes;
  for (int s = 0; s < o.train_seeds; ++s) {
    for (int e = 0; e < o.train_episodes; ++e) {
      Rng rng = episode_rng(o.train_seed_base + static_cast<uint64_t>(s), static_cast<uint64_t>(e));
      episodes.push_back(make_rollout_episode(sample_episode(o.dataset, rng), o.horizon));
    }
  }
  return episodes;
}

ApfValidation validate_apf(const ApfParams<double>& p, Dataset dataset, uint64_t seed_base,
                           int seeds, int episodes, int threads,
                           std::shared_ptr<const SimModel> model) {
  EvalOptions eo;
  eo.dataset = dataset;
  eo.seeds = seeds;
  eo.episodes = episodes;
  eo.seed_base = seed_base;
  eo.threads = threads;
  const EvalReport report =
      evaluate([p] { return std::make_unique<ApfController>(p); }, eo, std::move(model));
  ApfValidation v;
  v.success = report.success.mean;
  v.collision = report.collision.mean;
  v.failure = report.failure.mean;
  v.episode_length = report.episode_length.mean;
  v.wall_time_s = report.wall_time_s;
  return v;
}

std::vector<ApfParams<double>> apf_fit_starts(const ApfFitOptions& o,
                                              const std::vector<ApfRolloutEpisode>& episodes) {
  ThreadPool pool(o.threads);
  const ApfParams<double> hand = apf_hand_picked_params<double>();
  Rng rng = Rng::stream(o.seed, 0x41504653ull);  // "APFS"
  // Candidates: the hand-picked values, then log-uniform draws within start_spread of them
  // (clipped), or in the whole admissible box when start_spread is 0.
  std::vector<std::pair<double, ApfParams<double>>> candidates;
  const int count = o.screen > 0 ? o.screen : o.starts;
  for (int c = 0; c < count; ++c) {
    ApfParams<double> p = hand;
    if (c == 0) {
      candidates.push_back(
          {o.screen > 0 ? apf_rollout_stats(episodes, o.cost, p, &pool).cost : 0.0, p});
      continue;
    }
    for (int i = 0; i < kApfNumParams; ++i) {
      const ApfParamInfo& info = kApfParamInfo[i];
      double lo = std::log(info.lower), hi = std::log(info.upper);
      if (o.start_spread > 0) {
        lo = std::log(clip_to_range(info.hand_picked / o.start_spread, i));
        hi = std::log(clip_to_range(info.hand_picked * o.start_spread, i));
      }
      apf_param(p, i) = clip_to_range(std::exp(rng.uniform(lo, hi)), i);
    }
    candidates.push_back(
        {o.screen > 0 ? apf_rollout_stats(episodes, o.cost, p, &pool).cost : 0.0, p});
  }
  // Lowest rollout cost first (stable: ties keep the draw order); without screening, draw order.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<ApfParams<double>> starts;
  for (const ApfParams<double>& warm : o.warm_starts) {
    if (static_cast<int>(starts.size()) == o.starts) break;
    starts.push_back(clipped_to_ranges(warm));
  }
  for (int k = 0;
       static_cast<int>(starts.size()) < o.starts && k < static_cast<int>(candidates.size()); ++k)
    starts.push_back(candidates[k].second);
  return starts;
}

ApfFitSummary fit_apf(const ApfFitOptions& o, std::shared_ptr<const SimModel> model) {
  if (o.train_seeds < 1 || o.train_episodes < 1 || o.horizon < 1 || o.starts < 1 ||
      o.validation_seeds < 1 || o.validation_episodes < 1 || o.threads < 1)
    throw std::invalid_argument(
        "fit_apf: seeds, episodes, horizon, starts and threads must be >= 1");
  if (!(o.start_spread >= 1.0 || o.start_spread == 0.0))
    throw std::invalid_argument(
        "fit_apf: start_spread must be >= 1, or 0 for the whole admissible box");
  if (o.screen < 0) throw std::invalid_argument("fit_apf: screen must be >= 0");
  const auto t0 = Clock::now();
  const double cpu0 = process_cpu_seconds();
  ApfFitSummary summary;
  const std::vector<ApfRolloutEpisode> episodes = apf_training_episodes(o);
  summary.fit_time_s += seconds_since(t0);

  const std::vector<ApfParams<double>> initial = apf_fit_starts(o, episodes);
  ThreadPool pool(o.threads);
  ApfSolveOptions solve_options = o.solve;
  solve_options.threads = o.threads;
  summary.screen_time_s = seconds_since(t0) - summary.fit_time_s;
  summary.fit_time_s = seconds_since(t0);
  for (size_t k = 0; k < initial.size(); ++k) {
    ApfFitStart start;
    start.initial = initial[k];
    const auto t_fit = Clock::now();
    start.rollout_before = apf_rollout_stats(episodes, o.cost, start.initial, &pool);
    start.solve = solve_apf_rollouts(episodes, o.cost, start.initial, solve_options);
    start.rollout_after = apf_rollout_stats(episodes, o.cost, start.solve.params, &pool);
    summary.fit_time_s += seconds_since(t_fit);
    const auto t_val = Clock::now();
    start.validation = validate_apf(start.solve.params, o.dataset, o.validation_seed_base,
                                    o.validation_seeds, o.validation_episodes, o.threads, model);
    summary.validation_time_s += seconds_since(t_val);
    summary.starts.push_back(start);
    if (o.progress) {
      std::fprintf(stderr,
                   "fit-apf %s start %d/%d: cost %.4g -> %.4g (%d it, %.1f s), rollouts %d -> "
                   "%d/%d success; "
                   "validation %.1f%% success %.1f%% collision (%.1f s)\n  %s\n  %s\n",
                   dataset_name(o.dataset), static_cast<int>(k) + 1, o.starts,
                   start.solve.initial_cost, start.solve.final_cost, start.solve.iterations,
                   start.solve.time_s, start.rollout_before.success, start.rollout_after.success,
                   static_cast<int>(episodes.size()), start.validation.success,
                   start.validation.collision, start.validation.wall_time_s,
                   apf_params_to_string(start.solve.params).c_str(),
                   start.solve.termination.c_str());
    }
  }
  // Best validation success; ties: fewer collisions, then lower fit cost.
  for (int k = 0; k < static_cast<int>(summary.starts.size()); ++k) {
    const ApfFitStart& s = summary.starts[k];
    if (summary.best < 0) {
      summary.best = k;
      continue;
    }
    const ApfFitStart& b = summary.starts[summary.best];
    if (s.validation.success > b.validation.success ||
        (s.validation.success == b.validation.success &&
         (s.validation.collision < b.validation.collision ||
          (s.validation.collision == b.validation.collision &&
           s.solve.final_cost < b.solve.final_cost))))
      summary.best = k;
  }
  summary.params = summary.starts[summary.best].solve.params;
  summary.wall_time_s = seconds_since(t0);
  summary.cpu_time_s = process_cpu_seconds() - cpu0;
  return summary;
}

std::string ApfFitSummary::report() const {
  std::string s;
  char line[512];
  for (size_t k = 0; k < starts.size(); ++k) {
    const ApfFitStart& st = starts[k];
    std::snprintf(line, sizeof line,
                  "%s start %zu: cost %.4g -> %.4g in %d iterations (%.1f s), validation %.1f%% / "
                  "%.1f%% / %.1f%%\n",
                  static_cast<int>(k) == best ? "*" : " ", k, st.solve.initial_cost,
                  st.solve.final_cost, st.solve.iterations, st.solve.time_s, st.validation.success,
                  st.validation.collision, st.validation.failure);
    s += line;
  }
  std::snprintf(line, sizeof line,
                "chosen start %d: %s\nwall %.1f s (fits %.1f s, validations %.1f s), cpu %.1f s\n",
                best, apf_params_to_string(params).c_str(), wall_time_s, fit_time_s,
                validation_time_s, cpu_time_s);
  s += line;
  return s;
}

nlohmann::json apf_fit_to_json(const ApfFitOptions& o, const ApfFitSummary& summary) {
  nlohmann::json j;
  j["format"] = "evade-apf-params";
  j["version"] = 1;
  j["tuner"] = "ceres";
  j["dataset"] = dataset_name(o.dataset);
  j["benchmark_version"] = spec::kBenchmarkVersion;
  j["params"] = apf_params_to_json(summary.params);
  j["seeds"] = nlohmann::json::array();
  for (int s = 0; s < o.train_seeds; ++s)
    j["seeds"].push_back(o.train_seed_base + static_cast<uint64_t>(s));
  j["train_episodes_per_seed"] = o.train_episodes;
  const ApfValidation& v = summary.starts[summary.best].validation;
  nlohmann::json vseeds = nlohmann::json::array();
  for (int s = 0; s < o.validation_seeds; ++s)
    vseeds.push_back(o.validation_seed_base + static_cast<uint64_t>(s));
  j["validation"] = {{"seeds", vseeds},      {"episodes_per_seed", o.validation_episodes},
                     {"success", v.success}, {"collision", v.collision},
                     {"failure", v.failure}, {"episode_length", v.episode_length}};
  j["budget"] = o.starts;
  j["fit"] = {{"seed", o.seed},
              {"horizon", o.horizon},
              {"start_spread", o.start_spread},
              {"warm_starts", o.warm_start_names},
              {"screen", o.screen},
              {"screen_time_s", summary.screen_time_s},
              {"max_iterations", o.solve.max_iterations},
              {"cost",
               {{"w_goal", o.cost.w_goal},
                {"goal_scale", o.cost.goal_scale},
                {"w_contact", o.cost.w_contact},
                {"margin", o.cost.margin},
                {"contact_sat", o.cost.contact_sat},
                {"softmin_width", o.cost.softmin_width},
                {"smoothing", o.cost.smoothing}}}};
  j["starts"] = nlohmann::json::array();
  for (size_t k = 0; k < summary.starts.size(); ++k) {
    const ApfFitStart& st = summary.starts[k];
    j["starts"].push_back({{"initial", apf_params_to_json(st.initial)},
                           {"fitted", apf_params_to_json(st.solve.params)},
                           {"initial_cost", st.solve.initial_cost},
                           {"final_cost", st.solve.final_cost},
                           {"iterations", st.solve.iterations},
                           {"termination", st.solve.termination},
                           {"fit_time_s", st.solve.time_s},
                           {"rollout_success_before", st.rollout_before.success},
                           {"rollout_success_after", st.rollout_after.success},
                           {"rollout_collision_after", st.rollout_after.collision},
                           {"validation_success", st.validation.success},
                           {"validation_collision", st.validation.collision},
                           {"validation_failure", st.validation.failure},
                           {"validation_time_s", st.validation.wall_time_s}});
  }
  j["chosen_start"] = summary.best;
  j["wall_time_s"] = summary.wall_time_s;
  j["cpu_time_s"] = summary.cpu_time_s;
  j["fit_time_s"] = summary.fit_time_s;
  j["validation_time_s"] = summary.validation_time_s;
  return j;
}

}  // namespace evade
