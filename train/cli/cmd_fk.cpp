// evade fk --q q1,...,q6 [--json]: flange origin and reference points in the base frame.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "evade/runtime/kinematics.hpp"
#include "parse.hpp"

namespace evade::cli {

void register_fk(CLI::App& app) {
  auto* cmd = app.add_subcommand("fk", "Forward kinematics of the UR5e (double precision)");
  static std::string q_text;
  static bool json = false;
  cmd->add_option("--q", q_text, "Six joint angles in rad, comma separated")->required();
  cmd->add_flag("--json", json, "Print {\"ee\": [x,y,z], \"points\": [[x,y,z], ...]}");
  cmd->callback([] {
    const std::vector<double> q = parse_double_list(q_text, ur5e::kNumJoints, "--q");
    FkResult<double> fk;
    forward_kinematics(q.data(), &fk);
    const Vec3<double>& ee = fk.frame[ur5e::kNumJoints].p;
    if (json) {
      nlohmann::json out;
      out["ee"] = {ee.x, ee.y, ee.z};
      out["points"] = nlohmann::json::array();
      for (const auto& p : fk.points) out["points"].push_back({p.x, p.y, p.z});
      std::printf("%s\n", out.dump().c_str());
    } else {
      std::printf("ee        % .9f % .9f % .9f\n", ee.x, ee.y, ee.z);
      for (int k = 0; k < ur5e::kNumReferencePoints; ++k)
        std::printf("%-12s % .9f % .9f % .9f\n", ur5e::kReferencePoints[k].name, fk.points[k].x,
                    fk.points[k].y, fk.points[k].z);
    }
  });
}

}  // namespace evade::cli
