// evade: the host command line (kinematics, benchmark evaluation, training, fitting).
#include <cstdio>
#include <exception>
#include <string>

#include "commands.hpp"
#include "evade/build_info.hpp"

int main(int argc, char** argv) {
  CLI::App app{"evade: dynamic-obstacle avoidance controllers for the UR5e"};
  app.require_subcommand(1);
  // The commit this binary was built from, as an exported model's git_commit records it.
  const char* commit = evade::build_info::kGitCommit;
  app.set_version_flag("--version",
                       std::string("evade ") + (*commit ? commit : "(unknown commit)"));
  evade::cli::register_fk(app);
  evade::cli::register_mjcf(app);
  evade::cli::register_eval(app);
  evade::cli::register_stress(app);
  evade::cli::register_train(app);
  evade::cli::register_fit_apf(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    const char* cmd =
        app.get_subcommands().empty() ? "" : app.get_subcommands()[0]->get_name().c_str();
    std::fprintf(stderr, "evade %s: error: %s\n", cmd, e.what());
    return 2;
  }
  return 0;
}
