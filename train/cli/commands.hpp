// Subcommands of the `evade` command line. Each registers itself on the app; errors are thrown
// as CliError and reported by main() as "evade <cmd>: error: ..." with exit status 2.
#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

namespace evade::cli {

struct CliError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void register_fk(CLI::App& app);
void register_mjcf(CLI::App& app);
void register_eval(CLI::App& app);
void register_stress(CLI::App& app);
void register_train(CLI::App& app);
void register_fit_apf(CLI::App& app);

}  // namespace evade::cli
