#include "sim/reach_env.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/robot_geometry.hpp"

namespace evade {

namespace {
// Where a disabled obstacle is parked: far below the floor, outside every influence radius.
constexpr double kParkedObstacle[3] = {0.0, 0.0, -10.0};
}  // namespace

double step_reward(const RewardWeights& w, double d, Outcome outcome, int steps) {
  double reward = w.alpha * std::pow(1.0 - d, 2 * w.n + 1);
  const double remaining = spec::kMaxSteps - steps;
  if (outcome == Outcome::kSuccess) reward += w.beta * remaining + w.gamma;
  if (is_collision(outcome)) reward -= w.delta * remaining;
  if (outcome == Outcome::kBoundary) reward -= w.epsilon * remaining;
  return reward;
}

double max_discounted_return(const RewardWeights& w, double discount) {
  // The per-step term is largest at d = 0 (weights are non-negative). An episode that ends at
  // step K earns sum_{k<K} discount^(k-1) r_running + discount^(K-1) r_end(K); a state later in
  // an episode has fewer steps left and a smaller terminal term, so this bounds every state.
  const Outcome ends[] = {Outcome::kSuccess, Outcome::kCollisionObstacle, Outcome::kBoundary,
                          Outcome::kTimeout};
  double best = -std::numeric_limits<double>::infinity();
  double running = 0.0, weight = 1.0;  // sum of the steps before K, discount^(K-1)
  for (int k = 1; k <= spec::kMaxSteps; ++k) {
    for (Outcome end : ends) best = std::max(best, running + weight * step_reward(w, 0.0, end, k));
    running += weight * step_reward(w, 0.0, Outcome::kRunning, k);
    weight *= discount;
  }
  return best;
}

const char* outcome_name(Outcome outcome) {
  switch (outcome) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kSuccess:
      return "success";
    case Outcome::kCollisionObstacle:
      return "collision-obstacle";
    case Outcome::kCollisionSelf:
      return "collision-self";
    case Outcome::kCollisionFloor:
      return "collision-floor";
    case Outcome::kBoundary:
      return "boundary";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "unknown";
}

const char* contact_kind_name(ContactKind kind) {
  switch (kind) {
    case ContactKind::kObstacle:
      return "obstacle";
    case ContactKind::kSelf:
      return "self";
    case ContactKind::kFloor:
      return "floor";
  }
  return "unknown";
}

namespace {

// The obstacle's true path during control step `step` (the perturbation offset interpolated
// between its values at the step's start and end), or before the episode (the start offset).
class PathOfStep : public ObstaclePerception::PathAt {
 public:
  PathOfStep(const EpisodeSpec& episode, bool obstacle, int step, const double off0[3],
             const double off1[3])
      : episode_(episode), obstacle_(obstacle), step_(step), off0_(off0), off1_(off1) {}
  void centre(double t, double out[3]) const override {
    if (!obstacle_) {
      for (int a = 0; a < 3; ++a) out[a] = kParkedObstacle[a];
      return;
    }
    const double w = std::max(0.0, (t - step_ * spec::kControlDt) / spec::kControlDt);
    episode_.motion.nominal_position(t, out);
    for (int a = 0; a < 3; ++a) out[a] += off0_[a] + w * (off1_[a] - off0_[a]);
  }

 private:
  const EpisodeSpec& episode_;
  bool obstacle_;
  int step_;
  const double* off0_;
  const double* off1_;
};

Vec3<double> vec(const double v[3]) {
  return {v[0], v[1], v[2]};
}

void store(const Vec3<double>& v, double out[3]) {
  out[0] = v.x;
  out[1] = v.y;
  out[2] = v.z;
}

Vec3<double> unit_or_zero(const Vec3<double>& v) {
  const double n = std::sqrt(norm_squared(v));
  return n > 0.0 ? (1.0 / n) * v : Vec3<double>{0.0, 0.0, 0.0};
}

// Velocity of the world point p on capsule k's link for joint velocities qdot.
Vec3<double> link_point_velocity(const FkResult<double>& fk, int capsule, const Vec3<double>& p,
                                 const double qdot[ur5e::kNumJoints]) {
  double J[3][ur5e::kNumJoints];
  point_jacobian(fk.frame, ur5e::kCapsules[capsule].link, p, J);
  double v[3] = {0.0, 0.0, 0.0};
  for (int a = 0; a < 3; ++a)
    for (int j = 0; j < ur5e::kNumJoints; ++j) v[a] += J[a][j] * qdot[j];
  return vec(v);
}

}  // namespace

ReachEnv::ReachEnv(std::shared_ptr<const SimModel> model, EnvOptions options)
    : options_(options), sim_(std::move(model)), perturbation_(Rng(0)) {}

void ReachEnv::reset(const EpisodeSpec& episode) {
  episode_ = episode;
  perturbation_ = episode_perturbation(episode_);
  joint_obs_rng_ = noise_rng(episode_, NoiseStream::kJointObservation);
  action_rng_ = noise_rng(episode_, NoiseStream::kAction);
  sim_.reset(episode_.q0);
  sim_.set_target(episode_.target);
  steps_ = 0;
  outcome_ = Outcome::kRunning;
  return_ = 0.0;
  has_contact_ = false;
  trajectory_.clear();
  place_obstacle(0, 0, perturbation_.offset(), perturbation_.offset());
  FkResult<double> fk;
  true_fk(&fk);
  double clearance = 0.0;
  check_contacts(fk, &clearance);
  has_contact_ = false;  // the sampler starts the obstacle clear; nothing is judged at t = 0
  min_clearance_ = clearance;
  if (options_.record) {
    trajectory_.push_back({0,
                           {ee_[0], ee_[1], ee_[2]},
                           {obstacle_[0], obstacle_[1], obstacle_[2]},
                           {episode_.target[0], episode_.target[1], episode_.target[2]},
                           clearance});
  }
  const PathOfStep before_start(episode_, options_.obstacle, 0, perturbation_.offset(),
                                perturbation_.offset());
  perception_.reset(options_.perception, noise_rng(episode_, NoiseStream::kPerception),
                    noise_rng(episode_, NoiseStream::kObstacleObservation), before_start,
                    options_.observation_noise && options_.obstacle);
  observe();
}

void ReachEnv::place_obstacle(int step, int substep, const double off0[3], const double off1[3]) {
  if (!options_.obstacle) {
    for (int a = 0; a < 3; ++a) {
      obstacle_[a] = kParkedObstacle[a];
      obstacle_velocity_[a] = 0.0;
    }
  } else {
    // The last substep is the next control step itself, computed as version 1 did (same bits).
    const bool at_step = substep == spec::kSubsteps;
    const int s = at_step ? 0 : substep;
    const double t =
        at_step ? (step + 1) * spec::kControlDt : step * spec::kControlDt + s * spec::kPhysicsDt;
    const double w = static_cast<double>(s) / spec::kSubsteps;
    double v[3];
    episode_.motion.nominal_position(t, obstacle_);
    episode_.motion.nominal_velocity(t, v);
    for (int a = 0; a < 3; ++a) {
      obstacle_[a] += at_step ? off1[a] : off0[a] + w * (off1[a] - off0[a]);
      obstacle_velocity_[a] = v[a] + (off1[a] - off0[a]) / spec::kControlDt;
    }
  }
  sim_.set_obstacle(obstacle_, episode_.obstacle_radius);
}

void ReachEnv::observe() {
  double q[ur5e::kNumJoints];
  sim_.joint_positions(q);
  const double q_std = options_.observation_noise ? spec::kJointObsNoise : 0.0;
  for (int j = 0; j < ur5e::kNumJoints; ++j)
    inputs_.q[j] = static_cast<float>(q[j] + q_std * joint_obs_rng_.normal());
  for (int a = 0; a < 3; ++a) inputs_.target[a] = static_cast<float>(episode_.target[a]);
  const double now = steps_ * spec::kControlDt;
  if (is_every_step(perception_.config())) perception_.capture_now(now, obstacle_);
  perception_.observe(now, inputs_.obstacle_centre, &inputs_.obstacle_age, &inputs_.obstacle_new);
  inputs_.obstacle_radius = static_cast<float>(episode_.obstacle_radius);
}

void ReachEnv::true_fk(FkResult<double>* fk) {
  double q[ur5e::kNumJoints];
  sim_.joint_positions(q);
  forward_kinematics(q, fk);
  const Vec3<double> ee = fk->frame[ur5e::kNumJoints].p;
  ee_[0] = ee.x;
  ee_[1] = ee.y;
  ee_[2] = ee.z;
}

Outcome ReachEnv::check_contacts(const FkResult<double>& fk, double* clearance) {
  Segment<double> seg[ur5e::kNumCapsules];
  capsule_segments(fk.frame, seg);
  const Vec3<double> centre = vec(obstacle_);
  int capsule = 0;
  *clearance =
      options_.obstacle ? obstacle_clearance(seg, centre, episode_.obstacle_radius, &capsule) : 1e9;
  Outcome outcome = Outcome::kRunning;
  ContactReport& c = contact_;
  c = {};
  c.other_capsule = -1;
  double qdot[ur5e::kNumJoints];
  sim_.joint_velocities(qdot);
  if (*clearance <= 0.0) {
    outcome = Outcome::kCollisionObstacle;
    c.kind = ContactKind::kObstacle;
    c.capsule = capsule;
    c.depth = *clearance;
    const Vec3<double> cp = point_segment_closest(centre, seg[capsule].a, seg[capsule].b);
    const Vec3<double> p = cp + ur5e::kCapsules[capsule].radius * unit_or_zero(centre - cp);
    const Vec3<double> v = link_point_velocity(fk, capsule, p, qdot);
    c.robot_speed = std::sqrt(norm_squared(v));
    c.relative_speed = std::sqrt(norm_squared(vec(obstacle_velocity_) - v));
    store(p, c.point);
  } else {
    int pair = 0;
    const double self = self_clearance(seg, &pair);
    int low = 0;
    const double floor = self <= 0.0 ? 1e9 : floor_clearance(seg, &low);
    if (self <= 0.0) {
      outcome = Outcome::kCollisionSelf;
      const int i = ur5e::kSelfCollisionPairs[pair][0], j = ur5e::kSelfCollisionPairs[pair][1];
      Vec3<double> ci, cj;
      segment_segment_closest(seg[i].a, seg[i].b, seg[j].a, seg[j].b, &ci, &cj);
      const Vec3<double> p = ci + ur5e::kCapsules[i].radius * unit_or_zero(cj - ci);
      const Vec3<double> vi = link_point_velocity(fk, i, p, qdot);
      const Vec3<double> vj = link_point_velocity(fk, j, p, qdot);
      c.kind = ContactKind::kSelf;
      c.capsule = i;
      c.other_capsule = j;
      c.depth = self;
      c.robot_speed = std::max(std::sqrt(norm_squared(vi)), std::sqrt(norm_squared(vj)));
      c.relative_speed = std::sqrt(norm_squared(vi - vj));
      store(p, c.point);
    } else if (floor <= 0.0) {
      outcome = Outcome::kCollisionFloor;
      const Segment<double>& sl = seg[low];
      const Vec3<double> end = sl.a.z < sl.b.z ? sl.a : sl.b;
      const Vec3<double> p{end.x, end.y, end.z - ur5e::kCapsules[low].radius};
      const Vec3<double> v = link_point_velocity(fk, low, p, qdot);
      c.kind = ContactKind::kFloor;
      c.capsule = low;
      c.depth = floor;
      c.robot_speed = c.relative_speed = std::sqrt(norm_squared(v));
      store(p, c.point);
    }
  }
  has_contact_ = outcome != Outcome::kRunning;
  c.moving = c.robot_speed > spec::kMovingContactSpeed;
  return outcome;
}

Outcome ReachEnv::check_goal_and_boundary(const FkResult<double>& fk) const {
  const Vec3<double> ee = fk.frame[ur5e::kNumJoints].p;
  const Vec3<double> target = vec(episode_.target);
  if (norm_squared(ee - target) <= spec::kSuccessDistance * spec::kSuccessDistance)
    return Outcome::kSuccess;
  for (const Vec3<double>& p : fk.points) {
    const double v[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; ++a)
      if (v[a] < spec::kBoundaryLo[a] || v[a] > spec::kBoundaryHi[a]) return Outcome::kBoundary;
  }
  return Outcome::kRunning;
}

StepResult ReachEnv::step_velocity(const double qdot[ur5e::kNumJoints]) {
  double action[ur5e::kNumJoints];
  for (int j = 0; j < ur5e::kNumJoints; ++j) action[j] = qdot[j] / spec::kActionScale;
  return step_action(action);
}

StepResult ReachEnv::step_action(const double action[ur5e::kNumJoints]) {
  if (outcome_ != Outcome::kRunning)
    throw std::logic_error("ReachEnv::step after the episode ended");
  double qdot[ur5e::kNumJoints];
  const double a_std = options_.action_noise ? spec::kActionNoise : 0.0;
  for (int j = 0; j < ur5e::kNumJoints; ++j)
    qdot[j] = (action[j] + a_std * action_rng_.normal()) * spec::kActionScale;
  double off0[3];
  for (int a = 0; a < 3; ++a) off0[a] = perturbation_.offset()[a];
  perturbation_.step();
  const double* off1 = perturbation_.offset();

  // Benchmark v2, item 1: the contact rules after every physics substep.
  Outcome outcome = Outcome::kRunning;
  double clearance = 0.0;
  FkResult<double> fk;
  for (int s = 1; s <= spec::kSubsteps; ++s) {
    sim_.step_physics(qdot);
    place_obstacle(steps_, s, off0, off1);
    true_fk(&fk);
    outcome = check_contacts(fk, &clearance);
    if (clearance < min_clearance_) min_clearance_ = clearance;
    if (outcome != Outcome::kRunning) {
      contact_.step = steps_ + 1;
      contact_.substep = s;
      contact_.time = steps_ * spec::kControlDt + s * spec::kPhysicsDt;
      break;
    }
  }
  if (!is_every_step(perception_.config())) {
    const PathOfStep path(episode_, options_.obstacle, steps_, off0, off1);
    perception_.capture(steps_ * spec::kControlDt, (steps_ + 1) * spec::kControlDt, path);
  }
  ++steps_;
  if (outcome == Outcome::kRunning) outcome = check_goal_and_boundary(fk);
  if (outcome == Outcome::kRunning && steps_ >= spec::kMaxSteps) outcome = Outcome::kTimeout;

  const double d = std::sqrt((ee_[0] - episode_.target[0]) * (ee_[0] - episode_.target[0]) +
                             (ee_[1] - episode_.target[1]) * (ee_[1] - episode_.target[1]) +
                             (ee_[2] - episode_.target[2]) * (ee_[2] - episode_.target[2]));
  const double reward = step_reward(options_.reward, d, outcome, steps_);
  return_ += reward;
  outcome_ = outcome;

  if (options_.record) {
    StepRecord r{steps_,
                 {ee_[0], ee_[1], ee_[2]},
                 {obstacle_[0], obstacle_[1], obstacle_[2]},
                 {episode_.target[0], episode_.target[1], episode_.target[2]},
                 clearance};
    trajectory_.push_back(r);
  }
  observe();
  return {reward, outcome};
}

void ReachEnv::save(BinaryWriter* w) const {
  w->put(episode_);
  w->put(perturbation_);
  perception_.save(w);
  w->put(joint_obs_rng_);
  w->put(action_rng_);
  w->put(inputs_);
  w->put(obstacle_);
  w->put(ee_);
  w->put(steps_);
  w->put(outcome_);
  w->put(return_);
  w->put(min_clearance_);
  sim_.save(w);
}

void ReachEnv::load(BinaryReader* r) {
  r->get_into(&episode_);
  r->get_into(&perturbation_);
  perception_.load(r);
  r->get_into(&joint_obs_rng_);
  r->get_into(&action_rng_);
  r->get_into(&inputs_);
  r->get_array_fixed(obstacle_, 3);
  r->get_array_fixed(ee_, 3);
  steps_ = r->get<int>();
  outcome_ = r->get<Outcome>();
  return_ = r->get<double>();
  min_clearance_ = r->get<double>();
  has_contact_ = false;  // a checkpoint is taken between episodes' steps, never after a contact
  trajectory_.clear();
  sim_.load(r);
}

}  // namespace evade
