// The code generator: model file in, NAME.hpp / NAME.cpp / NAME_golden.hpp out.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "evade/codegen/emit_sources.hpp"
#include "evade/model_file/safetensors.hpp"

namespace evade {

// Refusals that are not about the model file's contents (those are ModelFileError): a bad
// --name, an unusable --out, a model the generator will not turn into code.
struct CodegenError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Generated code is compiled, so its size is bounded: about 17 bytes of source per parameter.
constexpr long kMaxGeneratedParameters = 1L << 22;  // 4.2 M weights, ~70 MB of source
constexpr int kMaxGeneratedHiddenLayers = 16;

struct CodegenOptions {
  std::string model_path;
  std::string name;
  std::string out_dir;
  std::vector<std::string> command;  // argv, for the "regenerate with" comment
  bool safety_filter = false;        // --safety-filter: controller_step() runs the filter
  std::string safety_filter_params;  // --safety-filter-params FILE ("" = SafetyFilterConfig{})
  PolicyArithmetic arithmetic = PolicyArithmetic::kStrict;  // --arithmetic strict|fma
  int panel_width = kPolicyPanelWidth;                      // --panel-width N
};

// What the generated code computes beside the model itself: the multiply-add arithmetic and
// the weights' panel width (1..kPolicyMaxPanelWidth).
struct CodegenVariant {
  PolicyArithmetic arithmetic = PolicyArithmetic::kStrict;
  int panel_width = kPolicyPanelWidth;
};

// Validates the name and the parsed file (source names it in messages) and returns the sources.
// With filter != nullptr, controller_step() runs the safety filter with it (filter_params: the
// parameter file's name for the comment block, "" = the runtime's defaults). A panel width out of
// range is a CodegenError.
GeneratedSources generate_sources(const SafetensorsFile& file, const std::string& source,
                                  const std::string& model_file_name, const std::string& name,
                                  const std::vector<std::string>& command,
                                  const SafetyFilterConfig* filter = nullptr,
                                  const std::string& filter_params = "",
                                  const CodegenVariant& variant = CodegenVariant{});

// Everything evade-codegen does: checks, reads, generates, and writes the three files into
// out_dir all or nothing. Returns their paths. Throws CodegenError, ModelFileError,
// OutputFileError or (a bad --safety-filter-params file, naming file and key)
// std::invalid_argument; nothing is written then.
std::vector<std::string> run_codegen(const CodegenOptions& options);

}  // namespace evade
