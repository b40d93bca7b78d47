#include "controllers/oracle_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "evade/model_file/policy_model.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/policy_eval.hpp"
#include "evade/runtime/robot_geometry.hpp"
#include "evade/runtime/safety_filter.hpp"

namespace evade {

namespace {

constexpr int kJ = ur5e::kNumJoints;
constexpr double kMaxDelta = spec::kMaxJointAccel * spec::kPhysicsDt;  // servo ramp per substep

// Score tiers (higher is better): every plan that keeps the margins beats every plan that does
// not, which beats every plan leaving the box, which beats every plan with a contact.
constexpr double kSuccessTier = 2e5;
constexpr double kSafeTier = 1e5;
constexpr double kViolationScale = 1e5;  // margin violations: -kViolationScale * depth/margin
constexpr double kBoundaryScore = -5e5;
constexpr double kContactTier = -1e6;
// Among safe plans: per metre of distance left at the horizon, per step to success, and a small
// bonus per metre of clearance (capped), so a plan does not graze the margin without need.
constexpr double kDistanceWeight = 1e4;
constexpr double kSuccessStepWeight = 100.0;
constexpr double kClearanceWeight = 1e3;
constexpr double kClearanceCap = 0.05;
// Success in the model needs the flange this much inside the benchmark's radius (noise).
constexpr double kSuccessSlack = 0.002;

double clampv(double v) {
  return std::clamp(v, -spec::kMaxJointSpeed, spec::kMaxJointSpeed);
}

Vec3<double> vec(const double* p) {
  return {p[0], p[1], p[2]};
}

}  // namespace

OracleController::OracleController(std::shared_ptr<const PreparedPolicy> guide,
                                   OracleOptions options)
    : guide_(std::move(guide)),
      options_(options),
      forecast_(options.forecast_window, spec::kControlDt),
      obs_(static_cast<size_t>(guide_->view().obs_dim), 0.0f),
      scratch_(static_cast<size_t>(guide_->scratch_floats()), 0.0f) {
  reset();
}

void OracleController::reset() {
  have_episode_ = false;
  k_ = 0;
  best_.clear();
  cycles_ = searches_ = rollouts_ = 0;
  last_score_ = 0.0;
}

void OracleController::begin_episode(const EpisodeSpec& episode) {
  episode_ = episode;
  have_episode_ = true;
  k_ = 0;
  best_.clear();
  rng_ = Rng::stream(episode.noise_seed, kOracleStream);
  // The true obstacle, exactly as ReachEnv::place_obstacle computes it: the perturbation is a
  // private copy stepped at the control period; between steps its offset is interpolated.
  const int steps = spec::kMaxSteps + options_.horizon + 2;
  Perturbation perturbation = episode_perturbation(episode);
  std::vector<double> off(3 * static_cast<size_t>(steps + 1));
  for (int k = 0; k <= steps; ++k) {
    for (int a = 0; a < 3; ++a) off[3 * k + a] = perturbation.offset()[a];
    perturbation.step();
  }
  centres_.assign(3 * static_cast<size_t>(steps + 1), 0.0);
  substeps_.assign(3 * static_cast<size_t>(steps) * spec::kSubsteps, 0.0);
  for (int k = 0; k <= steps; ++k) {
    double* c = &centres_[3 * k];
    episode.motion.nominal_position(k * spec::kControlDt, c);
    for (int a = 0; a < 3; ++a) c[a] += off[3 * k + a];
  }
  for (int k = 0; k < steps; ++k) {
    for (int s = 1; s <= spec::kSubsteps; ++s) {
      double* c = &substeps_[3 * (spec::kSubsteps * k + s - 1)];
      if (s == spec::kSubsteps) {  // the next control step itself (ReachEnv computes it so)
        for (int a = 0; a < 3; ++a) c[a] = centres_[3 * (k + 1) + a];
        continue;
      }
      const double w = static_cast<double>(s) / spec::kSubsteps;
      episode.motion.nominal_position(k * spec::kControlDt + s * spec::kPhysicsDt, c);
      for (int a = 0; a < 3; ++a)
        c[a] += off[3 * k + a] + w * (off[3 * (k + 1) + a] - off[3 * k + a]);
    }
  }
  for (int j = 0; j < kJ; ++j) {
    est_.q[j] = episode.q0[j];  // the start pose is part of the episode
    est_.servo[j] = 0.0;
  }
  obs_state_reset(&est_.obs);
  forecast_.reset();
  obs_state_reset(&turn_obs_);
}

void OracleController::forecast_centres(const RawInputs& in) {
  const double measured[3] = {in.obstacle_centre[0], in.obstacle_centre[1], in.obstacle_centre[2]};
  const int last = std::min(k_ + options_.horizon + 1, static_cast<int>(centres_.size() / 3) - 1);
  const int n = spec::kSubsteps * (last - k_);  // substeps to forecast
  if (options_.turn_forecast) {
    // The safety filter's own predictor (runtime/safety_filter.hpp, step 4) at every substep.
    SafetyFilterConfig cfg;
    cfg.horizon_step = static_cast<float>(spec::kPhysicsDt);
    float slope[3], pos[3], vel[3], acc[3];
    obs_update_velocity(&turn_obs_, in.obstacle_centre, slope);
    safety_filter_detail::fit_obstacle(turn_obs_, in.obstacle_centre, slope, cfg, pos, vel, acc);
    turn_.resize(static_cast<size_t>(std::max(n, 1)));
    safety_filter_detail::predict_obstacle(pos, vel, acc, cfg, n, turn_.data());
  } else {
    forecast_.add(measured);
  }
  // Forecast centre m substeps (2 ms each) after now.
  auto predict = [&](int m, double* out) {
    if (options_.turn_forecast) {
      const Vec3<float>& c = turn_[static_cast<size_t>(m - 1)];
      out[0] = c.x;
      out[1] = c.y;
      out[2] = c.z;
    } else {
      forecast_.predict(m * spec::kPhysicsDt, out);
    }
  };
  // Now: what the policy observes (a non-finite measurement: the forecast of the last good ones).
  if (std::isfinite(measured[0]) && std::isfinite(measured[1]) && std::isfinite(measured[2]))
    for (int a = 0; a < 3; ++a) centres_[3 * k_ + a] = measured[a];
  else if (!options_.turn_forecast && forecast_.samples() > 0)
    forecast_.predict(0.0, &centres_[3 * k_]);
  for (int k = k_ + 1; k <= last; ++k) predict(spec::kSubsteps * (k - k_), &centres_[3 * k]);
  for (int k = k_; k < last; ++k) {
    for (int s = 1; s <= spec::kSubsteps; ++s) {
      double* c = &substeps_[3 * (spec::kSubsteps * k + s - 1)];
      if (s == spec::kSubsteps) {
        for (int a = 0; a < 3; ++a) c[a] = centres_[3 * (k + 1) + a];
        continue;
      }
      predict(spec::kSubsteps * (k - k_) + s, c);
    }
  }
}

void OracleController::guide_command(ModelState* s, int k, Command* u) {
  if (options_.hold_guide && k > k_) {  // guide=hold: the policy's command now, held
    *u = held_;
    return;
  }
  RawInputs in{};
  for (int j = 0; j < kJ; ++j) in.q[j] = static_cast<float>(s->q[j]);
  for (int a = 0; a < 3; ++a) {
    in.target[a] = static_cast<float>(episode_.target[a]);
    in.obstacle_centre[a] = static_cast<float>(centre(k)[a]);
  }
  in.obstacle_radius = static_cast<float>(episode_.obstacle_radius);
  const PolicyView& v = guide_->view();
  build_observation(v.layout, in, &s->obs, obs_.data(), &fk_);
  float action[kActionDim];
  policy_eval(v, obs_.data(), action, scratch_.data());
  obs_state_record_action(&s->obs, action);
  for (int j = 0; j < kJ; ++j) (*u)[j] = clampv(static_cast<double>(action[j] * v.action_scale));
  if (k == k_) held_ = *u;
}

void OracleController::retreat_command(const double q[kJ], int k, Command* u) const {
  Frame<double> frame[ur5e::kNumLinks];
  link_frames(q, frame);
  Segment<double> seg[ur5e::kNumCapsules];
  capsule_segments(frame, seg);
  const Vec3<double> c = vec(centre(k));
  int capsule = 0;
  obstacle_clearance(seg, c, episode_.obstacle_radius, &capsule);
  const Vec3<double> p = point_segment_closest(c, seg[capsule].a, seg[capsule].b);
  Vec3<double> n = p - c;
  const double len = std::sqrt(norm_squared(n));
  if (len > 0.0) n = (1.0 / len) * n;
  double J[3][kJ];
  point_jacobian(frame, ur5e::kCapsules[capsule].link, p, J);
  double g[kJ], gmax = 0.0;
  for (int j = 0; j < kJ; ++j) {
    g[j] = J[0][j] * n.x + J[1][j] * n.y + J[2][j] * n.z;  // d clearance / d q_j
    gmax = std::max(gmax, std::abs(g[j]));
  }
  for (int j = 0; j < kJ; ++j) (*u)[j] = gmax > 1e-9 ? g[j] * spec::kMaxJointSpeed / gmax : 0.0;
}

double OracleController::rollout(const Candidate& c, std::vector<Command>* cmds) {
  ++rollouts_;
  const int H = options_.horizon;
  cmds->assign(static_cast<size_t>(H), Command{});
  ModelState s = est_;
  const bool rich = guide_->view().layout != ObsLayout::kPaper;
  const double r = episode_.obstacle_radius;
  double violation = 0.0;  // worst (margin - clearance) / margin over the plan, >= 0
  double min_clear = 1e9;
  for (int t = 0; t < H; ++t) {
    const int k = k_ + t;
    Command u{};
    if (t >= c.steps || c.kind == Prefix::kNone) {
      guide_command(&s, k, &u);
    } else {
      switch (c.kind) {
        case Prefix::kSequence:
          u = c.seq[t];
          break;
        case Prefix::kBrake:
          break;
        case Prefix::kRetreat:
          retreat_command(s.q, k, &u);
          break;
        case Prefix::kEscape:
          u = c.direction;
          break;
        case Prefix::kNone:
          break;
      }
      // The guide observes every cycle: keep its history as the real controller's would be.
      if (rich) {
        const float cf[3] = {static_cast<float>(centre(k)[0]), static_cast<float>(centre(k)[1]),
                             static_cast<float>(centre(k)[2])};
        float vel[3];
        obs_update_velocity(&s.obs, cf, vel);
      }
      float action[kActionDim];
      for (int j = 0; j < kJ; ++j) {
        u[j] = clampv(u[j]);
        action[j] = static_cast<float>(u[j] / spec::kActionScale);
      }
      obs_state_record_action(&s.obs, action);
    }
    (*cmds)[t] = u;
    for (int sub = 1; sub <= spec::kSubsteps; ++sub) {
      for (int j = 0; j < kJ; ++j) {
        s.servo[j] += std::clamp(u[j] - s.servo[j], -kMaxDelta, kMaxDelta);
        s.q[j] += s.servo[j] * spec::kPhysicsDt;
      }
      if (!options_.check_substeps && sub < spec::kSubsteps) continue;  // control steps only
      FkResult<double> fk;
      if (sub == spec::kSubsteps)
        forward_kinematics(s.q, &fk);
      else
        link_frames(s.q, fk.frame);
      Segment<double> seg[ur5e::kNumCapsules];
      capsule_segments(fk.frame, seg);
      const double clear = obstacle_clearance(seg, vec(substep_centre(k, sub)), r);
      const double self = std::min(self_clearance(seg), floor_clearance(seg));
      if (clear <= 0.0 || self <= 0.0) return kContactTier + 1e3 * (t + sub / 5.0);
      min_clear = std::min(min_clear, clear);
      // The margin grows with the look-ahead by margin_growth (a forecast's error grows with it).
      const double margin = options_.margin + options_.margin_growth *
                                                  (t * spec::kControlDt + sub * spec::kPhysicsDt);
      violation = std::max(violation, (margin - clear) / margin);
      violation = std::max(violation, (options_.self_margin - self) / options_.self_margin);
      if (sub < spec::kSubsteps) continue;
      const Vec3<double> ee = fk.frame[ur5e::kNumJoints].p;
      const double d = std::sqrt(norm_squared(ee - vec(episode_.target)));
      for (const Vec3<double>& p : fk.points) {
        const double v[3] = {p.x, p.y, p.z};
        for (int a = 0; a < 3; ++a)
          if (v[a] < spec::kBoundaryLo[a] || v[a] > spec::kBoundaryHi[a]) return kBoundaryScore;
      }
      const double bonus = kClearanceWeight * std::min(min_clear, kClearanceCap);
      if (violation > 0.0 && (d <= spec::kSuccessDistance - kSuccessSlack || t == H - 1))
        return -kViolationScale * violation;
      if (d <= spec::kSuccessDistance - kSuccessSlack)
        return kSuccessTier - kSuccessStepWeight * t + bonus;
      if (t == H - 1) return kSafeTier - kDistanceWeight * d + bonus;
    }
  }
  return kContactTier;  // H == 0: never reached
}

void OracleController::step(const RawInputs& in, double qdot_cmd[kJ]) {
  if (!have_episode_)
    throw std::logic_error("OracleController::step: begin_episode() was not called");
  ++cycles_;
  // Joint state: the model's prediction pulled toward the measurement (the action noise makes
  // the prediction drift, the measurement is noisy; the fixed gain weighs the two).
  if (k_ > 0) {
    for (int j = 0; j < kJ; ++j) {
      const double m = static_cast<double>(in.q[j]);
      if (std::isfinite(m)) est_.q[j] += options_.filter_gain * (m - est_.q[j]);
    }
  }
  if (options_.observed_obstacle) forecast_centres(in);
  const int H = options_.horizon;
  std::vector<Command> cmds, best_cmds;
  Candidate guide;
  double best = rollout(guide, &best_cmds);
  if (options_.search == OracleSearch::kAlways ||
      (options_.search == OracleSearch::kDanger && best <= 0.0)) {
    ++searches_;
    auto consider = [&](const Candidate& c) {
      const double score = rollout(c, &cmds);
      if (score > best) {
        best = score;
        best_cmds.swap(cmds);
      }
    };
    if (static_cast<int>(best_.size()) == H) {  // the previous plan, one step on
      Candidate shifted;
      shifted.kind = Prefix::kSequence;
      shifted.seq.assign(best_.begin() + 1, best_.end());
      shifted.steps = H - 1;
      consider(shifted);
    }
    for (int k : {2, 5, 10, 20, H}) {
      Candidate brake;
      brake.kind = Prefix::kBrake;
      brake.steps = std::min(k, H);
      consider(brake);
    }
    for (int k : {3, 6, 12, 24}) {
      Candidate retreat;
      retreat.kind = Prefix::kRetreat;
      retreat.steps = std::min(k, H);
      consider(retreat);
    }
    for (int i = 0; i < 8; ++i) {
      Candidate escape;
      escape.kind = Prefix::kEscape;
      double m = 0.0;
      for (int j = 0; j < kJ; ++j) {
        escape.direction[j] = rng_.uniform(-1.0, 1.0);
        m = std::max(m, std::abs(escape.direction[j]));
      }
      for (int j = 0; j < kJ; ++j) escape.direction[j] *= spec::kMaxJointSpeed / m;
      escape.steps = 3 + static_cast<int>(rng_.below(static_cast<uint64_t>(std::max(1, H / 2))));
      consider(escape);
    }
    // Random search around the best plan so far (open loop over the whole horizon).
    const double sigmas[3] = {0.3, 1.0, 2.0};
    for (int round = 0; round < options_.rounds; ++round) {
      const std::vector<Command> centre_plan = best_cmds;
      const double shrink = std::pow(0.5, round);
      for (int i = 0; i < options_.candidates; ++i) {
        Candidate p;
        p.kind = Prefix::kSequence;
        p.seq = centre_plan;
        p.steps = H;
        const double sigma = sigmas[i % 3] * shrink;
        const int len = 1 + static_cast<int>(rng_.below(static_cast<uint64_t>(H)));
        double offset[kJ];
        for (int j = 0; j < kJ; ++j) offset[j] = sigma * rng_.normal();
        for (int t = 0; t < len; ++t)
          for (int j = 0; j < kJ; ++j)
            p.seq[t][j] = clampv(p.seq[t][j] + offset[j] + 0.3 * sigma * rng_.normal());
        consider(p);
      }
    }
  }
  last_score_ = best;
  best_ = best_cmds;
  const Command& u = best_cmds[0];
  for (int j = 0; j < kJ; ++j) qdot_cmd[j] = u[j];
  // Advance the estimate by the command sent (the robot's own noise is unknown).
  const bool rich = guide_->view().layout != ObsLayout::kPaper;
  if (rich) {
    const float cf[3] = {static_cast<float>(centre(k_)[0]), static_cast<float>(centre(k_)[1]),
                         static_cast<float>(centre(k_)[2])};
    float vel[3];
    obs_update_velocity(&est_.obs, cf, vel);
  }
  float action[kActionDim];
  for (int j = 0; j < kJ; ++j) action[j] = static_cast<float>(u[j] / spec::kActionScale);
  obs_state_record_action(&est_.obs, action);
  for (int sub = 0; sub < spec::kSubsteps; ++sub) {
    for (int j = 0; j < kJ; ++j) {
      est_.servo[j] += std::clamp(u[j] - est_.servo[j], -kMaxDelta, kMaxDelta);
      est_.q[j] += est_.servo[j] * spec::kPhysicsDt;
    }
  }
  ++k_;
}

namespace {

int parse_int_value(const std::string& key, const std::string& value, int lo, int hi) {
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || value.empty() || v < lo || v > hi)
    throw std::invalid_argument("controller 'oracle': " + key + "='" + value +
                                "' is not an integer in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  return v;
}

// The index of `value` among `choices`; throws naming them ("search='x' is not never, danger or
// always").
int parse_choice_value(const std::string& key, const std::string& value,
                       const std::vector<std::string>& choices) {
  for (size_t i = 0; i < choices.size(); ++i)
    if (value == choices[i]) return static_cast<int>(i);
  std::string list;
  for (size_t i = 0; i < choices.size(); ++i)
    list += (i == 0 ? "" : (i + 1 == choices.size() ? " or " : ", ")) + choices[i];
  throw std::invalid_argument("controller 'oracle': " + key + "='" + value + "' is not " + list);
}

double parse_double_value(const std::string& key, const std::string& value, double lo, double hi) {
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || value.empty() || !(v >= lo && v <= hi))
    throw std::invalid_argument("controller 'oracle': " + key + "='" + value +
                                "' is not a number in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  return v;
}

}  // namespace

bool make_oracle_factory(const std::string& spec, ControllerFactory* out) {
  if (spec != "oracle" && spec.rfind("oracle:", 0) != 0) return false;
  std::string model = "models/policy.safetensors";
  OracleOptions options;
  const std::string arg = spec.size() > 7 ? spec.substr(7) : "";
  if (spec.size() > 6 && arg.empty())
    throw std::invalid_argument("controller 'oracle': empty argument after 'oracle:'");
  size_t pos = 0;
  bool first = true;
  while (!arg.empty() && pos <= arg.size()) {
    const size_t comma = arg.find(',', pos);
    const std::string part =
        arg.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    pos = comma == std::string::npos ? arg.size() + 1 : comma + 1;
    const size_t eq = part.find('=');
    if (eq == std::string::npos) {
      if (!first || part.empty())
        throw std::invalid_argument("controller 'oracle': '" + part +
                                    "' is not KEY=VALUE (the model file comes first)");
      model = part;
      first = false;
      continue;
    }
    first = false;
    const std::string key = part.substr(0, eq), value = part.substr(eq + 1);
    if (key == "horizon") {
      options.horizon = parse_int_value(key, value, 1, 300);
    } else if (key == "margin") {
      options.margin = parse_double_value(key, value, 1e-4, 0.1);
    } else if (key == "candidates") {
      options.candidates = parse_int_value(key, value, 0, 10000);
    } else if (key == "rounds") {
      options.rounds = parse_int_value(key, value, 0, 100);
    } else if (key == "search") {
      const int i = parse_choice_value(key, value, {"never", "danger", "always"});
      options.search =
          i == 0 ? OracleSearch::kNever : (i == 1 ? OracleSearch::kDanger : OracleSearch::kAlways);
    } else if (key == "obstacle") {
      options.observed_obstacle = parse_choice_value(key, value, {"truth", "observed"}) == 1;
    } else if (key == "substeps") {
      options.check_substeps = parse_choice_value(key, value, {"off", "on"}) == 1;
    } else if (key == "forecast") {
      options.turn_forecast = parse_choice_value(key, value, {"harmonic", "turn"}) == 1;
    } else if (key == "guide") {
      options.hold_guide = parse_choice_value(key, value, {"policy", "hold"}) == 1;
    } else if (key == "margin_growth") {
      options.margin_growth = parse_double_value(key, value, 0.0, 10.0);
    } else if (key == "forecast_window") {
      options.forecast_window = parse_int_value(key, value, 12, 200);
    } else {
      throw std::invalid_argument(
          "controller 'oracle': unknown key '" + key +
          "' (known: horizon, margin, margin_growth, candidates, rounds, search, obstacle, guide, "
          "substeps, forecast, "
          "forecast_window)");
    }
  }
  std::shared_ptr<const PreparedPolicy> guide;
  try {
    guide = std::make_shared<const PreparedPolicy>(read_policy_model(model));
  } catch (const std::exception& e) {
    throw std::invalid_argument("controller 'oracle': cannot use guide model file: " +
                                std::string(e.what()));
  }
  *out = [guide, options] { return std::make_unique<OracleController>(guide, options); };
  return true;
}

}  // namespace evade
