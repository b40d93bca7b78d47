// SimState: one robot's mutable simulation state (mjData) and its speedj-like command channel.
//
// step_control() is one 100 Hz control period: the joint velocity target is held, the servo
// command ramps toward it at most kMaxJointAccel (per 2 ms physics step, like UR's speedj), and
// every physics step feeds the bias forces (gravity + Coriolis) forward as gravity compensation.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>

#include "common/binary_io.hpp"
#include "sim/sim_model.hpp"

namespace evade {

class SimState {
 public:
  explicit SimState(std::shared_ptr<const SimModel> model);

  // Joint positions q, zero velocity, zero command; obstacle parked far away.
  void reset(const double q[ur5e::kNumJoints]);
  // One control period with the given joint velocity target [rad/s] (clamped to +-pi; a
  // non-finite value holds that joint's command): the
  // kSubsteps physics steps of step_physics().
  void step_control(const double qdot_target[ur5e::kNumJoints]);
  // One physics step (kPhysicsDt) toward the target: the command ramps, then MuJoCo steps.
  // The environment checks contacts after each (benchmark v2, item 1).
  void step_physics(const double qdot_target[ur5e::kNumJoints]);
  void set_obstacle(const double pos[3], double radius);
  void set_target(const double pos[3]);

  void joint_positions(double q[ur5e::kNumJoints]) const;
  void joint_velocities(double qdot[ur5e::kNumJoints]) const;
  // The rate-limited command currently sent to the servos.
  const double* command() const { return cmd_; }
  double time() const { return data_->time; }

  // Exact simulation state for checkpoints (everything the next step depends on).
  void save(BinaryWriter* w) const;
  void load(BinaryReader* r);

  const mjModel* model() const { return model_->model(); }
  const SimModel& sim_model() const { return *model_; }
  mjData* data() { return data_.get(); }
  const mjData* data() const { return data_.get(); }

 private:
  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };
  std::shared_ptr<const SimModel> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  double cmd_[ur5e::kNumJoints] = {};
};

}  // namespace evade
