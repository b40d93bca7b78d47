// SimModel: the compiled MuJoCo scene, constant and shared by every environment (mjModel), plus
// the ids evade needs. SimState (sim_state.hpp) holds the per-environment mutable mjData.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "evade/runtime/ur5e.hpp"

namespace evade {

class SimModel {
 public:
  // Compiles ur5e_scene_mjcf(); throws std::runtime_error with MuJoCo's message on failure.
  static std::shared_ptr<const SimModel> load();
  // Compiles an MJCF file from disk (tests of hand-edited scenes).
  static std::shared_ptr<const SimModel> load_file(const std::string& path);

  const mjModel* model() const { return model_.get(); }
  int flange_site() const { return flange_site_; }
  int reference_site(int k) const { return ref_site_[k]; }
  int obstacle_mocap() const { return obstacle_mocap_; }
  int target_mocap() const { return target_mocap_; }
  int joint_qpos(int j) const { return qpos_adr_[j]; }
  int joint_dof(int j) const { return dof_adr_[j]; }

 private:
  explicit SimModel(mjModel* m);
  struct ModelDeleter {
    void operator()(mjModel* m) const { mj_deleteModel(m); }
  };
  std::unique_ptr<mjModel, ModelDeleter> model_;
  int flange_site_ = -1;
  int ref_site_[ur5e::kNumReferencePoints] = {};
  int obstacle_mocap_ = -1;
  int target_mocap_ = -1;
  int qpos_adr_[ur5e::kNumJoints] = {};
  int dof_adr_[ur5e::kNumJoints] = {};
};

}  // namespace evade
