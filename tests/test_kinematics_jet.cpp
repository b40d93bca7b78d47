// The templated kinematics with ceres::Jet: automatic derivatives equal the analytic Jacobian.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "evade/runtime/benchmark_spec.hpp"
#include "evade/runtime/kinematics.hpp"

namespace {

using Jet = ceres::Jet<double, 6>;

TEST(KinematicsJet, AutodiffEqualsAnalyticJacobian) {
  const double q0[6] = {2.4, -1.3, 1.7, -1.1, -1.6, 0.4};
  Jet q[6];
  for (int j = 0; j < 6; ++j) q[j] = Jet(q0[j], j);
  evade::FkResult<Jet> fj;
  evade::forward_kinematics(q, &fj);
  evade::FkResult<double> fd;
  evade::forward_kinematics(q0, &fd);
  for (int k = 0; k < evade::ur5e::kNumReferencePoints; ++k) {
    double J[3][6];
    evade::reference_point_jacobian(fd, k, J);
    EXPECT_NEAR(fj.points[k].x.a, fd.points[k].x, 1e-15);
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(fj.points[k].x.v[j], J[0][j], 1e-12) << "point " << k << " joint " << j;
      EXPECT_NEAR(fj.points[k].y.v[j], J[1][j], 1e-12);
      EXPECT_NEAR(fj.points[k].z.v[j], J[2][j], 1e-12);
    }
  }
}

}  // namespace
