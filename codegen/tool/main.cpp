// evade-codegen: turns a policy model file into fixed-size, heap-free, bit-exact C++.
//   evade-codegen MODEL.safetensors --name NAME --out DIR [--safety-filter [--safety-filter-params
//   P]] [--arithmetic strict|fma] [--panel-width N]
// writes DIR/NAME.hpp, DIR/NAME.cpp and DIR/NAME_golden.hpp (docs/codegen.md). Any error (bad
// arguments, a refused model file, an unwritable directory) prints "evade-codegen: error: ..."
// and exits with status 2, leaving no output file behind.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "evade/codegen/emit_sources.hpp"
#include "evade/codegen/generate.hpp"
#include "evade/model_file/model_file_error.hpp"
#include "evade/runtime/policy_kernels.hpp"

int main(int argc, char** argv) {
  CLI::App app{"evade-codegen: generate bit-exact C++ inference code from a policy model file"};
  evade::CodegenOptions options;
  app.add_option("model", options.model_path, "Model file (policy.safetensors)")->required();
  app.add_option("--name", options.name,
                 "C++ identifier: the namespace and the file names of the generated code")
      ->required();
  app.add_option("--out", options.out_dir, "Existing directory to write the files into")
      ->required();
  app.add_flag("--safety-filter", options.safety_filter,
               "controller_step() passes the policy's command through the predictive safety "
               "filter (docs/safety_filter.md)");
  app.add_option("--safety-filter-params", options.safety_filter_params,
                 "The filter's parameter file (JSON, as models/safety_filter.json); default: "
                 "the runtime's defaults, which equal models/safety_filter.json");
  std::string arithmetic = "strict";
  app.add_option("--arithmetic", arithmetic,
                 "strict (every + and * rounded) or fma (each multiply-add of a dense layer fused, "
                 "rounded once); docs/arithmetic.md")
      ->capture_default_str();
  app.add_option("--panel-width", options.panel_width,
                 "Outputs per weight panel (1..256; 16 suits a Cortex-M's 32 float registers); "
                 "the output bits do not depend on it")
      ->capture_default_str();
  app.set_version_flag("--version", std::string("evade-codegen ") + evade::kGeneratorVersion);
  options.command.assign(argv, argv + argc);
  options.command[0] = "evade-codegen";

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "evade-codegen: error: %s\n(run evade-codegen --help for usage)\n",
                 e.what());
    return 2;
  }
  if (!evade::find_policy_arithmetic(arithmetic.c_str(), &options.arithmetic)) {
    std::fprintf(stderr, "evade-codegen: error: --arithmetic %s: must be strict or fma\n",
                 evade::quote_for_message(arithmetic).c_str());
    return 2;
  }
  try {
    for (const std::string& path : evade::run_codegen(options))
      std::printf("wrote %s\n", path.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "evade-codegen: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
