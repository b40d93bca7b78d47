// The UR5e description pinned to Universal Robots' published parameters ("DH parameters for
// calculations of kinematics and dynamics", UR5e), written here as literals: the runtime tables
// (runtime/include/evade/runtime/ur5e.hpp) and the MuJoCo scene generated from them
// (`evade mjcf`, parsed back by MuJoCo) must both agree with them. FK and the scene share the
// tables, so a wrong entry would otherwise move both together and no other test would notice.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "evade/runtime/kinematics.hpp"
#include "evade/runtime/ur5e.hpp"
#include "evade_cli_test_util.hpp"

namespace {

using namespace evade;

constexpr double kPi = 3.14159265358979323846;

// UR5e: d [m], a [m], alpha [rad], mass [kg], centre of mass in frame i [m].
constexpr double kD[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
constexpr double kA[6] = {0, -0.425, -0.3922, 0, 0, 0};
constexpr double kAlpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
constexpr double kMass[6] = {3.761, 8.058, 2.846, 1.37, 1.3, 0.365};
constexpr double kCom[6][3] = {{0, -0.02561, 0.00193}, {0.2125, 0, 0.11336}, {0.15, 0, 0.0265},
                               {0, -0.0018, 0.01634},  {0, 0.0018, 0.01634}, {0, 0, -0.001159}};

// Reference points (paper Fig. 4) in their link's frame: three along the upper arm at 0.8, 0.5
// and 0.2 of |a2|, on the tube 0.138 m off the DH line (the real arm's shoulder offset); the elbow
// at |a3| and 0.07 m; two along the forearm at 0.26 and 0.13 m on its tube 0.007 m off (shoulder
// offset minus the 0.131 m elbow offset); wrist 1 at frame 3's origin raised 0.07 m; wrist 2,
// wrist 3 and the flange at the origins of frames 4, 5 and 6.
struct Point {
  const char* name;
  int link;
  double p[3];
};
constexpr Point kPoints[10] = {
    {"upper_arm_a", 2, {0.8 * 0.425, 0, 0.138}},
    {"upper_arm_b", 2, {0.5 * 0.425, 0, 0.138}},
    {"upper_arm_c", 2, {0.2 * 0.425, 0, 0.138}},
    {"elbow", 3, {0.3922, 0, 0.07}},
    {"forearm_a", 3, {0.26, 0, 0.007}},
    {"forearm_b", 3, {0.13, 0, 0.007}},
    {"wrist_1", 3, {0, 0, 0.07}},
    {"wrist_2", 4, {0, 0, 0}},
    {"wrist_3", 5, {0, 0, 0}},
    {"flange", 6, {0, 0, 0}},
};

using M4 = std::array<std::array<double, 4>, 4>;

M4 mul(const M4& x, const M4& y) {
  M4 r{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) r[i][j] += x[i][k] * y[k][j];
  return r;
}

// Frame i in the base from the literals, standard DH: A_i = Rz(q) Tz(d) Tx(a) Rx(alpha).
M4 literal_frame(const double q[6], int link) {
  M4 t{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};
  for (int i = 0; i < link; ++i) {
    const double cq = std::cos(q[i]), sq = std::sin(q[i]);
    const double ca = std::cos(kAlpha[i]), sa = std::sin(kAlpha[i]);
    const M4 a{{{cq, -sq * ca, sq * sa, kA[i] * cq},
                {sq, cq * ca, -cq * sa, kA[i] * sq},
                {0, sa, ca, kD[i]},
                {0, 0, 0, 1}}};
    t = mul(t, a);
  }
  return t;
}

std::array<double, 3> literal_point(const double q[6], int link, const double (&p)[3]) {
  const M4 t = literal_frame(q, link);
  std::array<double, 3> w{};
  for (int r = 0; r < 3; ++r) w[r] = t[r][0] * p[0] + t[r][1] * p[1] + t[r][2] * p[2] + t[r][3];
  return w;
}

// Zero, the benchmark's home pose and two arbitrary poses.
constexpr double kPoses[4][6] = {{0, 0, 0, 0, 0, 0},
                                 {2.54, -1.57, 1.57, -1.57, -1.57, 0},
                                 {0.3, -0.9, 1.2, 0.4, -2.1, 2.9},
                                 {-2.8, 0.7, -2.2, 3.0, 1.1, -0.6}};

TEST(Ur5eDatasheet, DhRowsMassesAndCentresOfMassAreUrsValues) {
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    const ur5e::DhRow& row = ur5e::kDh[i];
    EXPECT_EQ(row.d, kD[i]);
    EXPECT_EQ(row.a, kA[i]);
    EXPECT_EQ(row.alpha, kAlpha[i]);
    // The exact cos/sin the kinematics use instead of evaluating cos(alpha).
    EXPECT_EQ(row.cos_alpha, static_cast<int>(std::lround(std::cos(kAlpha[i]))));
    EXPECT_EQ(row.sin_alpha, static_cast<int>(std::lround(std::sin(kAlpha[i]))));
    EXPECT_EQ(ur5e::kLinkMass[i], kMass[i]);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(ur5e::kLinkCom[i][k], kCom[i][k]);
  }
}

TEST(Ur5eDatasheet, ReferencePointsSitWhereTheDimensionsPutThem) {
  ASSERT_EQ(ur5e::kNumReferencePoints, 10);
  for (int k = 0; k < 10; ++k) {
    SCOPED_TRACE(kPoints[k].name);
    const ur5e::ReferencePoint& r = ur5e::kReferencePoints[k];
    EXPECT_EQ(std::string(r.name), kPoints[k].name);
    EXPECT_EQ(r.link, kPoints[k].link);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.p[c], kPoints[k].p[c], 1e-15);
  }
}

// The runtime's FK against the literal DH chain; at zero the flange is at
// (a2 + a3, -(d4 + d6), d1 - d5) = (-0.8172, -0.2329, 0.0628).
TEST(Ur5eDatasheet, ForwardKinematicsFollowsTheLiteralChain) {
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  const std::array<double, 3> flange = literal_point(zero, 6, kPoints[9].p);
  EXPECT_NEAR(flange[0], -0.8172, 1e-15);
  EXPECT_NEAR(flange[1], -0.2329, 1e-15);
  EXPECT_NEAR(flange[2], 0.0628, 1e-15);
  for (const auto& q : kPoses) {
    FkResult<double> fk;
    forward_kinematics(q, &fk);
    for (int k = 0; k < 10; ++k) {
      const std::array<double, 3> w = literal_point(q, kPoints[k].link, kPoints[k].p);
      EXPECT_NEAR(fk.points[k].x, w[0], 1e-12) << kPoints[k].name;
      EXPECT_NEAR(fk.points[k].y, w[1], 1e-12) << kPoints[k].name;
      EXPECT_NEAR(fk.points[k].z, w[2], 1e-12) << kPoints[k].name;
    }
  }
}

// `evade mjcf` parsed back by MuJoCo: link bodies, masses, centres of mass, reference-point sites
// and the flange, at every pose, against the literals.
TEST(Ur5eDatasheet, GeneratedMjcfBodiesMatchTheLiterals) {
  const std::string xml = testing::TempDir() + "/evade_datasheet_ur5e.xml";
  const evade_test::CommandResult r = evade_test::run_evade("mjcf --out " + xml);
  ASSERT_EQ(r.status, 0) << r.out;
  char error[1000] = "";
  mjModel* m = mj_loadXML(xml.c_str(), nullptr, error, sizeof error);
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  for (const auto& q : kPoses) {
    for (int j = 0; j < 6; ++j) {
      const int joint = mj_name2id(m, mjOBJ_JOINT, ("joint" + std::to_string(j + 1)).c_str());
      ASSERT_GE(joint, 0);
      d->qpos[m->jnt_qposadr[joint]] = q[j];
    }
    mj_kinematics(m, d);
    mj_comPos(m, d);
    for (int i = 0; i < 6; ++i) {
      const std::string name = "link" + std::to_string(i + 1);
      const int body = mj_name2id(m, mjOBJ_BODY, name.c_str());
      ASSERT_GE(body, 0) << name;
      EXPECT_EQ(m->body_mass[body], kMass[i]) << name;
      // Body i moves with joint i: its COM is frame i's (DH frame i is fixed to link i).
      const std::array<double, 3> com = literal_point(q, i + 1, kCom[i]);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(d->xipos[3 * body + c], com[c], 1e-12) << name;
    }
    // The 10 reference points, then the flange site (the tool frame's origin).
    for (int k = 0; k <= 10; ++k) {
      const Point& p = kPoints[k < 10 ? k : 9];
      const std::string name = k < 10 ? "ref_" + std::string(p.name) : std::string("flange");
      const int site = mj_name2id(m, mjOBJ_SITE, name.c_str());
      ASSERT_GE(site, 0) << name;
      const std::array<double, 3> w = literal_point(q, p.link, p.p);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(d->site_xpos[3 * site + c], w[c], 1e-12) << name;
    }
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}

}  // namespace
