// evade train --config FILE --out runs/NAME [--resume]   (or --resume runs/NAME alone)
// Trains SAC; SIGINT/SIGTERM stop it cleanly after writing a checkpoint.
// evade train --config FILE --check: validates the config and prints it whole (defaults filled)
// as JSON, training nothing; the sweep tool (python/evade/sweep) checks search spaces with it.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "commands.hpp"
#include "sac/trainer.hpp"

namespace evade::cli {

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}
}  // namespace

void register_train(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train a SAC policy on the benchmark");
  static std::string config_path, out_dir, resume_dir;
  static bool check_only = false;
  cmd->add_option("--config", config_path, "Training config (JSON, see configs/)");
  cmd->add_option("--out", out_dir, "Run directory, e.g. runs/NAME");
  cmd->add_option("--resume", resume_dir,
                  "Continue the run in this directory from its last checkpoint");
  cmd->add_flag("--check", check_only,
                "Only validate --config and print it with every key as JSON (trains nothing)");
  cmd->callback([] {
    if (check_only) {
      if (config_path.empty()) throw CliError("--check needs --config FILE");
      try {
        std::printf("%s\n", sac::load_train_config(config_path).to_json().c_str());
      } catch (const std::runtime_error& e) {
        throw CliError(e.what());
      }
      return;
    }
    std::string dir = !resume_dir.empty() ? resume_dir : out_dir;
    if (dir.empty()) throw CliError("give --out runs/NAME (new run) or --resume runs/NAME");
    if (!resume_dir.empty() && !out_dir.empty() && resume_dir != out_dir)
      throw CliError("--out and --resume name different directories");
    std::string cfg = config_path;
    if (cfg.empty()) {
      if (resume_dir.empty()) throw CliError("--config is required for a new run");
      cfg = dir + "/config.json";
    }
    if (resume_dir.empty() && std::filesystem::exists(dir + "/checkpoint.bin"))
      throw CliError("'" + dir + "' already holds a run; use --resume " + dir +
                     " or another --out");
    sac::TrainConfig config;
    try {
      config = sac::load_train_config(cfg);
    } catch (const std::runtime_error& e) {
      throw CliError(e.what());
    }
    sac::Trainer trainer(config, dir, SimModel::load());
    if (!resume_dir.empty()) trainer.resume();
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    try {
      trainer.run([] { return g_stop != 0; });
    } catch (const sac::TrainingDiverged& e) {
      throw CliError(std::string("training diverged: ") + e.what());
    }
    std::printf("%s: %ld steps, %ld updates; model %s/policy.safetensors\n", config.name.c_str(),
                trainer.steps(), trainer.updates(), dir.c_str());
    // Fig. 6-style curves next to metrics.csv (needs python3-matplotlib; a failure only warns).
    const std::string plot = std::string(EVADE_SOURCE_DIR) + "/scripts/plot_training.py";
    if (std::filesystem::exists(plot) && std::filesystem::exists("/usr/bin/python3")) {
      const std::string plot_cmd = "/usr/bin/python3 '" + plot + "' '" + dir + "/metrics.csv' '" +
                                   dir + "/training.png' --title '" + config.name + "' > /dev/null";
      if (std::system(plot_cmd.c_str()) != 0)
        std::fprintf(stderr, "warning: could not draw %s/training.png\n", dir.c_str());
    }
  });
}

}  // namespace evade::cli
