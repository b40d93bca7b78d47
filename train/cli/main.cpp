// evade: the host command line (kinematics, benchmark evaluation, training, fitting).
#include <cstdio>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"evade: dynamic-obstacle avoidance controllers for the UR5e"};
  app.require_subcommand(1);
  evade::cli::register_fk(app);
  evade::cli::register_mjcf(app);
  evade::cli::register_eval(app);
  evade::cli::register_train(app);
  evade::cli::register_fit_apf(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    const char* cmd = app.get_subcommands().empty() ? "" : app.get_subcommands()[0]->get_name().c_str();
    std::fprintf(stderr, "evade %s: error: %s\n", cmd, e.what());
    return 2;
  }
  return 0;
}
