// The runtime APF (runtime/apf.hpp) against hand computation: eq. 1 and 2 gradients, the
// look-ahead, saturations, the pseudo-inverse mapping, float/double/Jet agreement.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "evade/runtime/apf.hpp"
#include "evade/runtime/benchmark_spec.hpp"

namespace {

using namespace evade;
constexpr int kJ = ur5e::kNumJoints;

ApfParams<double> test_params() {
  ApfParams<double> p;
  p.k_att = 4.0;
  p.v_max = 1.2;
  p.k_rep = 1e-3;
  p.d0 = 0.12;
  p.v_rep_max = 2.0;
  p.t_pred = 0.1;
  p.damping = 0.002;
  return p;
}

struct Fk {
  FkResult<double> fk;
  explicit Fk(const double* q) { forward_kinematics(q, &fk); }
  Vec3<double> flange() const { return fk.frame[kJ].p; }
};

// Obstacle parked far from everything: only the attraction acts.
const double kFarCentre[3] = {5.0, 5.0, 5.0};
const double kZeroVel[3] = {0.0, 0.0, 0.0};

double soft_clip(double x, double s) {
  return x / std::pow(1.0 + std::pow(x / s, 4), 0.25);
}

TEST(Apf, AttractionIsSaturatedEq1Gradient) {
  const ApfParams<double> p = test_params();
  const double* q = spec::kStartPose;
  const Vec3<double> ee = Fk(q).flange();
  for (double offset : {0.01, 0.05, 0.3, 1.0}) {
    const double target[3] = {ee.x + offset * 0.6, ee.y - offset * 0.8, ee.z};
    double qdot[kJ];
    ApfTerms<double> terms;
    apf_joint_velocity(p, q, target, kFarCentre, 0.05, kZeroVel, qdot, &terms);
    // -grad (1/2 k_att |x - x_goal|^2) = k_att (x_goal - x), its norm soft-clipped at v_max.
    const double speed = soft_clip(p.k_att * offset, p.v_max);
    EXPECT_NEAR(terms.v_att.x, speed * 0.6, 1e-12);
    EXPECT_NEAR(terms.v_att.y, -speed * 0.8, 1e-12);
    EXPECT_NEAR(terms.v_att.z, 0.0, 1e-12);
    EXPECT_EQ(terms.active_points, 0);
    // Near-undamped pseudo-inverse: the flange moves at v_att (J J^# = I up to lambda^2).
    double J[3][kJ];
    Frame<double> frame[ur5e::kNumLinks];
    link_frames(q, frame);
    point_jacobian(frame, kJ, frame[kJ].p, J);
    const double v[3] = {terms.v_att.x, terms.v_att.y, terms.v_att.z};
    for (int r = 0; r < 3; ++r) {
      double jv = 0;
      for (int j = 0; j < kJ; ++j) jv += J[r][j] * terms.qdot_att[j];
      EXPECT_NEAR(jv, v[r], 1e-4 * (1 + std::fabs(v[r])));
    }
    for (int j = 0; j < kJ; ++j)
      EXPECT_NEAR(qdot[j], soft_clip(terms.qdot_att[j], ur5e::kMaxJointSpeed), 1e-12);
  }
}

TEST(Apf, RepulsionIsEq2GradientFromTheSurface) {
  ApfParams<double> p = test_params();
  p.t_pred = 0.001;
  p.v_rep_max = 5.0;
  const double* q = spec::kStartPose;
  const Fk f(q);
  const int k = 4;  // forearm_a
  const Vec3<double> pk = f.fk.points[k];
  const double radius = 0.05;
  // Obstacle centre straight "above" the point so that only it (and perhaps neighbours) feel it.
  for (double d : {0.03, 0.06, 0.1}) {
    const double centre[3] = {pk.x, pk.y, pk.z + radius + d};
    const double target[3] = {f.flange().x, f.flange().y, f.flange().z};  // no attraction
    double qdot[kJ];
    ApfTerms<double> terms;
    apf_joint_velocity(p, q, target, centre, radius, kZeroVel, qdot, &terms);
    EXPECT_NEAR(terms.distance[k], d, 1e-9);
    // Hand computation: U = k/2 (1/d - 1/d0)^2 ->  -dU/dd = k (1/d - 1/d0) / d^2.
    const double e = terms.lookahead_distance[k];
    EXPECT_NEAR(e, d, 1e-3);  // smooth floor far below, approach ~0 (smoothing 0.05 m/s * 1 ms)
    const double m = p.k_rep * (1 / e - 1 / p.d0) / (e * e);
    EXPECT_NEAR(terms.rep_speed[k], soft_clip(m, p.v_rep_max), 1e-9 * (1 + m));
    // ... and m is the negative derivative of eq. 2, by central differences.
    auto U = [&](double x) { return 0.5 * p.k_rep * std::pow(1 / x - 1 / p.d0, 2); };
    const double h = 1e-7;
    EXPECT_NEAR(m, -(U(e + h) - U(e - h)) / (2 * h), 1e-5 * m);
    for (int i = 0; i < ur5e::kNumReferencePoints; ++i) {
      if (terms.lookahead_distance[i] >= p.d0) {
        EXPECT_EQ(terms.rep_speed[i], 0.0) << i;
      }
    }
    EXPECT_GE(terms.active_points, 1);
  }
}

TEST(Apf, RepulsionPushesThePointAwayFromTheObstacle) {
  ApfParams<double> p = test_params();
  p.damping = 0.01;
  const double* q = spec::kStartPose;
  const Fk f(q);
  const Vec3<double> ee = f.flange();
  const double radius = 0.05;
  const double centre[3] = {ee.x + 0.1, ee.y, ee.z};  // 0.05 m from the flange's surface distance
  const double target[3] = {ee.x, ee.y, ee.z};
  double qdot[kJ];
  ApfTerms<double> terms;
  apf_joint_velocity(p, q, target, centre, radius, kZeroVel, qdot, &terms);
  double J[3][kJ];
  reference_point_jacobian(f.fk, ur5e::kNumReferencePoints - 1, J);
  double v[3] = {0, 0, 0};
  for (int r = 0; r < 3; ++r)
    for (int j = 0; j < kJ; ++j) v[r] += J[r][j] * terms.qdot_rep[j];
  EXPECT_LT(v[0], -0.1);  // away from the obstacle along -x
}

TEST(Apf, LookAheadShortensTheDistanceOfApproachedPoints) {
  ApfParams<double> p = test_params();
  p.t_pred = 0.2;
  p.d0 = 0.2;
  const double* q = spec::kStartPose;
  const Fk f(q);
  const Vec3<double> ee = f.flange();
  const double radius = 0.05;
  const double centre[3] = {ee.x + 0.3, ee.y, ee.z};
  const double target[3] = {ee.x, ee.y, ee.z};
  const double toward[3] = {-1.0, 0.0, 0.0};  // 1 m/s at the flange
  const double away[3] = {1.0, 0.0, 0.0};
  double qdot[kJ];
  ApfTerms<double> still, approaching, receding;
  apf_joint_velocity(p, q, target, centre, radius, kZeroVel, qdot, &still);
  apf_joint_velocity(p, q, target, centre, radius, toward, qdot, &approaching);
  apf_joint_velocity(p, q, target, centre, radius, away, qdot, &receding);
  const int k = ur5e::kNumReferencePoints - 1;
  EXPECT_NEAR(still.distance[k], 0.25, 1e-9);
  EXPECT_EQ(still.rep_speed[k], 0.0);  // 0.25 m > d0
  // e = max_s(d - t_pred * max_s(v . n, 0), d_min), with v . n = 1 m/s: ~0.25 - 0.2 = ~0.05,
  // max_s(x, f) = (x + f + sqrt((x - f)^2 + w^2)) / 2.
  const double a = 0.5 * (1.0 + std::sqrt(1.0 + kApfApproachSmoothing * kApfApproachSmoothing));
  const double x = 0.25 - 0.2 * a, fl = kApfMinDistance, w = kApfDistanceSmoothing;
  EXPECT_NEAR(approaching.lookahead_distance[k],
              0.5 * (x + fl + std::sqrt((x - fl) * (x - fl) + w * w)), 1e-9);
  EXPECT_GT(approaching.rep_speed[k], 0.0);
  EXPECT_NEAR(receding.lookahead_distance[k], 0.25, 1e-3);
  EXPECT_EQ(receding.rep_speed[k], 0.0);
}

TEST(Apf, OutputIsBelowTheSpeedLimitEvenInsideTheObstacle) {
  ApfParams<double> p = test_params();
  p.k_att = 50.0;
  p.v_max = 5.0;
  p.k_rep = 0.1;
  p.v_rep_max = 5.0;
  const double* q = spec::kStartPose;
  const Fk f(q);
  const double centre[3] = {f.fk.points[5].x, f.fk.points[5].y, f.fk.points[5].z};  // on a point
  const double target[3] = {0.8, -0.6, 0.0};
  const double vel[3] = {3.0, -2.0, 1.0};
  double qdot[kJ];
  apf_joint_velocity(p, q, target, centre, 0.08, vel, qdot);
  for (int j = 0; j < kJ; ++j) {
    EXPECT_TRUE(std::isfinite(qdot[j]));
    EXPECT_LT(std::fabs(qdot[j]), ur5e::kMaxJointSpeed);
  }
}

TEST(Apf, FloatAgreesWithDoubleAndJetDerivativesWithFiniteDifferences) {
  const ApfParams<double> p = test_params();
  const double* q = spec::kStartPose;
  const Fk f(q);
  const Vec3<double> pk = f.fk.points[6];
  const double centre[3] = {pk.x + 0.05, pk.y + 0.09, pk.z};
  const double target[3] = {0.6, -0.4, 0.2};
  const double vel[3] = {-0.4, -1.1, 0.2};
  const double radius = 0.06;
  double qd[kJ];
  apf_joint_velocity(p, q, target, centre, radius, vel, qd);

  const ApfParams<float> pf = apf_params_cast<float>(p);
  float qf[kJ], tf[3], cf[3], vf[3], qdf[kJ];
  for (int j = 0; j < kJ; ++j) qf[j] = static_cast<float>(q[j]);
  for (int a = 0; a < 3; ++a) {
    tf[a] = static_cast<float>(target[a]);
    cf[a] = static_cast<float>(centre[a]);
    vf[a] = static_cast<float>(vel[a]);
  }
  apf_joint_velocity(pf, qf, tf, cf, static_cast<float>(radius), vf, qdf);
  for (int j = 0; j < kJ; ++j) EXPECT_NEAR(qdf[j], qd[j], 2e-3 * (1 + std::fabs(qd[j]))) << j;

  using Jet = ceres::Jet<double, kApfNumParams>;
  ApfParams<Jet> pj;
  for (int i = 0; i < kApfNumParams; ++i) apf_param(pj, i) = Jet(apf_param(p, i), i);
  Jet qj[kJ], tj[3], cj[3], vj[3], qdj[kJ];
  for (int j = 0; j < kJ; ++j) qj[j] = Jet(q[j]);
  for (int a = 0; a < 3; ++a) {
    tj[a] = Jet(target[a]);
    cj[a] = Jet(centre[a]);
    vj[a] = Jet(vel[a]);
  }
  apf_joint_velocity(pj, qj, tj, cj, Jet(radius), vj, qdj);
  for (int i = 0; i < kApfNumParams; ++i) {
    ApfParams<double> hi = p, lo = p;
    const double h = 1e-6 * apf_param(p, i);
    apf_param(hi, i) += h;
    apf_param(lo, i) -= h;
    double qh[kJ], ql[kJ];
    apf_joint_velocity(hi, q, target, centre, radius, vel, qh);
    apf_joint_velocity(lo, q, target, centre, radius, vel, ql);
    for (int j = 0; j < kJ; ++j) {
      EXPECT_NEAR(qdj[j].a, qd[j], 1e-12);
      const double fd = (qh[j] - ql[j]) / (2 * h);
      EXPECT_NEAR(qdj[j].v[i], fd, 1e-5 * (1 + std::fabs(fd)))
          << kApfParamInfo[i].name << " joint " << j;
    }
  }
}

TEST(Apf, ParameterTable) {
  const ApfParams<double> hand = apf_hand_picked_params<double>();
  EXPECT_EQ(apf_first_invalid_param(hand), -1);
  for (int i = 0; i < kApfNumParams; ++i) {
    EXPECT_LT(kApfParamInfo[i].lower, kApfParamInfo[i].upper);
    EXPECT_GT(kApfParamInfo[i].lower, 0.0);  // the fits work in log space
    ApfParams<double> bad = hand;
    apf_param(bad, i) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(apf_first_invalid_param(bad), i);
    apf_param(bad, i) = kApfParamInfo[i].upper * 2;
    EXPECT_EQ(apf_first_invalid_param(bad), i);
    // Bounds survive the cast to float (firmware parameters).
    apf_param(bad, i) = kApfParamInfo[i].lower;
    EXPECT_EQ(apf_first_invalid_param(apf_params_cast<float>(bad)), -1);
  }
}

}  // namespace
