// A real kill: `evade train` runs as a child process, is killed with SIGKILL some metrics rows
// after a periodic checkpoint, and is resumed by a fresh `evade train --resume`. Every output
// (checkpoint.bin: networks, targets, optimisers, alpha, normaliser, RNGs, replay buffer and
// environments; networks.bin; metrics.csv; policy.safetensors; snapshots/) must equal an
// uninterrupted run's bit for bit, wall-clock fields aside. The RNGs and the environments in
// checkpoint.bin are compared by what they do: they are structs written whole, padding included,
// and padding bytes differ between two uninterrupted runs as well.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "common/binary_io.hpp"
#include "common/thread_pool.hpp"
#include "evade/runtime/benchmark_spec.hpp"
#include "evade_cli_test_util.hpp"
#include "sac/train_config.hpp"
#include "sim/rng.hpp"
#include "sim/vec_env.hpp"

namespace {

namespace fs = std::filesystem;

// Checkpoints every 800 steps, metrics rows every 200, 2 environments: the kill lands after the
// row at 1,000 steps, so the run resumes from 800 and drops the rows written after it.
constexpr long kCheckpointEvery = 800, kLogEvery = 200, kKillAfterRow = 1000, kTotal = 2400;

std::string tiny_config_json() {
  return "{\"name\": \"kill\", \"seed\": 5, \"dataset\": \"combined\", \"obs_layout\": \"paper\","
         " \"num_envs\": 2, \"total_steps\": " +
         std::to_string(kTotal) +
         ", \"hidden\": [16, 16], \"buffer_size\": 5000, \"learning_starts\": 400,"
         " \"batch_size\": 32, \"obs_norm\": true, \"threads\": 2, \"checkpoint_every\": " +
         std::to_string(kCheckpointEvery) + ", \"log_every\": " + std::to_string(kLogEvery) + "}";
}

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), {});
}

std::string read_text(const std::string& path) {
  const std::vector<uint8_t> b = read_bytes(path);
  return std::string(b.begin(), b.end());
}

// Offset of the step counter in checkpoint.bin / networks.bin: after the magic (u64), the kind
// (int) and the config string (u64 length + bytes); steps, updates, episodes and the wall time
// follow as 8-byte fields (Trainer::save_state).
size_t steps_offset(const std::vector<uint8_t>& ckpt) {
  uint64_t len = 0;
  if (ckpt.size() < 20) return 0;
  std::memcpy(&len, ckpt.data() + 12, sizeof len);
  return 20 + static_cast<size_t>(len);
}

long checkpoint_steps(const std::string& path) {
  const std::vector<uint8_t> b = read_bytes(path);
  const size_t at = steps_offset(b);
  long steps = -1;
  if (at == 0 || b.size() < at + 8) return -1;
  std::memcpy(&steps, b.data() + at, sizeof steps);
  return steps;
}

// The state with its one wall-clock field (accumulated training time) zeroed.
std::vector<uint8_t> state_without_wall_time(const std::string& path) {
  std::vector<uint8_t> b = read_bytes(path);
  const size_t wall = steps_offset(b) + 24;
  EXPECT_GT(b.size(), wall + 8) << path;
  if (b.size() > wall + 8) std::memset(b.data() + wall, 0, 8);
  return b;
}

// The environment options the trainer builds from its config (trainer.cpp, venv_options).
evade::VecEnvOptions venv_options(const evade::sac::TrainConfig& c) {
  evade::VecEnvOptions o;
  o.num_envs = c.num_envs;
  o.seed = c.seed;
  o.dataset = c.dataset;
  o.layout = c.obs_layout;
  o.env.reward = c.reward;
  o.env.obstacle = c.obstacle;
  return o;
}

// Compares the trainer state in front of the environments (bytes [0, end) of two checkpoints or
// networks files) byte for byte, with two exceptions: the wall time (zeroed by the caller), and
// the three RNGs after the counters (actions, replay sampling, policy noise; Trainer::save_state)
// which are compared by their next draws: written whole, their padding bytes after `has_spare_`
// hold whatever memory held (the sanitizer build's differ between identical runs).
void expect_same_trainer_state(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b,
                               size_t end, const std::string& what) {
  const size_t rngs = steps_offset(a) + 7 * 8;  // steps ... last_alpha: seven 8-byte fields
  const size_t after = rngs + 3 * sizeof(evade::Rng);
  ASSERT_TRUE(a.size() >= end && b.size() >= end && end > after) << what;
  EXPECT_TRUE(std::equal(a.begin(), a.begin() + rngs, b.begin())) << what << ": counters differ";
  for (int k = 0; k < 3; ++k) {
    evade::Rng ra(0), rb(0);
    std::memcpy(static_cast<void*>(&ra), a.data() + rngs + k * sizeof ra, sizeof ra);
    std::memcpy(static_cast<void*>(&rb), b.data() + rngs + k * sizeof rb, sizeof rb);
    for (int draw = 0; draw < 8; ++draw) {
      ASSERT_EQ(ra.normal(), rb.normal()) << what << ": RNG " << k;
      ASSERT_EQ(ra.next_u64(), rb.next_u64()) << what << ": RNG " << k;
    }
  }
  EXPECT_TRUE(std::equal(a.begin() + after, a.begin() + end, b.begin() + after))
      << what << ": differs after the RNGs (networks, optimisers, normaliser, replay buffer)";
}

// Compares two final checkpoints: the trainer state as above, then the environments (the last
// section) by loading both and stepping them side by side with the same actions until every
// episode has ended and restarted.
void expect_same_checkpoint(const std::string& a_path, const std::string& b_path) {
  using namespace evade;
  const sac::TrainConfig c = sac::parse_train_config(tiny_config_json(), "tiny config");
  const std::shared_ptr<const SimModel> model = SimModel::load();
  ThreadPool pool(1);
  VecEnv probe(model, venv_options(c), &pool);
  BinaryWriter w;
  probe.save(&w);
  const size_t env_bytes = w.bytes().size();
  const std::vector<uint8_t> a = state_without_wall_time(a_path),
                             b = state_without_wall_time(b_path);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), env_bytes);
  const size_t head = a.size() - env_bytes;
  expect_same_trainer_state(a, b, head, "checkpoint.bin");
  VecEnv ea(model, venv_options(c), &pool), eb(model, venv_options(c), &pool);
  BinaryReader ra(a.data() + head, env_bytes, a_path), rb(b.data() + head, env_bytes, b_path);
  ea.load(&ra);
  eb.load(&rb);
  ASSERT_TRUE(ra.at_end() && rb.at_end());
  const int n = ea.size(), d = ea.obs_dim();
  Rng rng(99);
  std::vector<float> act(static_cast<size_t>(n) * 6);
  for (int step = 0; step < spec::kMaxSteps + 10; ++step) {
    ASSERT_EQ(std::memcmp(ea.observations(), eb.observations(), sizeof(float) * n * d), 0)
        << "environments differ at step " << step;
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(ea.env(i).steps(), eb.env(i).steps());
      ASSERT_EQ(ea.env(i).episode().noise_seed, eb.env(i).episode().noise_seed);
    }
    for (float& x : act) x = static_cast<float>(rng.uniform(-1, 1));
    ea.step(act.data());
    eb.step(act.data());
    ASSERT_EQ(std::memcmp(ea.rewards(), eb.rewards(), sizeof(float) * n), 0) << step;
    ASSERT_EQ(std::memcmp(ea.dones(), eb.dones(), n), 0) << step;
  }
}

// metrics.csv without its timing columns (wall_time_s, steps_per_s), and the steps of its rows.
std::string metrics_without_time(const std::string& path, std::vector<long>* steps = nullptr) {
  std::ifstream f(path);
  std::string line, out;
  bool header = true;
  while (std::getline(f, line)) {
    std::vector<std::string> cols;
    for (size_t start = 0;;) {
      const size_t c = line.find(',', start);
      cols.push_back(line.substr(start, c - start));
      if (c == std::string::npos) break;
      start = c + 1;
    }
    for (size_t i = 0; i < cols.size(); ++i)
      if (i != 3 && i != 4) out += cols[i] + ",";
    out += "\n";
    if (!header && steps) steps->push_back(std::stol(cols[0]));
    header = false;
  }
  return out;
}

// The step of the last complete row of a metrics.csv being written (0 if none yet).
long last_complete_row(const std::string& path) {
  const std::string text = read_text(path);
  const size_t end = text.rfind('\n');
  if (end == std::string::npos || end == 0) return 0;
  const size_t start = text.rfind('\n', end - 1);
  const std::string row = text.substr(start == std::string::npos ? 0 : start + 1);
  return row.empty() || row[0] < '0' || row[0] > '9' ? 0 : std::stol(row);
}

// Starts `evade train --config CFG --out DIR` and SIGKILLs it once metrics.csv holds a row at
// kKillAfterRow steps or more. Returns false if the child ended by itself first.
bool train_and_kill(const std::string& cfg, const std::string& dir, const std::string& log) {
  const std::string evade = std::string(EVADE_BIN_DIR) + "/evade";
  const pid_t pid = fork();
  if (pid == 0) {
    std::FILE* out = std::freopen(log.c_str(), "w", stderr);
    if (out == nullptr || dup2(fileno(stderr), 1) < 0) _exit(126);
    execl(evade.c_str(), evade.c_str(), "train", "--config", cfg.c_str(), "--out", dir.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  if (pid < 0) return false;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (last_complete_row(dir + "/metrics.csv") >= kKillAfterRow) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

std::vector<std::string> snapshot_names(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir + "/snapshots"))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(TrainKill, SigkilledRunResumedInAFreshProcessEqualsUninterruptedRun) {
  const std::string root = testing::TempDir() + "/evade_kill_test";
  fs::remove_all(root);
  fs::create_directories(root);
  const std::string cfg = root + "/tiny.json";
  std::ofstream(cfg) << tiny_config_json();

  const evade_test::CommandResult straight =
      evade_test::run_evade("train --config " + cfg + " --out " + root + "/straight");
  ASSERT_EQ(straight.status, 0) << straight.out;

  // The kill has to land between the row at 1,000 steps and the checkpoint at 1,600 (300 vector
  // steps later); a machine too busy to see the row in time gets two more tries.
  const std::string killed = root + "/killed";
  bool landed = false;
  for (int attempt = 0; attempt < 3 && !landed; ++attempt) {
    fs::remove_all(killed);
    ASSERT_TRUE(train_and_kill(cfg, killed, root + "/killed.log"))
        << "the run ended before the kill:\n"
        << read_text(root + "/killed.log");
    landed = checkpoint_steps(killed + "/checkpoint.bin") == kCheckpointEvery;
    if (!landed) std::printf("attempt %d: the kill came after a later checkpoint\n", attempt + 1);
  }
  ASSERT_TRUE(landed) << "never killed between the first and second periodic checkpoints";
  std::vector<long> rows_at_kill;
  metrics_without_time(killed + "/metrics.csv", &rows_at_kill);
  ASSERT_FALSE(rows_at_kill.empty());
  EXPECT_GT(rows_at_kill.back(), kCheckpointEvery) << "no rows after the checkpoint to drop";
  std::printf("killed with metrics rows up to %ld steps, checkpoint at %ld\n", rows_at_kill.back(),
              kCheckpointEvery);

  const evade_test::CommandResult resumed = evade_test::run_evade("train --resume " + killed);
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("resume: " + killed + "/checkpoint.bin at 800 steps"),
            std::string::npos)
      << resumed.out;

  const std::string a = root + "/straight", b = killed;
  EXPECT_EQ(checkpoint_steps(b + "/checkpoint.bin"), kTotal);
  expect_same_checkpoint(a + "/checkpoint.bin", b + "/checkpoint.bin");
  const std::vector<uint8_t> na = state_without_wall_time(a + "/networks.bin"),
                             nb = state_without_wall_time(b + "/networks.bin");
  ASSERT_EQ(na.size(), nb.size());
  expect_same_trainer_state(na, nb, na.size(), "networks.bin");
  std::vector<long> rows;
  EXPECT_EQ(metrics_without_time(a + "/metrics.csv"),
            metrics_without_time(b + "/metrics.csv", &rows));
  EXPECT_EQ(rows.size(), static_cast<size_t>(kTotal / kLogEvery));
  EXPECT_TRUE(read_bytes(a + "/policy.safetensors") == read_bytes(b + "/policy.safetensors"))
      << "policy.safetensors differs";
  ASSERT_EQ(snapshot_names(a), snapshot_names(b));
  for (const std::string& name : snapshot_names(a))
    EXPECT_TRUE(read_bytes(a + "/snapshots/" + name) == read_bytes(b + "/snapshots/" + name))
        << name;
  EXPECT_EQ(snapshot_names(a).size(), static_cast<size_t>(kTotal / kCheckpointEvery));
}

}  // namespace
