// OracleController: a privileged planner, the yardstick behind `evade eval --controller oracle`
// (issue 14, item 2; docs/oracle.md). Not a product controller: it knows the episode's TRUE future
// obstacle centre (nominal path + the perturbation's realisation, stepped in sync with ReachEnv
// and interpolated between control steps as ReachEnv::place_obstacle does) and plans joint
// velocity commands under the benchmark's limits, re-planning every 10 ms.
//
// Model: per 2 ms substep the servo command ramps toward the (clamped) command by at most
// 40 rad/s^2 * 2 ms and q integrates it (SimState's limiter; the MuJoCo servos track within a
// physics step). Contacts are checked after every substep of the horizon on the analytic capsules
// (obstacle with a safety margin for the unknown action noise, self, floor). The joint state is
// the model's prediction corrected toward the noisy measurement (a fixed-gain filter); the action
// noise itself is not known.
//
// Each cycle: roll out the guide policy closed loop (fed the true obstacle centres, no noise).
// If that plan keeps the margin over the horizon, execute its first command. Otherwise search:
// "brake k steps then policy", "retreat along the clearance gradient k steps then policy",
// "full-speed escape in a random joint direction k steps then policy", the previous best plan
// shifted by one step, and random perturbations of the best (a few refinement rounds); score
// each (contact: worst, earliest; margin violation: graded by clearance; safe: success earliest,
// else closest to the target at the horizon) and execute the first command of the best.
// Randomness comes from Rng::stream(episode.noise_seed, kOracleStream): same results for any
// thread count.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "controllers/controller.hpp"
#include "controllers/obstacle_forecast.hpp"
#include "evade/codegen/prepared_policy.hpp"
#include "sim/rng.hpp"
#include "sim/task_sampler.hpp"

namespace evade {

// When the oracle searches beyond the guide's own plan. kNever is an ablation: the guide on the
// true obstacle with the oracle's state estimate (what planning adds beyond perfect perception).
enum class OracleSearch { kNever, kDanger, kAlways };

struct OracleOptions {
  int horizon = 40;            // planning horizon [control steps] (0.4 s)
  double margin = 0.006;       // [m] obstacle clearance the plan keeps (action + joint noise)
  double margin_growth = 0.0;  // [m/s] added to the margin per second of look-ahead
  double self_margin = 0.002;  // [m] self and floor clearance the plan keeps
  int candidates = 24;         // random perturbations per refinement round
  int rounds = 2;              // refinement rounds of the random search
  OracleSearch search = OracleSearch::kDanger;  // kDanger: when the guide's plan is unsafe
  double filter_gain = 0.27;  // weight of the measured q against the model's prediction
  // false (obstacle=truth): the true future centres. true (obstacle=observed): forecast from the
  // observed centres only (ObstacleForecast over forecast_window samples): not privileged.
  bool observed_obstacle = false;
  int forecast_window = 40;
  // guide=hold: plans continue with the guide's command of this cycle held constant instead of
  // the guide policy's closed-loop rollout (one policy evaluation per plan instead of one per step:
  // what a cheap planning filter could afford).
  bool hold_guide = false;
  // substeps=off: plans are checked for contact at the control steps only (5x fewer kinematics).
  bool check_substeps = true;
  // forecast=turn (obstacle=observed): the safety filter's constant-turn-rate predictor from its
  // 8-sample quadratic fit instead of ObstacleForecast (cheap, runtime code, shorter memory).
  bool turn_forecast = false;
};

// Episodes' oracle random streams: Rng::stream(episode.noise_seed, kOracleStream).
constexpr uint64_t kOracleStream = 0x0AC1Eull;

class OracleController : public Controller {
 public:
  using Command = std::array<double, ur5e::kNumJoints>;

  OracleController(std::shared_ptr<const PreparedPolicy> guide, OracleOptions options);
  void reset() override;
  // Must be called after reset() and before the first step(); step() throws without it.
  void begin_episode(const EpisodeSpec& episode) override;
  void step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) override;

  // Diagnostics of the episode so far: cycles, cycles that searched, plans simulated.
  long long cycles() const { return cycles_; }
  long long searches() const { return searches_; }
  long long rollouts() const { return rollouts_; }
  // Score of the plan executed last (> 0: keeps the margin over the horizon).
  double last_score() const { return last_score_; }

 private:
  // How a candidate plan chooses its commands: a prefix of `prefix` steps, then the guide.
  enum class Prefix { kNone, kSequence, kBrake, kRetreat, kEscape };
  struct Candidate {
    Prefix kind = Prefix::kNone;
    int steps = 0;        // prefix length (kSequence: seq.size())
    Command direction{};  // kEscape: joint velocity command [rad/s]
    std::vector<Command> seq;
  };
  struct ModelState {
    double q[ur5e::kNumJoints];
    double servo[ur5e::kNumJoints];
    ObsState obs;
  };
  // Simulates a candidate over the horizon from the current estimate; fills the commands it
  // executed into *cmds and returns its score.
  double rollout(const Candidate& c, std::vector<Command>* cmds);
  // The guide's command at step k (absolute) for model state s (updates the observation state).
  void guide_command(ModelState* s, int k, Command* u);
  // Joint velocity that increases the obstacle clearance fastest, scaled to full speed.
  void retreat_command(const double q[ur5e::kNumJoints], int k, Command* u) const;
  const double* centre(int k) const { return &centres_[3 * k]; }  // true centre at step k
  // True centre after substep s (1..5) of control step k.
  const double* substep_centre(int k, int s) const { return &substeps_[3 * (5 * k + s - 1)]; }

  std::shared_ptr<const PreparedPolicy> guide_;
  OracleOptions options_;
  bool have_episode_ = false;
  EpisodeSpec episode_;
  std::vector<double> centres_, substeps_;
  // obstacle=observed: centres_ and substeps_ from step k_ on are this forecast's, every cycle.
  void forecast_centres(const RawInputs& in);
  ObstacleForecast forecast_;
  ObsState turn_obs_{};            // forecast=turn: the observed centres' history
  std::vector<Vec3<float>> turn_;  // forecast=turn: its centres at every substep ahead
  Rng rng_{0};
  int k_ = 0;  // control steps taken
  ModelState est_{};
  std::vector<Command> best_;  // commands of the last executed plan, from step k_ - 1
  Command held_{};             // guide=hold: the guide's command at step k_
  std::vector<float> obs_, scratch_;
  FkResult<float> fk_{};
  long long cycles_ = 0, searches_ = 0, rollouts_ = 0;
  double last_score_ = 0.0;
};

// "oracle[:MODEL.safetensors][,key=value...]" (keys: horizon, margin, margin_growth, candidates,
// rounds, search=never|danger|always, obstacle=truth|observed, forecast_window,
// forecast=harmonic|turn, guide=policy|hold, substeps=on|off). Returns false if spec is not an
// oracle spec; throws std::invalid_argument naming the argument on a malformed one.
bool make_oracle_factory(const std::string& spec, ControllerFactory* out);

}  // namespace evade
