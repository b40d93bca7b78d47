// SAC end to end: it learns a small control task, a killed-and-resumed run ends in exactly the
// state of an uninterrupted one, and the config reader refuses bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "evade/model_file/policy_model.hpp"
#include "eval/evaluator.hpp"
#include "sac/replay_buffer.hpp"
#include "sac/sac_agent.hpp"
#include "sac/trainer.hpp"

namespace {

using namespace evade;
using namespace evade::sac;

// Point mass in the plane: x' = x + 0.1 a, reward -|x'|, 50-step episodes from x ~ U(-1, 1)^2.
// A uniform random policy scores about -40 per episode, the optimum about -2.5. Returns the mean
// return of the last 40 episodes after 20,000 steps.
double point_mass_return(bool bf16_products) {
  SacOptions o;
  o.obs_dim = 2;
  o.act_dim = 2;
  o.hidden = {64, 64};
  o.target_entropy = -2;
  o.bf16_products = bf16_products;
  Rng init(1);
  SacAgent<float> agent(o, init);
  ReplayBuffer buffer(100000, 2, 2);
  Rng rng(2);
  float x[2];
  auto reset = [&] {
    x[0] = static_cast<float>(rng.uniform(-1, 1));
    x[1] = static_cast<float>(rng.uniform(-1, 1));
  };
  reset();
  int t = 0;
  double ret = 0, window = 0;
  int episodes = 0;
  double last_window_mean = -1e9;
  SacBatch<float> batch;
  Mat<float> e1(2, 64), e2(2, 64);
  const int kSteps = 20000;
  for (int step = 0; step < kSteps; ++step) {
    Mat<float> obs(2, 1), a(2, 1);
    obs << x[0], x[1];
    if (step < 1000) {
      a << static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1, 1));
    } else {
      Mat<float> n(2, 1);
      n << static_cast<float>(rng.normal()), static_cast<float>(rng.normal());
      ActorPass<float> p;
      agent.actor_forward(obs, n, &p);
      a = p.action;
    }
    const float nx[2] = {x[0] + 0.1f * a(0), x[1] + 0.1f * a(1)};
    const float r = -std::sqrt(nx[0] * nx[0] + nx[1] * nx[1]);
    buffer.add(x, a.data(), r, nx, false);
    x[0] = nx[0];
    x[1] = nx[1];
    ret += r;
    if (++t == 50) {
      window += ret;
      if (++episodes % 40 == 0) {
        last_window_mean = window / 40;
        window = 0;
      }
      ret = 0;
      t = 0;
      reset();
    }
    if (step >= 1000) {
      buffer.sample(64, rng, &batch);
      for (int k = 0; k < 128; ++k) {
        e1.data()[k] = static_cast<float>(rng.normal());
        e2.data()[k] = static_cast<float>(rng.normal());
      }
      agent.update(batch, e1, e2);
    }
  }
  std::printf("point mass%s: mean return of the last 40 episodes %.2f (random policy ~ -40)\n",
              bf16_products ? " (bf16 products)" : "", last_window_mean);
  return last_window_mean;
}

TEST(SacLearning, SolvesPointMassReaching) {
  // Measured -3.80 (AMD EPYC, -march=native): margin 6.2 here, and 30 above the random policy.
  EXPECT_GT(point_mass_return(false), -10.0);
}

// The same task with the update's products in bf16 (update_precision "bf16"): it still learns.
TEST(SacLearning, SolvesPointMassReachingWithBf16Products) {
  EXPECT_GT(point_mass_return(true), -10.0);  // measured -3.82 (AMD EPYC, fp32: -3.80)
}

TrainConfig tiny_config() {
  TrainConfig c;
  c.name = "tiny";
  c.seed = 5;
  c.num_envs = 2;
  c.total_steps = 2400;
  c.hidden = {16, 16};
  c.buffer_size = 5000;
  c.learning_starts = 400;
  c.batch_size = 32;
  c.checkpoint_every = 1000000;
  c.log_every = 200;
  c.threads = 2;
  c.obs_norm = true;
  return c;
}

std::vector<float> agent_bits(const SacAgent<float>& a) {
  std::vector<float> v;
  for (const Mlp<float>* net :
       {&a.actor_latent, &a.actor_head, &a.q1, &a.q2, &a.q1_target, &a.q2_target})
    for (const Linear<float>& l : net->layers) {
      v.insert(v.end(), l.W.data(), l.W.data() + l.W.size());
      v.insert(v.end(), l.b.data(), l.b.data() + l.b.size());
    }
  return v;
}

// metrics.csv without its timing columns (wall_time_s, steps_per_s).
std::string metrics_without_time(const std::string& path) {
  std::ifstream f(path);
  std::string line, out;
  while (std::getline(f, line)) {
    std::vector<std::string> cols;
    size_t start = 0;
    while (true) {
      const size_t c = line.find(',', start);
      cols.push_back(line.substr(start, c - start));
      if (c == std::string::npos) break;
      start = c + 1;
    }
    for (size_t i = 0; i < cols.size(); ++i)
      if (i != 3 && i != 4) out += cols[i] + ",";
    out += "\n";
  }
  return out;
}

// Trains c straight and killed at 1,200 steps then resumed, under root; expects the same bits.
void expect_resumed_run_equals_uninterrupted(const TrainConfig& c, const std::string& root) {
  std::filesystem::remove_all(root);
  auto model = SimModel::load();

  Trainer straight(c, root + "/straight", model);
  straight.run();

  {
    Trainer first(c, root + "/resumed", model);
    first.run([&] { return first.steps() >= 1200; });  // "kill": checkpoint and stop mid-run
    ASSERT_EQ(first.steps(), 1200);
  }
  Trainer second(c, root + "/resumed", model);
  second.resume();
  EXPECT_EQ(second.steps(), 1200);
  second.run();

  EXPECT_EQ(second.steps(), straight.steps());
  EXPECT_EQ(second.updates(), straight.updates());
  const std::vector<float> a = agent_bits(straight.agent()), b = agent_bits(second.agent());
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
  EXPECT_EQ(straight.agent().log_alpha, second.agent().log_alpha);
  EXPECT_EQ(metrics_without_time(root + "/straight/metrics.csv"),
            metrics_without_time(root + "/resumed/metrics.csv"));
  // The exported models are the same bits too.
  const PolicyModel pa = read_policy_model(root + "/straight/policy.safetensors");
  const PolicyModel pb = read_policy_model(root + "/resumed/policy.safetensors");
  EXPECT_EQ(pa.weights, pb.weights);
  EXPECT_EQ(pa.mu_w, pb.mu_w);
  EXPECT_EQ(pa.obs_mean, pb.obs_mean);
  EXPECT_TRUE(pa.has_obs_norm);
  // Every checkpoint's export is kept under snapshots/, named by step; the last is the final one.
  char last[64];
  std::snprintf(last, sizeof last, "/snapshots/policy_%09ld.safetensors", straight.steps());
  EXPECT_EQ(read_policy_model(root + "/straight" + last).weights, pa.weights);
  // The killed run checkpointed at 1,200 steps and at the end: two snapshots.
  int snapshots = 0;
  for (const auto& entry : std::filesystem::directory_iterator(root + "/resumed/snapshots"))
    snapshots += entry.path().extension() == ".safetensors";
  EXPECT_EQ(snapshots, 2);
  if (straight.filter()) {  // the filter's states and counters were checkpointed too
    ASSERT_NE(second.filter(), nullptr);
    EXPECT_EQ(second.filter()->cycles(), straight.filter()->cycles());
    EXPECT_EQ(second.filter()->acted(), straight.filter()->acted());
  }
}

TEST(SacTrainer, KilledAndResumedRunEqualsUninterruptedRun) {
  expect_resumed_run_equals_uninterrupted(tiny_config(), testing::TempDir() + "/evade_resume_test");
}

// bf16 products through the trainer: the checkpoint holds only fp32 state, so a resumed bf16
// run is the uninterrupted one bit for bit too, and it is not the fp32 run.
TEST(SacTrainer, KilledAndResumedBf16RunEqualsUninterruptedRun) {
  TrainConfig c = tiny_config();
  c.update_precision = "bf16";
  const std::string root = testing::TempDir() + "/evade_resume_bf16_test";
  expect_resumed_run_equals_uninterrupted(c, root);
  Trainer fp32(tiny_config(), root + "/fp32", SimModel::load());
  fp32.run();
  Trainer bf16(c, root + "/bf16", SimModel::load());
  bf16.run();
  EXPECT_TRUE(bf16.agent().q1.bf16());
  EXPECT_FALSE(fp32.agent().q1.bf16());
  EXPECT_NE(agent_bits(fp32.agent()), agent_bits(bf16.agent()));
}

// safety_filter: the planning filter between the actor and the environment. It acts (the
// obstacle sweeps through the target), so the run differs from one without it; a resumed run is
// still bit-identical; a bad parameter file is refused naming the config key.
TEST(SacTrainer, TheSafetyFilterInTheLoopActsAndResumesBitForBit) {
  TrainConfig c = tiny_config();
  c.safety_filter = std::string(EVADE_SOURCE_DIR) + "/models/safety_filter_planning.json";
  expect_resumed_run_equals_uninterrupted(c, testing::TempDir() + "/evade_filter_resume_test");

  const std::string root = testing::TempDir() + "/evade_filter_test";
  std::filesystem::remove_all(root);
  auto model = SimModel::load();
  c.total_steps = 1000;
  TrainConfig plain = c;
  plain.safety_filter.clear();
  Trainer with(c, root + "/with", model), without(plain, root + "/without", model);
  with.run();
  without.run();
  ASSERT_NE(with.filter(), nullptr);
  EXPECT_EQ(without.filter(), nullptr);
  EXPECT_EQ(with.filter()->cycles(), 1000);
  EXPECT_GT(with.filter()->acted(), 0);
  EXPECT_LT(with.filter()->acted(), with.filter()->cycles());
  EXPECT_NE(agent_bits(with.agent()), agent_bits(without.agent()));

  // safety_filter_penalty: the filter's change to the action costs reward, so the run differs.
  EXPECT_EQ(TrainingFilter::change(Mat<float>::Ones(6, 2), Mat<float>::Ones(6, 2), 1), 0.0);
  Mat<float> braked = Mat<float>::Ones(6, 2);
  braked.col(1).setZero();
  EXPECT_EQ(TrainingFilter::change(Mat<float>::Ones(6, 2), braked, 1), 1.0);
  EXPECT_EQ(TrainingFilter::change(Mat<float>::Ones(6, 2), braked, 0), 0.0);
  TrainConfig penalised = c;
  penalised.safety_filter_penalty = 50.0;
  Trainer pen(penalised, root + "/penalised", model);
  pen.run();
  EXPECT_NE(agent_bits(pen.agent()), agent_bits(with.agent()));

  TrainConfig bad = c;
  bad.safety_filter = root + "/missing.json";
  try {
    Trainer t(bad, root + "/bad", model);
    FAIL() << "a missing safety filter file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("config 'safety_filter'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing.json"), std::string::npos) << e.what();
  }
}

TEST(SacTrainer, SameSeedSameRun) {
  const std::string root = testing::TempDir() + "/evade_seed_test";
  std::filesystem::remove_all(root);
  auto model = SimModel::load();
  TrainConfig c = tiny_config();
  c.total_steps = 1000;
  Trainer a(c, root + "/a", model), b(c, root + "/b", model);
  a.run();
  b.run();
  EXPECT_EQ(agent_bits(a.agent()), agent_bits(b.agent()));
  c.seed = 6;
  Trainer d(c, root + "/d", model);
  d.run();
  EXPECT_NE(agent_bits(a.agent()), agent_bits(d.agent()));
}

TEST(SacTrainer, DivergenceStopsAndKeepsTheLastGoodCheckpoint) {
  const std::string root = testing::TempDir() + "/evade_diverge_test";
  std::filesystem::remove_all(root);
  auto model = SimModel::load();
  TrainConfig c = tiny_config();
  c.total_steps = 2000;
  c.checkpoint_every = 600;
  Trainer t(c, root, model);
  t.run([&] { return t.steps() >= 600; });
  const std::string ckpt = root + "/checkpoint.bin";
  ASSERT_TRUE(std::filesystem::exists(ckpt));
  const auto size_before = std::filesystem::file_size(ckpt);
  const auto time_before = std::filesystem::last_write_time(ckpt);
  // A NaN in the first critic layer poisons the next loss.
  t.mutable_agent().q1.layers[0].W(0, 0) = std::nanf("");
  try {
    t.run();
    FAIL() << "a NaN weight did not stop training";
  } catch (const TrainingDiverged& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("last good checkpoint is kept"), std::string::npos);
  }
  EXPECT_EQ(std::filesystem::file_size(ckpt), size_before);
  EXPECT_EQ(std::filesystem::last_write_time(ckpt), time_before);
  Trainer again(c, root, model);
  EXPECT_NO_THROW(again.resume());
  EXPECT_EQ(again.steps(), 600);
}

// The twin critics on two threads compute exactly what one thread computes.
TEST(SacAgent, TwinCriticsOnTwoThreadsGiveTheSameBits) {
  SacOptions o;
  o.hidden = {64, 32};
  Rng init(3);
  const SacAgent<float> start(o, init);
  SacAgent<float> serial = start, threaded = start;
  ThreadPool pool(2);
  threaded.set_pool(&pool);
  Rng rng(4);
  for (int step = 0; step < 3; ++step) {
    SacBatch<float> b;
    b.obs = Mat<float>::Random(o.obs_dim, 32);
    b.next_obs = Mat<float>::Random(o.obs_dim, 32);
    b.act = Mat<float>::Random(o.act_dim, 32);
    b.reward = Vec<float>::Random(32);
    b.done = Vec<float>::Zero(32);
    Mat<float> e1(o.act_dim, 32), e2(o.act_dim, 32);
    for (Eigen::Index k = 0; k < e1.size(); ++k) e1.data()[k] = static_cast<float>(rng.normal());
    for (Eigen::Index k = 0; k < e2.size(); ++k) e2.data()[k] = static_cast<float>(rng.normal());
    const SacLosses a = serial.update(b, e1, e2), c = threaded.update(b, e1, e2);
    EXPECT_EQ(a.critic, c.critic);
    EXPECT_EQ(a.actor, c.actor);
  }
  EXPECT_EQ(agent_bits(serial), agent_bits(threaded));
  EXPECT_NE(agent_bits(serial), agent_bits(start));
  EXPECT_EQ(serial.log_alpha, threaded.log_alpha);
}

// Demonstrations: the warm-up phase is driven by the demonstrator (here the scripted servo on
// an obstacle-free scene, which reaches almost always, where uniform actions never do), and the
// behaviour-cloned actor reaches too.
TEST(SacTrainer, DemonstrationsDriveTheWarmupAndAreCloned) {
  const std::string root = testing::TempDir() + "/evade_demo_test";
  std::filesystem::remove_all(root);
  auto model = SimModel::load();
  TrainConfig c = tiny_config();
  c.hidden = {64, 64};
  c.obstacle = false;
  c.obs_norm = false;
  c.learning_starts = 20000;
  c.total_steps = 20002;
  c.buffer_size = 30000;
  c.batch_size = 128;
  c.demo_controller = "scripted";
  c.demo_noise = 0.05;
  c.bc_updates = 4000;
  c.critic_warmup_updates = 10;
  c.bc_weight = 0.1;
  Trainer demo(c, root + "/demo", model);
  demo.run();
  EXPECT_EQ(demo.updates(), 4000 + 10 + 2);  // + the normal updates at steps 20000 and 20002
  int reached = 0;
  for (const EpisodeStat& e : demo.recent_episodes()) reached += e.outcome == Outcome::kSuccess;
  ASSERT_GE(demo.recent_episodes().size(), 20u);
  std::printf("scripted demonstrations: %d of the last %zu episodes reached\n", reached,
              demo.recent_episodes().size());
  // Measured 50 of 50 (AMD EPYC): a margin of 5 episodes.
  EXPECT_GE(reached, static_cast<int>(0.9 * demo.recent_episodes().size()));

  TrainConfig u = c;
  u.demo_controller.clear();
  u.bc_updates = u.critic_warmup_updates = 0;
  u.bc_weight = 0;
  Trainer uniform(u, root + "/uniform", model);
  uniform.run();
  for (const EpisodeStat& e : uniform.recent_episodes()) EXPECT_NE(e.outcome, Outcome::kSuccess);

  EvalOptions eo;
  eo.seeds = 1;
  eo.episodes = 20;
  eo.env.obstacle = false;
  const EvalReport r =
      evaluate(make_controller_factory("policy:" + root + "/demo/policy.safetensors"), eo, model);
  std::printf("behaviour-cloned actor: %.0f %% success on 20 obstacle-free episodes\n",
              r.success.mean);
  // Measured 80 % (16 of 20; AMD EPYC, -march=native), where 80 % was the bound: the same run's
  // actor without demonstrations scores 0 %. 50 % leaves 6 episodes of margin, 10 above zero.
  EXPECT_GE(r.success.mean, 50.0) << "behaviour-cloned scripted servo";
}

// parse_train_config's error message for `json_text` ("accepted" if it parses).
std::string config_error(const std::string& json_text) {
  try {
    parse_train_config(json_text, "cfg.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "accepted";
}

TEST(TrainConfig, SafetyFilterKeysAreChecked) {
  const std::string msg = config_error("{\"safety_filter_penalty\": 10}");
  EXPECT_NE(msg.find("'safety_filter_penalty': needs the filter in the loop"), std::string::npos)
      << msg;
  EXPECT_THROW(parse_train_config("{\"safety_filter\": 3}", "cfg.json"), std::runtime_error);
  EXPECT_THROW(parse_train_config("{\"safety_filter\": \"f.json\", \"safety_filter_penalty\": -1}",
                                  "cfg.json"),
               std::runtime_error);
  const TrainConfig c = parse_train_config(
      "{\"safety_filter\": \"f.json\", \"safety_filter_penalty\": 20}", "cfg.json");
  EXPECT_EQ(c.safety_filter, "f.json");
  EXPECT_EQ(c.safety_filter_penalty, 20.0);
  EXPECT_EQ(parse_train_config(c.to_json(), "again").to_json(), c.to_json());
  // Without the filter the config's JSON is that of the configs written before the keys.
  EXPECT_EQ(TrainConfig{}.to_json().find("safety_filter"), std::string::npos);
}

TEST(TrainConfig, UpdatePrecisionIsChecked) {
  EXPECT_EQ(parse_train_config("{}", "cfg.json").update_precision, "fp32");
  for (const char* p : {"fp32", "bf16", "auto"}) {
    const TrainConfig c =
        parse_train_config(std::string("{\"update_precision\": \"") + p + "\"}", "cfg.json");
    EXPECT_EQ(c.update_precision, p);
    EXPECT_EQ(parse_train_config(c.to_json(), "round trip").update_precision, p);
  }
  EXPECT_EQ(parse_train_config("{}", "cfg.json").to_json().find("update_precision"),
            std::string::npos);  // an fp32 run's config.json is the same as before the key
  const std::string e = config_error("{\"update_precision\": \"fp16\"}");
  EXPECT_NE(e.find("cfg.json"), std::string::npos) << e;
  EXPECT_NE(e.find("'update_precision'"), std::string::npos) << e;
  EXPECT_NE(e.find("\"fp16\""), std::string::npos) << e;
  EXPECT_NE(config_error("{\"update_precision\": 16}").find("update_precision"), std::string::npos);
}

TEST(TrainConfig, DemonstrationKeysAreChecked) {
  EXPECT_THROW(parse_train_config("{\"bc_updates\": 10}", "cfg.json"), std::runtime_error);
  EXPECT_THROW(parse_train_config("{\"bc_weight\": 1}", "cfg.json"), std::runtime_error);
  EXPECT_THROW(parse_train_config("{\"reward_scale\": 0}", "cfg.json"), std::runtime_error);
  const std::string msg = config_error("{\"critic_warmup_updates\": 10}");
  EXPECT_NE(msg.find("'critic_warmup_updates': needs demonstrations"), std::string::npos) << msg;
  TrainConfig c = parse_train_config("{\"demo_controller\": \"apf:/no/such.json\"}", "cfg.json");
  c.num_envs = 1;
  c.threads = 1;
  try {
    Trainer t(c, testing::TempDir() + "/evade_bad_demo", SimModel::load());
    ADD_FAILURE() << "accepted a missing demonstrator file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'demo_controller'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/no/such.json"), std::string::npos) << e.what();
  }
}

TEST(TrainConfig, RefusesBadFilesWithKeyInMessage) {
  struct Case {
    const char* json;
    const char* message;
  };
  const Case cases[] = {
      {"{\"num_envs\": 0}", "'num_envs': must be in"},
      {"{\"dataset\": \"4d\"}", "'dataset': must be one of"},
      {"{\"obs_layout\": \"fancy\"}", "'obs_layout'"},
      {"{\"hidden\": []}", "'hidden'"},
      {"{\"lr\": \"fast\"}", "'lr': must be a number"},
      {"{\"batch_size\": 2.5}", "'batch_size': must be an integer"},
      {"{\"seed\": 1000000000}", "'seed'"},
      {"{\"reward\": {\"zeta\": 1}}", "'reward.zeta': unknown key"},
      {"{\"learning_rate\": 1}", "'learning_rate': unknown key"},
      {"[1, 2]", "top level must be a JSON object"},
      {"{\"name\": ", "invalid JSON"},
  };
  for (const Case& k : cases) {
    try {
      parse_train_config(k.json, "cfg.json");
      ADD_FAILURE() << "accepted " << k.json;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(k.message), std::string::npos)
          << k.json << " -> " << e.what();
      EXPECT_NE(std::string(e.what()).find("cfg.json"), std::string::npos);
    }
  }
}

TEST(TrainConfig, ShippedConfigsParse) {
  for (const char* name :
       {"smoke.json", "paper.json", "rich.json", "paper_demo.json", "rich_demo.json"}) {
    const std::string path = std::string(EVADE_SOURCE_DIR) + "/configs/" + name;
    EXPECT_NO_THROW(load_train_config(path)) << path;
  }
}

}  // namespace
