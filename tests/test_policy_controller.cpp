// `evade eval --controller policy:FILE`: the PolicyController (reference evaluator) gives the
// generated controller_step's bits, refuses unusable files clearly, and runs in the evaluator.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "codegen_test_util.hpp"
#include "controllers/controller.hpp"
#include "controllers/filter_controller.hpp"
#include "controllers/policy_controller.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade_shipped_policy.hpp"
#include "evade_shipped_policy_filtered.hpp"
#include "evade_shipped_policy_fma.hpp"
#include "evade_shipped_policy_int8.hpp"
#include "quiet_scene_inputs.hpp"

namespace {

const std::string kShipped = EVADE_SOURCE_DIR "/models/policy.safetensors";
const std::string kPaperLayoutModel =
    EVADE_SOURCE_DIR "/models/checkpoints/paper_clip_d2/policy_best_validation.safetensors";

// Steps the controller of `spec` and a generated controller_step (step, on a state from
// new_state) on the same random raw inputs; returns how many of the 600 cycles differ in any bit.
template <class State>
int cycles_differing_from_generated(const std::string& spec, void (*reset)(State*),
                                    void (*step)(const evade::RawInputs&, State*, float*)) {
  const evade::ControllerFactory factory = evade::make_controller_factory(spec);
  std::unique_ptr<evade::Controller> controller = factory();
  auto* policy = dynamic_cast<evade::PolicyController*>(controller.get());
  EXPECT_NE(policy, nullptr);
  if (policy == nullptr) return -1;
  auto state = std::make_unique<State>();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int differing = 0;
  for (int episode = 0; episode < 3; ++episode) {
    controller->reset();
    reset(state.get());
    evade::RawInputs in{};
    for (float& q : in.q) q = 1.5f * u(rng);
    for (int a = 0; a < 3; ++a) {
      in.target[a] = 0.5f * u(rng);
      in.obstacle_centre[a] = 0.5f * u(rng);
    }
    in.obstacle_radius = 0.05f;
    for (int k = 0; k < 200; ++k) {
      for (float& q : in.q) q += 0.01f * u(rng);
      double qdot[6];
      float expected[6];
      controller->step(in, qdot);
      step(in, state.get(), expected);
      bool same = std::memcmp(policy->last_qdot(), expected, sizeof expected) == 0;
      for (int j = 0; j < 6; ++j) same = same && qdot[j] == static_cast<double>(expected[j]);
      if (!same) ++differing;
    }
  }
  return differing;
}

TEST(PolicyController, MatchesTheGeneratedControllerStep) {
  EXPECT_EQ(cycles_differing_from_generated("policy:" + kShipped, evade_shipped_policy::reset,
                                            evade_shipped_policy::controller_step),
            0);
  EXPECT_EQ(cycles_differing_from_generated("policy:" + kShipped + ",arithmetic=strict",
                                            evade_shipped_policy::reset,
                                            evade_shipped_policy::controller_step),
            0);
}

// policy:MODEL,arithmetic=fma = the code generated with --arithmetic fma, and not the strict code
// (the two arithmetics round differently, so the comparison can fail).
TEST(PolicyController, FmaOptionMatchesTheGeneratedFmaControllerStep) {
  EXPECT_EQ(cycles_differing_from_generated("policy:" + kShipped + ",arithmetic=fma",
                                            evade_shipped_policy_fma::reset,
                                            evade_shipped_policy_fma::controller_step),
            0);
  EXPECT_GT(cycles_differing_from_generated("policy:" + kShipped + ",arithmetic=fma",
                                            evade_shipped_policy::reset,
                                            evade_shipped_policy::controller_step),
            0);
}

// `evade eval --controller policy:models/policy_int8.safetensors` = the generated int8 code (int8
// tables and scales, dequantized in the kernel) bit for bit, and not the float model's code.
TEST(PolicyController, Int8ModelMatchesTheGeneratedInt8ControllerStep) {
  const std::string int8 = EVADE_SOURCE_DIR "/models/policy_int8.safetensors";
  EXPECT_EQ(cycles_differing_from_generated("policy:" + int8, evade_shipped_policy_int8::reset,
                                            evade_shipped_policy_int8::controller_step),
            0);
  EXPECT_GT(cycles_differing_from_generated("policy:" + int8, evade_shipped_policy::reset,
                                            evade_shipped_policy::controller_step),
            0);
}

// One bad sample must not disable the policy: a NaN joint angle gives NaN commands for that
// cycle only (the previous action is remembered as 0, not NaN); a NaN obstacle centre for as long
// as it is in the velocity window. Reference evaluator and generated code alike.
TEST(PolicyController, RecoversFromOneNonFiniteSample) {
  const evade::ControllerFactory factory = evade::make_controller_factory("policy:" + kShipped);
  std::unique_ptr<evade::Controller> controller = factory();
  auto state = std::make_unique<evade_shipped_policy::State>();
  for (int bad_field = 0; bad_field < 2; ++bad_field) {
    controller->reset();
    evade_shipped_policy::reset(state.get());
    const evade::RawInputs in = evade_test::quiet_scene_inputs();
    int non_finite_cycles = 0;
    for (int k = 0; k < 40; ++k) {
      evade::RawInputs now = in;
      if (k == 10 && bad_field == 0) now.q[2] = std::numeric_limits<float>::quiet_NaN();
      if (k == 10 && bad_field == 1)
        now.obstacle_centre[1] = std::numeric_limits<float>::quiet_NaN();
      double qdot[6];
      float generated[6];
      controller->step(now, qdot);
      evade_shipped_policy::controller_step(now, state.get(), generated);
      bool finite = true;
      for (int j = 0; j < 6; ++j) {
        finite = finite && std::isfinite(qdot[j]);
        EXPECT_EQ(
            std::memcmp(&generated[j],
                        &dynamic_cast<evade::PolicyController*>(controller.get())->last_qdot()[j],
                        sizeof(float)),
            0);
      }
      if (!finite) {
        ++non_finite_cycles;
        EXPECT_GE(k, 10);
      }
    }
    EXPECT_EQ(non_finite_cycles, bad_field == 0 ? 1 : evade::kVelocityWindow) << bad_field;
  }
}

// `evade eval --controller policy+filter:MODEL,models/safety_filter.json` (FilterController
// around PolicyController) = the generated code with --safety-filter, bit for bit, on episodes
// where an obstacle flies at the arm (the filter acts) and the arm follows the commands.
TEST(PolicyController, FilteredMatchesTheGeneratedFilteredControllerStep) {
  const evade::ControllerFactory factory = evade::make_controller_factory(
      "policy+filter:" + kShipped + "," + EVADE_SOURCE_DIR + "/models/safety_filter.json");
  std::unique_ptr<evade::Controller> controller = factory();
  auto* filter = dynamic_cast<evade::FilterController*>(controller.get());
  ASSERT_NE(filter, nullptr);
  auto* state = new evade_shipped_policy_filtered::State;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int differing = 0, acted = 0;
  for (int episode = 0; episode < 4; ++episode) {
    controller->reset();
    evade_shipped_policy_filtered::reset(state);
    evade::RawInputs in{};
    const float start[6] = {2.54f, -1.57f, 1.57f, -1.57f, -1.57f, 0.0f};
    for (int j = 0; j < 6; ++j) in.q[j] = start[j] + 0.2f * u(rng);
    evade::FkResult<float> fk;
    evade::forward_kinematics(in.q, &fk);
    const evade::Vec3<float> aim = fk.points[evade::ur5e::kNumReferencePoints - 1];
    float dir[3];
    for (float& d : dir) d = u(rng);
    for (int a = 0; a < 3; ++a) in.target[a] = 0.5f * u(rng);
    in.obstacle_radius = 0.06f;
    for (int k = 0; k < 120; ++k) {
      const float s = 0.6f - 0.015f * static_cast<float>(k);
      in.obstacle_centre[0] = aim.x + s * dir[0];
      in.obstacle_centre[1] = aim.y + s * dir[1];
      in.obstacle_centre[2] = aim.z + s * dir[2];
      double qdot[6];
      float expected[6];
      controller->step(in, qdot);
      evade_shipped_policy_filtered::controller_step(in, state, expected);
      for (int j = 0; j < 6; ++j)
        if (qdot[j] != static_cast<double>(expected[j])) ++differing;
      if (filter->last_output().flags != state->filter_out.flags) ++differing;
      acted += filter->last_output().acted && !(filter->last_output().flags & evade::kSfStop);
      for (int j = 0; j < 6; ++j) in.q[j] = in.q[j] + expected[j] * 0.01f;
    }
  }
  delete state;
  EXPECT_EQ(differing, 0);
  EXPECT_GT(acted, 0);
}

TEST(PolicyController, RefusesUnusableModelFiles) {
  codegen_test::ScratchDir dir;
  const std::string truncated = dir.file("t.safetensors");
  codegen_test::write_bytes(truncated, {8, 0, 0, 0, 0, 0, 0, 0, '{'});
  const struct {
    std::string spec;
    const char* message;
  } cases[] = {
      {"policy", "needs a model file"},
      {"policy:", "needs a model file"},
      {"policy:" + dir.file("absent.safetensors"), "cannot open"},
      {"policy:" + truncated, "truncated"},
      {"policy:" + dir.path(), "not a regular file"},
      {"policy:" + kShipped + ",arithmetic=fast", "arithmetic 'fast' is not strict or fma"},
      {"policy:" + kShipped + ",arithmetic=", "arithmetic '' is not strict or fma"},
      {"policy:" + kShipped + ",latency=on", "unknown option 'latency=on'"},
      {"policy:" + kShipped + ",", "unknown option ''"},
      {"policy:" + kPaperLayoutModel + ",latency_comp=on",
       "latency_comp=on needs a model of layout rich"},
  };
  for (const auto& c : cases) {
    try {
      evade::make_controller_factory(c.spec);
      ADD_FAILURE() << c.spec << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos)
          << c.spec << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("controller 'policy'"), std::string::npos) << e.what();
    }
  }
}

TEST(PolicyController, EvadeEvalRunsTheShippedModel) {
  codegen_test::ScratchDir dir;
  const codegen_test::RunResult r =
      codegen_test::run(std::string(EVADE_BIN_DIR) + "/evade eval --controller policy:" + kShipped +
                            " --dataset 1d --seeds 1 --episodes 3 --threads 1",
                        dir.file("log.txt"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Success Rate"), std::string::npos) << r.output;
  const codegen_test::RunResult bad = codegen_test::run(
      std::string(EVADE_BIN_DIR) + "/evade eval --controller policy:" + dir.file("absent") +
          " --dataset 1d",
      dir.file("log.txt"));
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("cannot open"), std::string::npos) << bad.output;
}

}  // namespace
