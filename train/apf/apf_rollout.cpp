#include "apf/apf_rollout.hpp"

#include "evade/runtime/observation.hpp"

namespace evade {

ApfRolloutEpisode make_rollout_episode(const EpisodeSpec& episode, int horizon, bool noise) {
  ApfRolloutEpisode ep;
  for (int j = 0; j < ur5e::kNumJoints; ++j) ep.q0[j] = episode.q0[j];
  for (int a = 0; a < 3; ++a) {
    ep.target[a] = episode.target[a];
    ep.ee_start[a] = episode.ee_start[a];
  }
  ep.radius = episode.obstacle_radius;
  ep.horizon = horizon;
  // The same streams, drawn in the same order, as ReachEnv::reset / step_action / observe.
  Perturbation perturbation = episode_perturbation(episode);
  Rng obstacle_rng = noise_rng(episode, NoiseStream::kObstacleObservation);
  Rng joint_rng = noise_rng(episode, NoiseStream::kJointObservation);
  Rng action_rng = noise_rng(episode, NoiseStream::kAction);
  const double q_std = noise ? spec::kJointObsNoise : 0.0;
  const double c_std = noise ? spec::kObstacleObsNoise : 0.0;
  const double a_std = noise ? spec::kActionNoise : 0.0;
  ObsState state;
  obs_state_reset(&state);
  for (int t = 0; t <= horizon; ++t) {
    std::array<double, 3> centre;
    episode.motion.nominal_position(t * spec::kControlDt, centre.data());
    for (int a = 0; a < 3; ++a) centre[a] += perturbation.offset()[a];
    ep.obstacle.push_back(centre);
    if (t == horizon) break;
    // observe(): joint noise first, then the obstacle centre.
    std::array<double, ur5e::kNumJoints> jn;
    for (int j = 0; j < ur5e::kNumJoints; ++j) jn[j] = q_std * joint_rng.normal();
    ep.joint_noise.push_back(jn);
    std::array<float, 3> obs;
    for (int a = 0; a < 3; ++a)
      obs[a] = static_cast<float>(centre[a] + c_std * obstacle_rng.normal());
    ep.observed_centre.push_back(obs);
    std::array<float, 3> vel;
    obs_update_velocity(&state, obs.data(), vel.data());
    ep.observed_velocity.push_back(vel);
    // step_action(): action noise in policy units, scaled to rad/s.
    std::array<double, ur5e::kNumJoints> an;
    for (int j = 0; j < ur5e::kNumJoints; ++j)
      an[j] = a_std * action_rng.normal() * spec::kActionScale;
    ep.action_noise.push_back(an);
    perturbation.step();
  }
  return ep;
}

}  // namespace evade
