#include "sac/train_config.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "evade/runtime/benchmark_spec.hpp"
#include "sac/bf16_matmul.hpp"

namespace evade::sac {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& what) {
  throw std::runtime_error(source + ": '" + key + "': " + what);
}

template <class T>
T get_number(const json& j, const std::string& key, const std::string& source, double lo,
             double hi) {
  if (!j.is_number()) fail(source, key, "must be a number, got " + j.dump());
  const double v = j.get<double>();
  if (!(v >= lo && v <= hi))
    fail(source, key,
         "must be in [" + json(lo).dump() + ", " + json(hi).dump() + "], got " + j.dump());
  if (std::is_integral<T>::value && v != static_cast<double>(static_cast<long long>(v)))
    fail(source, key, "must be an integer, got " + j.dump());
  return static_cast<T>(v);
}

}  // namespace

std::string TrainConfig::to_json() const {
  json j;
  j["name"] = name;
  j["seed"] = seed;
  j["dataset"] = dataset_name(dataset);
  j["obs_layout"] = obs_layout_info(obs_layout).name;
  j["perception"] = perception;
  if (!init_from.empty()) j["init_from"] = init_from;
  if (!safety_filter.empty()) j["safety_filter"] = safety_filter;  // (older configs: absent)
  if (safety_filter_penalty != 0.0) j["safety_filter_penalty"] = safety_filter_penalty;
  j["num_envs"] = num_envs;
  j["total_steps"] = total_steps;
  j["hidden"] = hidden;
  j["buffer_size"] = buffer_size;
  j["learning_starts"] = learning_starts;
  j["demo_controller"] = demo_controller;
  j["demo_noise"] = demo_noise;
  j["bc_updates"] = bc_updates;
  j["critic_warmup_updates"] = critic_warmup_updates;
  j["bc_weight"] = bc_weight;
  j["reward_scale"] = reward_scale;
  j["clip_q_targets"] = clip_q_targets;
  j["batch_size"] = batch_size;
  j["gamma"] = gamma;
  j["tau"] = tau;
  j["lr"] = lr;
  j["gradient_steps"] = gradient_steps;
  j["target_entropy"] = target_entropy;
  j["init_log_alpha"] = init_log_alpha;
  j["obs_norm"] = obs_norm;
  j["reward"] = {{"alpha", reward.alpha}, {"n", reward.n},         {"beta", reward.beta},
                 {"gamma", reward.gamma}, {"delta", reward.delta}, {"epsilon", reward.epsilon}};
  j["obstacle"] = obstacle;
  j["checkpoint_every"] = checkpoint_every;
  j["log_every"] = log_every;
  j["threads"] = threads;
  j["gemm_threads"] = gemm_threads;
  if (update_precision != "fp32") j["update_precision"] = update_precision;  // (older: absent)
  return j.dump(1);
}

TrainConfig parse_train_config(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(source + ": invalid JSON: " + e.what());
  }
  if (!j.is_object()) throw std::runtime_error(source + ": top level must be a JSON object");
  TrainConfig c;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const json& v = it.value();
    if (k == "name") {
      if (!v.is_string() || v.get<std::string>().empty())
        fail(source, k, "must be a non-empty string");
      c.name = v.get<std::string>();
    } else if (k == "seed") {
      c.seed = get_number<uint64_t>(v, k, source, 0, static_cast<double>(spec::kEvalSeedBase - 1));
    } else if (k == "dataset") {
      if (!v.is_string() || !parse_dataset(v.get<std::string>(), &c.dataset))
        fail(source, k, "must be one of 1d, 2d, 3d, combined, got " + v.dump());
    } else if (k == "obs_layout") {
      ObsLayoutInfo info;
      if (!v.is_string() || !find_obs_layout(v.get<std::string>().c_str(), &info))
        fail(source, k, "must be one of paper, rich, rich_stamped, got " + v.dump());
      c.obs_layout = info.layout;
    } else if (k == "perception") {
      if (!v.is_string()) fail(source, k, "must be a perception spec string, e.g. \"camera\"");
      try {
        parse_perception(v.get<std::string>());
      } catch (const std::invalid_argument& e) {
        fail(source, k, e.what());
      }
      c.perception = v.get<std::string>();
    } else if (k == "init_from") {
      if (!v.is_string() || v.get<std::string>().empty())
        fail(source, k, "must be the path of a networks.bin or checkpoint.bin");
      c.init_from = v.get<std::string>();
    } else if (k == "safety_filter") {
      if (!v.is_string()) fail(source, k, "must be the path of a safety filter parameter file");
      c.safety_filter = v.get<std::string>();
    } else if (k == "safety_filter_penalty") {
      c.safety_filter_penalty = get_number<double>(v, k, source, 0, 1e6);
    } else if (k == "num_envs") {
      c.num_envs = get_number<int>(v, k, source, 1, 256);
    } else if (k == "total_steps") {
      c.total_steps = get_number<long>(v, k, source, 1, 1e10);
    } else if (k == "hidden") {
      if (!v.is_array() || v.empty()) fail(source, k, "must be a non-empty array of layer widths");
      c.hidden.clear();
      for (const json& h : v) c.hidden.push_back(get_number<int>(h, k, source, 1, 8192));
    } else if (k == "buffer_size") {
      c.buffer_size = get_number<long>(v, k, source, 1000, 5e7);
    } else if (k == "learning_starts") {
      c.learning_starts = get_number<long>(v, k, source, 0, 1e9);
    } else if (k == "demo_controller") {
      if (!v.is_string()) fail(source, k, "must be a controller spec string, e.g. \"apf:FILE\"");
      c.demo_controller = v.get<std::string>();
    } else if (k == "demo_noise") {
      c.demo_noise = get_number<double>(v, k, source, 0, 10);
    } else if (k == "bc_updates") {
      c.bc_updates = get_number<long>(v, k, source, 0, 1e8);
    } else if (k == "critic_warmup_updates") {
      c.critic_warmup_updates = get_number<long>(v, k, source, 0, 1e8);
    } else if (k == "bc_weight") {
      c.bc_weight = get_number<double>(v, k, source, 0, 1e6);
    } else if (k == "reward_scale") {
      c.reward_scale = get_number<double>(v, k, source, 1e-6, 1e6);
    } else if (k == "clip_q_targets") {
      if (!v.is_boolean()) fail(source, k, "must be true or false");
      c.clip_q_targets = v.get<bool>();
    } else if (k == "batch_size") {
      c.batch_size = get_number<int>(v, k, source, 1, 65536);
    } else if (k == "gamma") {
      c.gamma = get_number<double>(v, k, source, 0, 1);
    } else if (k == "tau") {
      c.tau = get_number<double>(v, k, source, 0, 1);
    } else if (k == "lr") {
      c.lr = get_number<double>(v, k, source, 1e-8, 1);
    } else if (k == "gradient_steps") {
      c.gradient_steps = get_number<int>(v, k, source, 0, 1000);
    } else if (k == "target_entropy") {
      c.target_entropy = get_number<double>(v, k, source, -1000, 1000);
    } else if (k == "init_log_alpha") {
      c.init_log_alpha = get_number<double>(v, k, source, -20, 5);
    } else if (k == "obs_norm") {
      if (!v.is_boolean()) fail(source, k, "must be true or false");
      c.obs_norm = v.get<bool>();
    } else if (k == "reward") {
      if (!v.is_object()) fail(source, k, "must be an object");
      for (auto r = v.begin(); r != v.end(); ++r) {
        const std::string rk = "reward." + r.key();
        if (r.key() == "alpha")
          c.reward.alpha = get_number<double>(r.value(), rk, source, 0, 1e6);
        else if (r.key() == "n")
          c.reward.n = get_number<int>(r.value(), rk, source, 0, 20);
        else if (r.key() == "beta")
          c.reward.beta = get_number<double>(r.value(), rk, source, 0, 1e6);
        else if (r.key() == "gamma")
          c.reward.gamma = get_number<double>(r.value(), rk, source, 0, 1e9);
        else if (r.key() == "delta")
          c.reward.delta = get_number<double>(r.value(), rk, source, 0, 1e6);
        else if (r.key() == "epsilon")
          c.reward.epsilon = get_number<double>(r.value(), rk, source, 0, 1e6);
        else
          fail(source, rk, "unknown key (known: alpha, n, beta, gamma, delta, epsilon)");
      }
    } else if (k == "obstacle") {
      if (!v.is_boolean()) fail(source, k, "must be true or false");
      c.obstacle = v.get<bool>();
    } else if (k == "checkpoint_every") {
      c.checkpoint_every = get_number<long>(v, k, source, 1, 1e10);
    } else if (k == "log_every") {
      c.log_every = get_number<long>(v, k, source, 1, 1e10);
    } else if (k == "threads") {
      c.threads = get_number<int>(v, k, source, 1, 64);
    } else if (k == "gemm_threads") {
      c.gemm_threads = get_number<int>(v, k, source, 1, 64);
    } else if (k == "update_precision") {
      if (!v.is_string() || !(v == "fp32" || v == "bf16" || v == "auto"))
        fail(source, k, "must be \"fp32\", \"bf16\" or \"auto\", got " + v.dump());
      c.update_precision = v.get<std::string>();
      if (c.update_precision == "bf16" && !bf16_matmul_built())
        fail(source, k, "\"bf16\" needs oneDNN, and this build has none (libdnnl-dev)");
    } else if (k == "comment") {
      // free text, ignored
    } else {
      fail(source, k, "unknown key");
    }
  }
  if (c.batch_size > c.buffer_size) fail(source, "batch_size", "must not exceed buffer_size");
  if (c.safety_filter_penalty > 0 && c.safety_filter.empty())
    fail(source, "safety_filter_penalty", "needs the filter in the loop: set safety_filter");
  if (c.demo_controller.empty()) {
    for (const auto& [key, value] : {std::pair<const char*, double>{"bc_updates", c.bc_updates},
                                     {"critic_warmup_updates", c.critic_warmup_updates},
                                     {"bc_weight", c.bc_weight}})
      if (value > 0) fail(source, key, "needs demonstrations: set demo_controller");
  } else if (c.learning_starts < c.batch_size) {
    fail(source, "learning_starts",
         "must be at least batch_size with demo_controller (the demonstrations are that long)");
  }
  return c;
}

TrainConfig load_train_config(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open config file");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_train_config(ss.str(), path);
}

}  // namespace evade::sac
