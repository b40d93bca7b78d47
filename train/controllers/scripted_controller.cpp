#include "controllers/scripted_controller.hpp"

#include <cmath>

#include "evade/runtime/kinematics.hpp"

namespace evade {

void ScriptedController::step(const RawInputs& in, double qdot_cmd[ur5e::kNumJoints]) {
  double q[ur5e::kNumJoints];
  for (int j = 0; j < ur5e::kNumJoints; ++j) q[j] = in.q[j];
  Frame<double> frame[ur5e::kNumLinks];
  link_frames(q, frame);
  const Vec3<double> ee = frame[ur5e::kNumJoints].p;
  Vec3<double> v{in.target[0] - ee.x, in.target[1] - ee.y, in.target[2] - ee.z};
  v = options_.gain * v;
  const double speed = std::sqrt(norm_squared(v));
  if (speed > options_.max_speed) v = (options_.max_speed / speed) * v;

  double J[3][ur5e::kNumJoints];
  point_jacobian(frame, ur5e::kNumJoints, ee, J);
  // qdot = J^T (J J^T + lambda^2 I)^-1 v, the 3x3 system solved by its adjugate.
  double A[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double s = r == c ? options_.damping * options_.damping : 0.0;
      for (int j = 0; j < ur5e::kNumJoints; ++j) s += J[r][j] * J[c][j];
      A[r][c] = s;
    }
  const double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                     A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                     A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  const double inv[3][3] = {
      {(A[1][1] * A[2][2] - A[1][2] * A[2][1]) / det, (A[0][2] * A[2][1] - A[0][1] * A[2][2]) / det,
       (A[0][1] * A[1][2] - A[0][2] * A[1][1]) / det},
      {(A[1][2] * A[2][0] - A[1][0] * A[2][2]) / det, (A[0][0] * A[2][2] - A[0][2] * A[2][0]) / det,
       (A[0][2] * A[1][0] - A[0][0] * A[1][2]) / det},
      {(A[1][0] * A[2][1] - A[1][1] * A[2][0]) / det, (A[0][1] * A[2][0] - A[0][0] * A[2][1]) / det,
       (A[0][0] * A[1][1] - A[0][1] * A[1][0]) / det}};
  const double vv[3] = {v.x, v.y, v.z};
  double w[3];
  for (int r = 0; r < 3; ++r) w[r] = inv[r][0] * vv[0] + inv[r][1] * vv[1] + inv[r][2] * vv[2];
  for (int j = 0; j < ur5e::kNumJoints; ++j)
    qdot_cmd[j] = J[0][j] * w[0] + J[1][j] * w[1] + J[2][j] * w[2];
}

}  // namespace evade
