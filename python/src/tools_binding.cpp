// fk (runtime kinematics, as `evade fk`), mjcf (the generated scene, as `evade mjcf`) and codegen
// (run_codegen, as evade-codegen: same checks, same all-or-nothing output, same bytes; the
// "regenerate with" comment names the equivalent evade-codegen command).
#include <pybind11/stl.h>

#include "array_conversion.hpp"
#include "bindings.hpp"
#include "evade/codegen/generate.hpp"
#include "evade/runtime/kinematics.hpp"
#include "sim/mjcf.hpp"

namespace evade::python {

void bind_tools(py::module_& m) {
  m.def(
      "fk",
      [](py::handle q) {
        py::array_t<double, py::array::c_style | py::array::forcecast> a;
        const auto qf = as_float32(q, "q");  // dtype check; the angles are read in double below
        require_vector(qf, "q", ur5e::kNumJoints);
        a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(q);
        FkResult<double> fk;
        forward_kinematics(a.data(), &fk);
        const Vec3<double>& ee = fk.frame[ur5e::kNumJoints].p;
        const double ee_xyz[3] = {ee.x, ee.y, ee.z};
        double points[ur5e::kNumReferencePoints][3];
        py::list names;
        for (int k = 0; k < ur5e::kNumReferencePoints; ++k) {
          points[k][0] = fk.points[k].x;
          points[k][1] = fk.points[k].y;
          points[k][2] = fk.points[k].z;
          names.append(ur5e::kReferencePoints[k].name);
        }
        py::dict d;
        d["ee"] = double_array(ee_xyz, {3});
        d["points"] = double_array(&points[0][0], {ur5e::kNumReferencePoints, 3});
        d["point_names"] = names;
        return d;
      },
      py::arg("q"));
  m.def("mjcf", [] { return ur5e_scene_mjcf(); });
  m.def(
      "codegen",
      [](const std::string& model, const std::string& name, const std::string& out_dir,
         bool safety_filter, const std::string& safety_filter_params, const std::string& arithmetic,
         int panel_width) {
        CodegenOptions o;
        if (!find_policy_arithmetic(arithmetic.c_str(), &o.arithmetic))
          throw std::invalid_argument("arithmetic: '" + arithmetic + "': must be strict or fma");
        o.panel_width = panel_width;
        o.model_path = model;
        o.name = name;
        o.out_dir = out_dir;
        o.safety_filter = safety_filter;
        o.safety_filter_params = safety_filter_params;
        // The "regenerate with" comment names the equivalent evade-codegen command.
        o.command = {"evade-codegen", model, "--name", name, "--out", out_dir};
        if (safety_filter) o.command.push_back("--safety-filter");
        if (!safety_filter_params.empty()) {
          o.command.push_back("--safety-filter-params");
          o.command.push_back(safety_filter_params);
        }
        if (o.arithmetic != PolicyArithmetic::kStrict) {
          o.command.push_back("--arithmetic");
          o.command.push_back(arithmetic);
        }
        if (panel_width != kPolicyPanelWidth) {
          o.command.push_back("--panel-width");
          o.command.push_back(std::to_string(panel_width));
        }
        py::gil_scoped_release release;
        return run_codegen(o);
      },
      py::arg("model"), py::arg("name"), py::arg("out_dir"), py::arg("safety_filter") = false,
      py::arg("safety_filter_params") = "", py::arg("arithmetic") = "strict",
      py::arg("panel_width") = kPolicyPanelWidth);
}

}  // namespace evade::python
