// evade mjcf [--out FILE]: writes the generated MuJoCo scene (for viewing in MuJoCo's simulate).
#include <cstdio>
#include <fstream>

#include "commands.hpp"
#include "sim/mjcf.hpp"

namespace evade::cli {

void register_mjcf(CLI::App& app) {
  auto* cmd = app.add_subcommand("mjcf", "Write the generated MuJoCo scene (MJCF)");
  static std::string out_path;
  cmd->add_option("--out", out_path, "Output file (default: standard output)");
  cmd->callback([] {
    const std::string xml = ur5e_scene_mjcf();
    if (out_path.empty()) {
      std::fwrite(xml.data(), 1, xml.size(), stdout);
      return;
    }
    const std::string tmp = out_path + ".tmp";
    {
      std::ofstream f(tmp, std::ios::binary);
      f << xml;
      if (!f) throw CliError("cannot write '" + tmp + "'");
    }
    if (std::rename(tmp.c_str(), out_path.c_str()) != 0)
      throw CliError("cannot rename '" + tmp + "' to '" + out_path + "'");
  });
}

}  // namespace evade::cli
