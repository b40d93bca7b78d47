// The MuJoCo model against the analytic description: kinematics, geometry, servo tracking.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <random>
#include <string>

#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/robot_geometry.hpp"
#include "sim/sim_model.hpp"
#include "sim/sim_state.hpp"

namespace {

namespace ur5e = evade::ur5e;

double dist3(const mjtNum* a, const evade::Vec3<double>& b) {
  return std::sqrt((a[0] - b.x) * (a[0] - b.x) + (a[1] - b.y) * (a[1] - b.y) +
                   (a[2] - b.z) * (a[2] - b.z));
}

TEST(SimModel, GeneratedSceneLoadsWithExpectedStructure) {
  auto model = evade::SimModel::load();
  const mjModel* m = model->model();
  EXPECT_EQ(m->nq, 6);
  EXPECT_EQ(m->nv, 6);
  EXPECT_EQ(m->nu, 6);
  EXPECT_EQ(m->nmocap, 2);
  EXPECT_DOUBLE_EQ(m->opt.timestep, evade::spec::kPhysicsDt);
  EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);
  double total_mass = 0;
  for (int j = 0; j < 6; ++j) total_mass += ur5e::kLinkMass[j];
  double model_mass = 0;
  for (int j = 1; j <= 6; ++j)
    model_mass += m->body_mass[mj_name2id(m, mjOBJ_BODY, ("link" + std::to_string(j)).c_str())];
  EXPECT_NEAR(model_mass, total_mass, 1e-12);
}

TEST(SimModel, SitesAndCapsulesEqualAnalyticKinematics) {
  auto model = evade::SimModel::load();
  const mjModel* m = model->model();
  mjData* d = mj_makeData(m);
  std::mt19937_64 gen(2024);
  double worst_site = 0, worst_geom = 0;
  for (int n = 0; n < 1000; ++n) {
    double q[6];
    for (int j = 0; j < 6; ++j) {
      q[j] = (static_cast<double>(gen() >> 11) * 0x1.0p-53 * 4 - 2) * ur5e::kPi;
      d->qpos[model->joint_qpos(j)] = q[j];
    }
    mj_kinematics(m, d);
    evade::FkResult<double> fk;
    evade::forward_kinematics(q, &fk);
    worst_site =
        std::fmax(worst_site, dist3(d->site_xpos + 3 * model->flange_site(), fk.frame[6].p));
    for (int k = 0; k < ur5e::kNumReferencePoints; ++k)
      worst_site =
          std::fmax(worst_site, dist3(d->site_xpos + 3 * model->reference_site(k), fk.points[k]));
    // Capsule geoms: MuJoCo stores the centre and the axis (z of geom_xmat) with half-length.
    evade::Segment<double> seg[ur5e::kNumCapsules];
    evade::capsule_segments(fk.frame, seg);
    for (int k = 0; k < ur5e::kNumCapsules; ++k) {
      const int g = mj_name2id(m, mjOBJ_GEOM, ur5e::kCapsules[k].name);
      ASSERT_GE(g, 0);
      const mjtNum* c = d->geom_xpos + 3 * g;
      const mjtNum* R = d->geom_xmat + 9 * g;
      const double h = m->geom_size[3 * g + 1];
      const mjtNum e0[3] = {c[0] - h * R[2], c[1] - h * R[5], c[2] - h * R[8]};
      const mjtNum e1[3] = {c[0] + h * R[2], c[1] + h * R[5], c[2] + h * R[8]};
      // The end order of MuJoCo's axis is not part of the contract: match either way round.
      const double same = std::fmax(dist3(e0, seg[k].a), dist3(e1, seg[k].b));
      const double swapped = std::fmax(dist3(e0, seg[k].b), dist3(e1, seg[k].a));
      worst_geom = std::fmax(worst_geom, std::fmin(same, swapped));
      EXPECT_DOUBLE_EQ(m->geom_size[3 * g], ur5e::kCapsules[k].radius);
    }
  }
  mj_deleteData(d);
  std::printf("max site error %.3e m, max capsule end error %.3e m\n", worst_site, worst_geom);
  EXPECT_LT(worst_site, 1e-9);
  EXPECT_LT(worst_geom, 1e-9);
}

// Each joint alone: a +1 rad/s step through the speedj-like limiter. The command ramps at
// 40 rad/s^2 (25 ms to 1 rad/s); the joint velocity must follow the ramped command closely.
TEST(SimState, VelocityStepResponseTracksCommand) {
  auto model = evade::SimModel::load();
  evade::SimState sim(model);
  for (int joint = 0; joint < 6; ++joint) {
    sim.reset(evade::spec::kStartPose);
    double target[6] = {0, 0, 0, 0, 0, 0};
    target[joint] = 1.0;
    double q_start[6];
    sim.joint_positions(q_start);
    double worst_after_ramp = 0, worst_during = 0, worst_others = 0, peak_torque = 0;
    double qd_prev[6] = {0, 0, 0, 0, 0, 0};
    for (int step = 1; step <= 50; ++step) {
      sim.step_control(target);
      double qd[6];
      sim.joint_velocities(qd);
      // Torque the servo really applied over the period (the implicit integrator's effective
      // force, M * dqdot / dt; gravity and Coriolis are fed forward separately).
      double M[36];
      mj_fullM(sim.model(), M, sim.data()->qM);
      double tau = 0;
      for (int k = 0; k < 6; ++k)
        tau += M[6 * joint + k] * (qd[k] - qd_prev[k]) / evade::spec::kControlDt;
      peak_torque = std::fmax(peak_torque, std::fabs(tau));
      for (int k = 0; k < 6; ++k) qd_prev[k] = qd[k];
      const double err = std::fabs(qd[joint] - sim.command()[joint]);
      if (step > 5) worst_after_ramp = std::fmax(worst_after_ramp, err);
      worst_during = std::fmax(worst_during, err);
      for (int j = 0; j < 6; ++j)
        if (j != joint) worst_others = std::fmax(worst_others, std::fabs(qd[j]));
    }
    double q_end[6];
    sim.joint_positions(q_end);
    // Ideal travel: ramp 25 ms (0.0125 rad) + 475 ms at 1 rad/s.
    const double travel = q_end[joint] - q_start[joint];
    std::printf(
        "joint %d: max |qdot - cmd| %.2e rad/s (ramp) %.2e (settled), others %.2e, "
        "travel %.5f rad, peak servo torque %.1f N m\n",
        joint + 1, worst_during, worst_after_ramp, worst_others, travel, peak_torque);
    EXPECT_LT(peak_torque, ur5e::kJointTorqueLimit[joint]);
    EXPECT_NEAR(sim.command()[joint], 1.0, 1e-12);
    // Measured on AMD EPYC, worst joint: settled 4.4e-8, during the ramp 4.70e-2 (shoulder lift,
    // the heaviest link: the servos' ~1 ms lag times the 40 rad/s^2 ramp), others 3.28e-2
    // (inertial coupling). Bounds: 2x and 3x those, still 10x below a servo that failed to
    // track (error ~ the 1 rad/s step itself).
    EXPECT_LT(worst_after_ramp, 1e-2);
    EXPECT_LT(worst_during, 1e-1);
    EXPECT_LT(worst_others, 1e-1);  // transient inertial coupling into the other joints
    EXPECT_NEAR(travel, 0.4875, 0.01);
  }
}

TEST(SimState, ZeroCommandHoldsPoseAgainstGravity) {
  auto model = evade::SimModel::load();
  evade::SimState sim(model);
  sim.reset(evade::spec::kStartPose);
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  for (int step = 0; step < 200; ++step) sim.step_control(zero);
  double q[6];
  sim.joint_positions(q);
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(q[j], evade::spec::kStartPose[j], 1e-4) << "joint " << j + 1;
}

}  // namespace
