// evade-firmware-record: records the raw HAL inputs of a host SIL episode for the on-target
// replay (firmware/replay/), with the hash of the firmware's outputs on them.
//
//   evade-firmware-record --apf PARAMS.json --planning-filter PARAMS.json
//       --out firmware_recording.hpp [--dataset 2d] [--cycles 200] [--clearance 0.1] [--hold 10]
//
// The episode is the first of the evaluation seed, among the first 50, in which the APF fallback
// takes over at least once within the first --cycles cycles (so the replay exercises policy and
// APF); then a fault segment is appended: the last inputs held, with a NaN joint, a stale
// obstacle stamp, an infinite radius, a target outside the box and a joint stamp from the
// future, each for 2 cycles and each followed by 6 good cycles (stop, recovery, policy again).
// --planning-filter: the safety filter parameters of the replay's planning pass (planner 1,
// models/safety_filter_planning.json), written into the header as planning_filter_config().
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <vector>

#include "controllers/firmware_controller.hpp"
#include "evade/codegen/emit_sources.hpp"
#include "evade/codegen/safety_filter_params.hpp"
#include "evade/firmware/output_hash.hpp"
#include "recording_layout.hpp"
#include "sim/obstacle_motion.hpp"
#include "sim/reach_env.hpp"
#include "sim/task_sampler.hpp"

namespace {

using namespace evade;
using namespace evade::firmware;
namespace rec = evade::firmware::recording;

uint32_t bits(float v) {
  uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

struct Recorder {
  FirmwareConfig config;
  FirmwareState state;
  std::vector<std::vector<uint32_t>> cycles;
  uint64_t hash = kFnvOffset;
  uint32_t source_count[kNumSupervisorSources] = {};

  // One cycle through the real firmware_cycle with a HAL that returns `in`.
  const CycleOutput& run(const CycleInputs& in) {
    struct Hal {
      const CycleInputs& in;
      uint32_t now_us() { return in.now_us; }
      uint32_t timer_ticks() { return 0; }
      void read_joints(JointSample* s) { *s = in.joints; }
      void read_target(float t[3]) { std::memcpy(t, in.target, sizeof in.target); }
      void read_obstacle(ObstacleSample* s) { *s = in.obstacle; }
      void write_command(const float*) {}
    } hal{in};
    std::vector<uint32_t> w(rec::kWordsPerCycle);
    w[rec::kNow] = in.now_us;
    for (int j = 0; j < 6; ++j) w[rec::kJoints + j] = bits(in.joints.q[j]);
    w[rec::kJointStamp] = in.joints.stamp_us;
    for (int a = 0; a < 3; ++a) {
      w[rec::kTarget + a] = bits(in.target[a]);
      w[rec::kCentre + a] = bits(in.obstacle.centre[a]);
    }
    w[rec::kRadius] = bits(in.obstacle.radius);
    w[rec::kObstacleStamp] = in.obstacle.stamp_us;
    cycles.push_back(w);
    const CycleOutput& out = firmware_cycle(config, &state, hal);
    hash = hash_cycle_output(hash, out);
    ++source_count[static_cast<int>(out.source)];
    return out;
  }
};

CycleInputs fresh_inputs(const RawInputs& raw, uint32_t now_us) {
  CycleInputs in;
  in.now_us = now_us;
  std::memcpy(in.joints.q, raw.q, sizeof raw.q);
  in.joints.stamp_us = now_us;
  std::memcpy(in.target, raw.target, sizeof raw.target);
  std::memcpy(in.obstacle.centre, raw.obstacle_centre, sizeof raw.obstacle_centre);
  in.obstacle.radius = raw.obstacle_radius;
  in.obstacle.stamp_us = now_us;
  return in;
}

// Runs `cycles` cycles of episode `index` (fewer if it ends); returns the number of APF cycles.
int record_episode(Recorder* r, const std::shared_ptr<const SimModel>& model, Dataset dataset,
                   int index, int cycles, uint32_t* now_us) {
  ReachEnv env(model, EnvOptions{});
  Rng rng = episode_rng(spec::kEvalSeedBase, static_cast<uint64_t>(index));
  env.reset(sample_episode(dataset, rng));
  firmware_reset(r->config, &r->state);
  r->cycles.clear();
  r->hash = kFnvOffset;
  for (uint32_t& c : r->source_count) c = 0;
  for (int k = 0; k < cycles && env.outcome() == Outcome::kRunning; ++k) {
    *now_us = static_cast<uint32_t>(k) * 10000u;
    const CycleOutput& out = r->run(fresh_inputs(env.inputs(), *now_us));
    double qdot[6];
    for (int j = 0; j < 6; ++j) qdot[j] = out.qdot[j];
    env.step_velocity(qdot);
  }
  return static_cast<int>(r->source_count[static_cast<int>(SupervisorSource::kApf)]);
}

void append_faults(Recorder* r, uint32_t now_us) {
  std::vector<uint32_t> last = r->cycles.back();
  CycleInputs good;
  std::memcpy(&good.joints.q, &last[rec::kJoints], sizeof good.joints.q);
  std::memcpy(&good.target, &last[rec::kTarget], sizeof good.target);
  std::memcpy(&good.obstacle.centre, &last[rec::kCentre], sizeof good.obstacle.centre);
  std::memcpy(&good.obstacle.radius, &last[rec::kRadius], sizeof good.obstacle.radius);
  const float inf = std::numeric_limits<float>::infinity();
  for (int fault = 0; fault < 5; ++fault) {
    for (int k = 0; k < 8; ++k) {
      now_us += 10000u;
      CycleInputs in = good;
      in.now_us = in.joints.stamp_us = in.obstacle.stamp_us = now_us;
      if (k < 2) {
        if (fault == 0) in.joints.q[2] = std::numeric_limits<float>::quiet_NaN();
        if (fault == 1) in.obstacle.stamp_us = now_us - 40000u;
        if (fault == 2) in.obstacle.radius = inf;
        if (fault == 3) in.target[0] = 5.0f;
        if (fault == 4) in.joints.stamp_us = now_us + 5000u;
      }
      r->run(in);
    }
  }
}

void write_header(const Recorder& r, const SafetyFilterConfig& planning, const std::string& path,
                  const std::string& what) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  char buf[160];
  f << "// firmware_recording.hpp: raw HAL inputs of a host SIL episode for the on-target replay.\n"
    << "// Generated by evade-firmware-record at build time. Do not edit.\n// " << what << "\n"
    << "#pragma once\n\n#include <cstdint>\n\n#include \"evade/runtime/safety_filter.hpp\"\n"
    << "#include \"recording_layout.hpp\"\n\n"
    << "namespace evade {\nnamespace firmware {\nnamespace recording {\n\n"
    << "// The planning pass's safety filter parameters (--planning-filter).\n"
    << emit_filter_config(planning, "planning_filter_config")
    << "// FirmwareConfig: APF parameters (kApfParamInfo order) and the clearance rule, as bits.\n"
    << "constexpr uint32_t kApfParams[" << kApfNumParams << "] = {";
  for (int i = 0; i < kApfNumParams; ++i) {
    std::snprintf(buf, sizeof buf, "%s0x%08xu", i ? ", " : "",
                  bits(apf_param(r.config.supervisor.apf, i)));
    f << buf;
  }
  std::snprintf(buf, sizeof buf, "};\nconstexpr uint32_t kApfClearance = 0x%08xu;\n",
                bits(r.config.supervisor.apf_clearance));
  f << buf << "constexpr int kApfHoldCycles = " << r.config.supervisor.apf_hold_cycles << ";\n\n";
  std::snprintf(buf, sizeof buf, "constexpr uint64_t kSilHash = 0x%016llxull;\n",
                static_cast<unsigned long long>(r.hash));
  f << "// FNV-1a of every CycleOutput the host computed on these inputs, with the firmware's\n"
    << "// policy (content hash, arithmetic): another policy replays the inputs to other bits.\n"
    << buf << "constexpr char kSilPolicyContentHash[] = \"" << evade::firmware::policy::kContentHash
    << "\";\n"
    << "constexpr char kSilPolicyArithmetic[] = \""
    << policy_arithmetic_name(evade::firmware::policy::kArithmetic) << "\";\n\n"
    << "constexpr int kNumCycles = " << r.cycles.size() << ";\n"
    << "inline constexpr uint32_t kCycles[kNumCycles][kWordsPerCycle] = {\n";
  for (const std::vector<uint32_t>& w : r.cycles) {
    f << "    {";
    for (int i = 0; i < rec::kWordsPerCycle; ++i) {
      std::snprintf(buf, sizeof buf, "%s0x%08xu", i ? "," : "", w[static_cast<size_t>(i)]);
      f << buf;
    }
    f << "},\n";
  }
  f << "};\n\n}  // namespace recording\n}  // namespace firmware\n}  // namespace evade\n";
  if (!f.flush()) throw std::runtime_error("cannot write '" + path + "'");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"evade-firmware-record: a host SIL episode's HAL inputs for the on-target replay"};
  std::string apf, planning_params, out, dataset_name = "2d";
  int cycles = 200, hold = 10;
  double clearance = 0.1;
  app.add_option("--apf", apf, "APF parameter file")->required();
  app.add_option("--planning-filter", planning_params,
                 "safety filter parameter file of the replay's planning pass (planner 1)")
      ->required();
  app.add_option("--out", out, "header to write")->required();
  app.add_option("--dataset", dataset_name, "1d, 2d, 3d or combined");
  app.add_option("--cycles", cycles, "episode cycles to record")->check(CLI::Range(10, 1500));
  app.add_option("--clearance", clearance, "APF below this clearance [m]")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--hold", hold, "APF hold cycles")->check(CLI::Range(0, 1000));
  CLI11_PARSE(app, argc, argv);
  try {
    Dataset dataset;
    if (!parse_dataset(dataset_name, &dataset))
      throw std::invalid_argument("--dataset '" + dataset_name + "' is not 1d, 2d, 3d or combined");
    const SafetyFilterConfig planning = load_safety_filter_param_file(planning_params);
    if (planning.planner != 1)
      throw std::invalid_argument("--planning-filter '" + planning_params +
                                  "': params.planner is " + std::to_string(planning.planner) +
                                  ", the planning pass needs 1");
    auto recorder = std::make_unique<Recorder>();  // FirmwareState: ~4 KB
    recorder->config = firmware_config(apf, static_cast<float>(clearance), hold);
    const auto model = SimModel::load();
    uint32_t now_us = 0;
    int index = 0;
    for (; index < 50; ++index)
      if (record_episode(recorder.get(), model, dataset, index, cycles, &now_us) > 0) break;
    if (index == 50)
      throw std::runtime_error("no episode among the first 50 uses the APF within " +
                               std::to_string(cycles) + " cycles; raise --clearance");
    const size_t episode_cycles = recorder->cycles.size();
    append_faults(recorder.get(), now_us);
    char what[256];
    std::snprintf(what, sizeof what,
                  "dataset %s, seed %llu, episode %d: %zu cycles, then %zu fault-segment cycles; "
                  "policy %u, apf %u, stop %u",
                  dataset_name.c_str(), static_cast<unsigned long long>(spec::kEvalSeedBase), index,
                  episode_cycles, recorder->cycles.size() - episode_cycles,
                  recorder->source_count[0], recorder->source_count[1], recorder->source_count[2]);
    write_header(*recorder, planning, out, what);
    std::printf("evade-firmware-record: %s\n", what);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "evade-firmware-record: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
