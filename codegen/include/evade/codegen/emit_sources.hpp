// The text of the three generated files: NAME.hpp (API), NAME.cpp (weights and kernels calls)
// and NAME_golden.hpp (golden vectors). Pure functions of their input: the same model and
// arguments give the same bytes.
#pragma once

#include <string>
#include <vector>

#include "evade/codegen/golden.hpp"
#include "evade/codegen/prepared_policy.hpp"
#include "evade/runtime/policy_kernels.hpp"
#include "evade/runtime/safety_filter.hpp"

namespace evade {

constexpr const char* kGeneratorVersion = "1";
constexpr int kValuesPerLine = 8;

struct EmitInput {
  std::string name;          // a valid policy name (is_valid_policy_name)
  std::string model_file;    // file name (no directory) for the comment block and kModelFile
  std::string content_hash;  // "sha256:..."
  bool hash_stated = false;  // the file stated it (and the reader verified it)
  std::vector<std::string> command;  // the command line that regenerates the files (argv)
  const PreparedPolicy* policy = nullptr;
  const GoldenSet* golden = nullptr;
  // --safety-filter: controller_step() runs the filter with these parameters (nullptr: no filter,
  // and the files are exactly those of a generator without the option).
  const SafetyFilterConfig* filter = nullptr;
  std::string filter_params;  // their file name for the comment block, "" = the defaults
  // --arithmetic (docs/arithmetic.md; the golden set must be computed in it too) and
  // --panel-width (outputs per panel of the weight layout). The defaults give exactly the files of
  // a generator without these options.
  PolicyArithmetic arithmetic = PolicyArithmetic::kStrict;
  int panel_width = kPolicyPanelWidth;
};

struct GeneratedSources {
  std::string header;  // NAME.hpp
  std::string source;  // NAME.cpp
  std::string golden;  // NAME_golden.hpp
};

GeneratedSources emit_sources(const EmitInput& input);

// The filter's parameters as C++: `constexpr evade::SafetyFilterConfig FUNCTION_NAME() noexcept`
// of hexfloat literals (exact, no static constructor), each real with its decimal in a comment.
std::string emit_filter_config(const SafetyFilterConfig& c, const std::string& function_name);

// One line per observation element group, e.g. "q[6], target - ee[3], ...", for a layout name.
std::string observation_layout_description(const std::string& layout_name);

}  // namespace evade
