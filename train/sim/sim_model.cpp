#include "sim/sim_model.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

#include "sim/mjcf.hpp"

namespace evade {

namespace {

int require_id(const mjModel* m, int type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("MuJoCo scene has no object named '" + name + "'");
  return id;
}

mjModel* compile_from_string(const std::string& xml) {
  // MuJoCo 2.2 compiles from files only; an in-memory VFS file avoids touching the disk.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "evade_ur5e.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo VFS: cannot create " + std::string(name));
  const int idx = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char err[1024] = {0};
  mjModel* m = mj_loadXML(name, vfs.get(), err, sizeof(err));
  mj_deleteVFS(vfs.get());
  if (!m)
    throw std::runtime_error(std::string("MuJoCo could not compile the generated scene: ") + err);
  return m;
}

}  // namespace

SimModel::SimModel(mjModel* m) : model_(m) {
  const mjModel* mm = model_.get();
  flange_site_ = require_id(mm, mjOBJ_SITE, "flange");
  for (int k = 0; k < ur5e::kNumReferencePoints; ++k)
    ref_site_[k] = require_id(mm, mjOBJ_SITE, std::string("ref_") + ur5e::kReferencePoints[k].name);
  obstacle_mocap_ = mm->body_mocapid[require_id(mm, mjOBJ_BODY, "obstacle")];
  target_mocap_ = mm->body_mocapid[require_id(mm, mjOBJ_BODY, "target")];
  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    const int jid = require_id(mm, mjOBJ_JOINT, "joint" + std::to_string(j + 1));
    qpos_adr_[j] = mm->jnt_qposadr[jid];
    dof_adr_[j] = mm->jnt_dofadr[jid];
  }
  if (mm->nu != ur5e::kNumJoints)
    throw std::runtime_error("MuJoCo scene must have 6 actuators, has " + std::to_string(mm->nu));
}

std::shared_ptr<const SimModel> SimModel::load() {
  return std::shared_ptr<const SimModel>(new SimModel(compile_from_string(ur5e_scene_mjcf())));
}

std::shared_ptr<const SimModel> SimModel::load_file(const std::string& path) {
  char err[1024] = {0};
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  if (!m) throw std::runtime_error("MuJoCo could not load '" + path + "': " + err);
  return std::shared_ptr<const SimModel>(new SimModel(m));
}

}  // namespace evade
