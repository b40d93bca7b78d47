#include "sim/sim_state.hpp"

#include <algorithm>
#include <cmath>

#include "evade/runtime/benchmark_spec.hpp"

namespace evade {

SimState::SimState(std::shared_ptr<const SimModel> model)
    : model_(std::move(model)), data_(mj_makeData(model_->model())) {}

void SimState::reset(const double q[ur5e::kNumJoints]) {
  const mjModel* m = model();
  mjData* d = data_.get();
  mj_resetData(m, d);
  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    d->qpos[model_->joint_qpos(j)] = q[j];
    cmd_[j] = 0.0;
  }
  const double far[3] = {0.0, 0.0, -10.0};
  set_obstacle(far, 0.0);
  mj_forward(m, d);
}

void SimState::set_obstacle(const double pos[3], double /*radius*/) {
  // The sphere's size is cosmetic in MuJoCo (contacts are analytic); the radius lives in the env.
  double* mp = data_->mocap_pos + 3 * model_->obstacle_mocap();
  mp[0] = pos[0];
  mp[1] = pos[1];
  mp[2] = pos[2];
}

void SimState::set_target(const double pos[3]) {
  double* mp = data_->mocap_pos + 3 * model_->target_mocap();
  mp[0] = pos[0];
  mp[1] = pos[1];
  mp[2] = pos[2];
}

void SimState::step_control(const double qdot_target[ur5e::kNumJoints]) {
  for (int s = 0; s < spec::kSubsteps; ++s) step_physics(qdot_target);
}

void SimState::step_physics(const double qdot_target[ur5e::kNumJoints]) {
  const mjModel* m = model();
  mjData* d = data_.get();
  const double max_delta = spec::kMaxJointAccel * spec::kPhysicsDt;
  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    // A non-finite target is ignored (the command held), as a velocity interface that refuses
    // a bad value would; only injected faults (evade eval --faults) send one.
    const double wanted = std::isfinite(qdot_target[j]) ? qdot_target[j] : cmd_[j];
    const double target = std::clamp(wanted, -spec::kMaxJointSpeed, spec::kMaxJointSpeed);
    cmd_[j] += std::clamp(target - cmd_[j], -max_delta, max_delta);
    d->ctrl[j] = cmd_[j];
  }
  mj_step1(m, d);  // positions, velocities, bias forces of the current state
  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    const int dof = model_->joint_dof(j);
    d->qfrc_applied[dof] = d->qfrc_bias[dof];
  }
  mj_step2(m, d);
}

void SimState::joint_positions(double q[ur5e::kNumJoints]) const {
  for (int j = 0; j < ur5e::kNumJoints; ++j) q[j] = data_->qpos[model_->joint_qpos(j)];
}

void SimState::joint_velocities(double qdot[ur5e::kNumJoints]) const {
  for (int j = 0; j < ur5e::kNumJoints; ++j) qdot[j] = data_->qvel[model_->joint_dof(j)];
}

}  // namespace evade

namespace evade {

void SimState::save(BinaryWriter* w) const {
  const mjModel* m = model();
  const mjData* d = data_.get();
  w->put(d->time);
  w->put_array(d->qpos, m->nq);
  w->put_array(d->qvel, m->nv);
  w->put_array(d->qacc_warmstart, m->nv);
  w->put_array(d->qfrc_applied, m->nv);
  w->put_array(d->ctrl, m->nu);
  w->put_array(d->act, m->na);
  w->put_array(d->mocap_pos, 3 * m->nmocap);
  w->put_array(d->mocap_quat, 4 * m->nmocap);
  w->put_array(cmd_, ur5e::kNumJoints);
}

void SimState::load(BinaryReader* r) {
  const mjModel* m = model();
  mjData* d = data_.get();
  d->time = r->get<mjtNum>();
  r->get_array(d->qpos, m->nq);
  r->get_array(d->qvel, m->nv);
  r->get_array(d->qacc_warmstart, m->nv);
  r->get_array(d->qfrc_applied, m->nv);
  r->get_array(d->ctrl, m->nu);
  r->get_array(d->act, m->na);
  r->get_array(d->mocap_pos, 3 * m->nmocap);
  r->get_array(d->mocap_quat, 4 * m->nmocap);
  r->get_array(cmd_, ur5e::kNumJoints);
  mj_forward(m, d);
}

}  // namespace evade
