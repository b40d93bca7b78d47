#include "evade/codegen/generate.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>

#include "evade/codegen/golden.hpp"
#include "evade/codegen/identifier.hpp"
#include "evade/codegen/output_files.hpp"
#include "evade/codegen/prepared_policy.hpp"
#include "evade/codegen/safety_filter_params.hpp"
#include "evade/model_file/content_hash.hpp"
#include "evade/model_file/policy_model.hpp"

namespace evade {
namespace {

void check_name(const std::string& name) {
  std::string why;
  if (!is_valid_policy_name(name, &why))
    throw CodegenError("--name " + quote_for_message(name) + " " + why +
                       "; it becomes the C++ namespace and the file names (e.g. --name my_policy)");
}

void check_size(const PolicyModel& model, const std::string& source) {
  if (static_cast<int>(model.hidden.size()) > kMaxGeneratedHiddenLayers)
    throw CodegenError(source + ": " + std::to_string(model.hidden.size()) +
                       " hidden layers; the generator emits at most " +
                       std::to_string(kMaxGeneratedHiddenLayers));
  int64_t parameters = 0;
  int64_t in = model.obs_dim;
  for (const int width : model.hidden) {
    parameters += (in + 1) * width;
    in = width;
    if (parameters > kMaxGeneratedParameters) break;
  }
  parameters += (in + 1) * model.act_dim;
  if (parameters > kMaxGeneratedParameters)
    throw CodegenError(source + ": the network has more than " +
                       std::to_string(kMaxGeneratedParameters) +
                       " parameters; generated code that large would not compile in reasonable "
                       "time or fit a controller");
}

void check_out_dir(const std::string& dir) {
  struct stat info;
  if (dir.empty()) throw CodegenError("--out: empty directory name");
  if (::stat(dir.c_str(), &info) != 0)
    throw CodegenError("--out " + quote_for_message(dir, 200) +
                       ": no such directory (create it first)");
  if (!S_ISDIR(info.st_mode))
    throw CodegenError("--out " + quote_for_message(dir, 200) + ": not a directory");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw CodegenError("--out " + quote_for_message(dir, 200) + ": directory is not writable");
}

std::string base_name(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

GeneratedSources generate_sources(const SafetensorsFile& file, const std::string& source,
                                  const std::string& model_file_name, const std::string& name,
                                  const std::vector<std::string>& command,
                                  const SafetyFilterConfig* filter,
                                  const std::string& filter_params, const CodegenVariant& variant) {
  check_name(name);
  if (variant.panel_width < 1 || variant.panel_width > kPolicyMaxPanelWidth)
    throw CodegenError("--panel-width " + std::to_string(variant.panel_width) + " is outside 1.." +
                       std::to_string(kPolicyMaxPanelWidth));
  const PolicyModel model = policy_from_safetensors(file, source);
  check_size(model, source);
  if (filter && model.act_dim != ur5e::kNumJoints)
    throw CodegenError(source + ": --safety-filter needs " + std::to_string(ur5e::kNumJoints) +
                       " actions (the UR5e's joints), the model has " +
                       std::to_string(model.act_dim));
  const PreparedPolicy prepared(model, variant.arithmetic);
  const GoldenSet golden = make_golden_set(prepared, filter);
  EmitInput input;
  input.name = name;
  input.model_file = model_file_name;
  input.content_hash = tensor_content_hash(file.tensors);
  input.hash_stated = !model.content_hash.empty();
  input.command = command;
  input.policy = &prepared;
  input.golden = &golden;
  input.filter = filter;
  input.filter_params = filter_params;
  input.arithmetic = variant.arithmetic;
  input.panel_width = variant.panel_width;
  return emit_sources(input);
}

std::vector<std::string> run_codegen(const CodegenOptions& options) {
  check_name(options.name);
  check_out_dir(options.out_dir);
  if (options.panel_width < 1 || options.panel_width > kPolicyMaxPanelWidth)
    throw CodegenError("--panel-width " + std::to_string(options.panel_width) + " is outside 1.." +
                       std::to_string(kPolicyMaxPanelWidth));
  if (!options.safety_filter_params.empty() && !options.safety_filter)
    throw CodegenError("--safety-filter-params needs --safety-filter");
  SafetyFilterConfig filter;  // defaults = models/safety_filter.json
  std::string filter_params;  // "" = the defaults
  if (!options.safety_filter_params.empty()) {
    filter = load_safety_filter_param_file(options.safety_filter_params);
    filter_params = base_name(options.safety_filter_params);
  }
  const SafetensorsFile file = read_safetensors(options.model_path);
  const GeneratedSources sources =
      generate_sources(file, options.model_path, base_name(options.model_path), options.name,
                       options.command, options.safety_filter ? &filter : nullptr, filter_params,
                       CodegenVariant{options.arithmetic, options.panel_width});
  const std::string stem = options.out_dir + "/" + options.name;
  const std::vector<std::pair<std::string, std::string>> files = {
      {stem + ".hpp", sources.header},
      {stem + ".cpp", sources.source},
      {stem + "_golden.hpp", sources.golden}};
  write_files_all_or_nothing(files);
  return {files[0].first, files[1].first, files[2].first};
}

}  // namespace evade
