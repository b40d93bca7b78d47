// The `evade` command line: fk output and its bad-input handling.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "evade/build_info.hpp"
#include "evade/runtime/kinematics.hpp"
#include "evade_cli_test_util.hpp"
#include "sac/bf16_matmul.hpp"

namespace {

using evade_test::CommandResult;

CommandResult run(const std::string& args) {
  return evade_test::run_evade(args);
}

TEST(CliFk, JsonMatchesLibrary) {
  const CommandResult r = run("fk --q 0.1,-1.2,1.3,-0.4,0.5,0.6 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const double q[6] = {0.1, -1.2, 1.3, -0.4, 0.5, 0.6};
  evade::FkResult<double> fk;
  evade::forward_kinematics(q, &fk);
  ASSERT_EQ(j["ee"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["ee"][0].get<double>(), fk.frame[6].p.x);
  EXPECT_DOUBLE_EQ(j["ee"][1].get<double>(), fk.frame[6].p.y);
  EXPECT_DOUBLE_EQ(j["ee"][2].get<double>(), fk.frame[6].p.z);
  ASSERT_EQ(j["points"].size(), 10u);
  for (int k = 0; k < 10; ++k) {
    EXPECT_DOUBLE_EQ(j["points"][k][0].get<double>(), fk.points[k].x);
    EXPECT_DOUBLE_EQ(j["points"][k][2].get<double>(), fk.points[k].z);
  }
}

TEST(CliVersion, PrintsTheCommitTheBinaryWasBuiltFrom) {
  const CommandResult r = run("--version");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string commit = evade::build_info::kGitCommit;
  EXPECT_EQ(r.out, "evade " + (commit.empty() ? std::string("(unknown commit)") : commit) + "\n");
}

TEST(CliFk, BadInputExitsNonZeroWithMessage) {
  struct Case {
    const char* args;
    const char* message;
  };
  const Case cases[] = {
      {"fk --q 1,2,3 --json", "expected 6"},
      {"fk --q 1,2,3,4,5,6,7", "expected 6"},
      {"fk --q 1,2,abc,4,5,6", "'abc' is not a number"},
      {"fk --q 1,2,nan,4,5,6", "'nan' is not finite"},
      {"fk --q 1,2,inf,4,5,6", "'inf' is not finite"},
      {"fk --q 1,,3,4,5,6", "empty value"},
      {"fk", "--q"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run(c.args);
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << " -> " << r.out;
  }
}

}  // namespace

namespace {

TEST(CliEval, BadInputExitsNonZeroWithMessage) {
  struct Case {
    const char* args;
    const char* message;
  };
  const Case cases[] = {
      {"eval --controller scripted --dataset 4d", "unknown dataset '4d'"},
      {"eval --controller scripted --dataset 1d --seeds 0", "--seeds: must be >= 1, got 0"},
      {"eval --controller scripted --dataset 1d --episodes -5", "--episodes: must be >= 1, got -5"},
      {"eval --controller scripted --dataset 1d --threads 0", "--threads: must be >= 1"},
      {"eval --controller warp --dataset 1d", "unknown controller kind 'warp'"},
      {"eval --controller scripted:x --dataset 1d", "takes no argument"},
      {"eval --dataset 1d", "--controller"},
      {"eval --controller scripted --dataset 1d --faults gremlins",
       "--faults: unknown fault kind 'gremlins' (known: policy-nan, policy-range, "
       "obstacle-stale, obstacle-frozen, joints-stale, joints-frozen)"},
      {"eval --controller scripted --dataset 1d --faults policy-nan:0", "RATE must be in (0, 100]"},
      {"eval --controller scripted --dataset 1d --faults policy-nan:1:2.5",
       "CYCLES must be an integer in [1, 1500]"},
      {"eval --controller scripted --dataset 1d --faults policy-nan,policy-nan", "given twice"},
      {"eval --controller firmware:M,P --dataset 1d --faults policy-nan",
       "not supported for firmware: controllers"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run(c.args);
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << " -> " << r.out;
  }
}

// update_precision "bf16" where oneDNN has no bf16 matmul (here oneDNN held to AVX2 by its
// DNNL_MAX_CPU_ISA, as on a CPU without AVX-512) is refused before the run directory exists,
// with the way out in the message.
TEST(CliTrain, Bf16WithoutABf16MatmulIsRefusedBeforeTheRunStarts) {
  const std::string dir = testing::TempDir() + "/evade_bf16_refused";
  const std::string cfg = dir + ".json";
  std::filesystem::remove_all(dir);
  {
    std::ofstream f(cfg);
    f << R"({"name": "bf16", "num_envs": 2, "total_steps": 400, "hidden": [16, 16],
             "buffer_size": 1000, "learning_starts": 100, "batch_size": 32, "threads": 1,
             "update_precision": "bf16"})";
  }
  setenv("DNNL_MAX_CPU_ISA", "AVX2", 1);  // the child inherits it
  const CommandResult r = run("train --config " + cfg + " --out " + dir);
  unsetenv("DNNL_MAX_CPU_ISA");
  EXPECT_EQ(r.status, 2) << r.out;
  const char* message = evade::sac::bf16_matmul_built() ? "oneDNN has no bf16 matmul on this CPU"
                                                        : "needs oneDNN, and this build has none";
  EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("update_precision"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(CliFitApf, BadWarmStartsExitNonZeroWithMessageAndNoFile) {
  const std::string out = testing::TempDir() + "/evade_fit_apf_never_written.json";
  std::remove(out.c_str());
  struct Case {
    std::string args;
    const char* message;
  };
  const Case cases[] = {
      {"fit-apf --dataset 2d --budget 1 --warm-start models/apf_1d.json --warm-start "
       "models/apf_3d.json --out " +
           out,
       "--warm-start: 2 files exceed --budget 1"},
      {"fit-apf --dataset 2d --warm-start /nonexistent/apf.json --out " + out,
       "/nonexistent/apf.json"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run(c.args);
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << " -> " << r.out;
  }
  std::FILE* f = std::fopen(out.c_str(), "r");
  EXPECT_EQ(f, nullptr);
  if (f) std::fclose(f);
}

TEST(CliEval, JsonReportHasTheDocumentedLayout) {
  const std::string path = testing::TempDir() + "/evade_eval_report.json";
  const CommandResult r =
      run("eval --controller scripted --dataset 2d --seeds 2 --episodes 5 --json " + path);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("Success Rate (%)"), std::string::npos);
  FILE* f = std::fopen(path.c_str(), "r");
  ASSERT_NE(f, nullptr);
  const auto j = nlohmann::json::parse(f);
  std::fclose(f);
  EXPECT_EQ(j["benchmark_version"], 2);
  for (const char* key : {"success", "collision", "collision_moving", "collision_standstill",
                          "failure", "episode_length"}) {
    ASSERT_TRUE(j["summary"].contains(key)) << key;
    EXPECT_TRUE(j["summary"][key].contains("mean"));
    EXPECT_TRUE(j["summary"][key].contains("std"));
    for (const auto& seed : j["seeds"]) EXPECT_TRUE(seed.contains(key)) << key;
  }
  EXPECT_NEAR(j["summary"]["collision"]["mean"].get<double>(),
              j["summary"]["collision_moving"]["mean"].get<double>() +
                  j["summary"]["collision_standstill"]["mean"].get<double>(),
              1e-9);
  EXPECT_EQ(j["seeds"].size(), 2u);
  ASSERT_EQ(j["episodes"].size(), 10u);
  const auto& e = j["episodes"][0];
  for (const char* key : {"outcome", "type", "steps", "min_clearance"})
    EXPECT_TRUE(e.contains(key)) << key;
  // The scripted servo collides in most 2D episodes: each collision carries its contact report.
  int contacts = 0;
  for (const auto& ep : j["episodes"]) {
    const bool collided = ep["outcome"].get<std::string>().rfind("collision", 0) == 0;
    EXPECT_EQ(ep.contains("contact"), collided);
    if (!collided) continue;
    ++contacts;
    for (const char* key : {"kind", "geometry", "time", "step", "substep", "depth", "point",
                            "robot_speed", "relative_speed", "moving"})
      EXPECT_TRUE(ep["contact"].contains(key)) << key;
  }
  EXPECT_GT(contacts, 0);
  const double sum = j["summary"]["success"]["mean"].get<double>() +
                     j["summary"]["collision"]["mean"].get<double>() +
                     j["summary"]["failure"]["mean"].get<double>();
  EXPECT_NEAR(sum, 100.0, 1e-9);
}

// --faults: the JSON names each kind with its activity, and a detectable fault reaches the
// supervisor (NaN policy output: rule 6 hands control to the APF).
TEST(CliEval, FaultsAreReportedAndReachTheSupervisor) {
  const std::string path = testing::TempDir() + "/evade_eval_faults.json";
  const std::string models = std::string(EVADE_SOURCE_DIR) + "/models/";
  const CommandResult r =
      run("eval --controller policy+apf:" + models + "policy.safetensors," + models +
          "apf_combined.json --dataset 2d --seeds 1 --episodes 20 --faults policy-nan:5:10 "
          "--json " +
          path);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("Faults active: policy-nan"), std::string::npos) << r.out;
  FILE* f = std::fopen(path.c_str(), "r");
  ASSERT_NE(f, nullptr);
  const auto j = nlohmann::json::parse(f);
  std::fclose(f);
  ASSERT_TRUE(j["faults"].contains("policy-nan"));
  EXPECT_EQ(j["faults"]["policy-nan"]["burst_cycles"], 10);
  EXPECT_GT(j["faults"]["policy-nan"]["active_cycles"].get<long long>(), 0);
  EXPECT_GT(j["supervisor"]["reason"]["policy-non-finite"]["cycles"].get<long long>(), 0);
}

// --perception (issue 15): bad profiles exit 2 listing what is valid; the JSON records the profile.
TEST(CliEval, PerceptionProfiles) {
  for (const char* bad : {"webcam", "latency=-0.02", "rate=200", "dropout=1", "dropout=-0.5"}) {
    const CommandResult r = run(
        std::string("eval --controller zero --dataset 1d --seeds 1 --episodes 1 --perception ") +
        bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("valid: a profile (ideal, camera, degraded)"), std::string::npos) << r.out;
  }
  const std::string path = testing::TempDir() + "/evade_eval_camera.json";
  const CommandResult r = run(
      "eval --controller scripted --dataset 1d --seeds 1 --episodes 3 --perception camera --json " +
      path);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("perception camera"), std::string::npos) << r.out;
  FILE* f = std::fopen(path.c_str(), "r");
  ASSERT_NE(f, nullptr);
  const auto j = nlohmann::json::parse(f);
  std::fclose(f);
  EXPECT_EQ(j["perception"]["spec"], "camera");
  EXPECT_EQ(j["perception"]["rate_hz"], 30.0);
  EXPECT_EQ(j["perception"]["latency_s"], 0.04);
  EXPECT_EQ(j["nonfinite_commands"], 0);
}

// evade stress: every cell of the grid and the stress ranges in the JSON, bad input exits 2
// before any work, no JSON left behind.
TEST(CliStress, GridJsonAndBadInput) {
  const std::string path = testing::TempDir() + "/evade_stress.json";
  std::remove(path.c_str());
  const CommandResult bad = run("stress --controller nonsense --json " + path);
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("--controller"), std::string::npos) << bad.out;
  std::FILE* none = std::fopen(path.c_str(), "r");
  EXPECT_EQ(none, nullptr);
  if (none) std::fclose(none);
  const CommandResult r =
      run("stress --controller zero --dataset 1d --seeds 1 --episodes 1 --json " + path);
  ASSERT_EQ(r.status, 0) << r.out;
  FILE* f = std::fopen(path.c_str(), "r");
  ASSERT_NE(f, nullptr);
  const auto j = nlohmann::json::parse(f);
  std::fclose(f);
  ASSERT_EQ(j["cells"].size(), 5u * 3u * 2u + 3u);
  int stress = 0;
  for (const auto& c : j["cells"]) {
    for (const char* key : {"success", "collision", "collision_moving", "failure"})
      EXPECT_TRUE(c[key].contains("mean")) << key;
    if (c["ranges"] == "stress") {
      ++stress;
      EXPECT_EQ(c["stress_ranges"]["speed_scale"], 1.25);
      EXPECT_EQ(c["stress_ranges"]["radius_max"], 0.10);
    }
  }
  EXPECT_EQ(stress, 3);
  EXPECT_EQ(j["cells"][8]["perception"]["latency_s"], 0.08);  // rate 30, latency 80 ms
  EXPECT_EQ(j["cells"][8]["perception"]["rate_hz"], 30.0);
}

}  // namespace
