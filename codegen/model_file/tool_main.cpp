// evade-model: make placeholder policy models and inspect model files.
//   evade-model random --layout paper --hidden 512,256 --seed 1 [--obs-norm] [--bare] --out FILE
//   evade-model info FILE
//   evade-model quantize IN OUT   (int8 weights, per-output-channel scales: quantize_policy.hpp)
// Errors (a bad file included) print "evade-model <cmd>: error: ..." and exit with status 2.
#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "evade/model_file/policy_model.hpp"
#include "evade/model_file/quantize_policy.hpp"
#include "evade/model_file/random_policy.hpp"
#include "evade/model_file/safetensors.hpp"

namespace {

std::vector<int> parse_widths(const std::string& text) {
  std::vector<int> widths;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const size_t stop = comma == std::string::npos ? text.size() : comma;
    int width = 0;
    const auto [ptr, error] = std::from_chars(text.data() + start, text.data() + stop, width);
    if (error != std::errc() || ptr != text.data() + stop || start == stop || width < 1)
      throw std::invalid_argument("--hidden: '" + text +
                                  "' is not a list of positive widths like 512,256");
    widths.push_back(width);
    if (comma == std::string::npos) return widths;
    start = comma + 1;
  }
}

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string text = "[";
  for (size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + "]";
}

struct RandomOptions {
  std::string layout = "paper";
  std::string hidden = "512,256";
  uint64_t seed = 1;
  bool obs_norm = false;
  bool bare = false;
  std::string out;
};

void run_random(const RandomOptions& options) {
  const evade::PolicyModel model = evade::make_random_policy(
      options.layout, parse_widths(options.hidden), options.seed, options.obs_norm);
  evade::SafetensorsFile file = evade::policy_to_safetensors(model);
  if (options.bare) file.metadata.clear();  // as a plain SB3 actor state_dict save
  evade::write_safetensors_atomic(options.out, file);
  std::printf("wrote %s (%s, hidden %s, seed %llu%s%s)\n", options.out.c_str(),
              model.layout_name.c_str(), options.hidden.c_str(),
              static_cast<unsigned long long>(options.seed), options.obs_norm ? ", obs norm" : "",
              options.bare ? ", no metadata" : "");
}

// Reads IN (validated), quantizes it and writes OUT atomically: on any error OUT is untouched.
void run_quantize(const std::string& in_path, const std::string& out_path) {
  const evade::PolicyModel model = evade::read_policy_model(in_path);
  if (model.quantized)
    throw std::invalid_argument(in_path + ": already quantized (its weights are int8)");
  const evade::PolicyModel quantized = evade::quantize_policy(model);
  evade::write_policy_model_atomic(out_path, quantized);
  size_t int8_bytes = quantized.quantized_mu.q.size();
  size_t scales = quantized.quantized_mu.scale.size();
  for (const evade::QuantizedMatrix& layer : quantized.quantized_hidden) {
    int8_bytes += layer.q.size();
    scales += layer.scale.size();
  }
  std::printf("wrote %s (int8 weights: %zu bytes, %zu float scales)\n", out_path.c_str(),
              int8_bytes, scales);
}

void run_info(const std::string& path) {
  const evade::SafetensorsFile file = evade::read_safetensors(path);
  const evade::PolicyModel model = evade::policy_from_safetensors(file, path);
  std::string hidden;
  for (const int width : model.hidden)
    hidden += (hidden.empty() ? "" : ",") + std::to_string(width);
  std::printf("file              %s\n", path.c_str());
  std::printf("format version    %d\n", model.format_version);
  std::printf("obs layout        %s (%d observations)\n", model.layout_name.c_str(), model.obs_dim);
  std::printf("actions           %d, scale %.17g\n", model.act_dim, model.action_scale);
  std::printf("hidden            %s (%s)\n", hidden.c_str(), model.activation.c_str());
  std::printf("weights           %s\n",
              model.quantized ? "int8, one float scale per output (quantized)" : "float");
  if (model.has_obs_norm)
    std::printf("obs norm          on (eps %g, clip %g)\n", model.obs_norm_eps, model.obs_clip);
  else
    std::printf("obs norm          off\n");
  std::printf("benchmark         version %d\n", model.benchmark_version);
  std::printf("content hash      %s\n", model.content_hash.empty()
                                            ? "(none in file, not verified)"
                                            : (model.content_hash + " (verified)").c_str());
  std::printf("metadata          %zu keys\n", file.metadata.size());
  for (const auto& [key, value] : file.metadata)
    std::printf("  %-19s %s\n", evade::quote_for_message(key).c_str(),
                evade::quote_for_message(value, 4096).c_str());
  std::printf("tensors           %zu\n", file.tensors.size());
  for (const evade::Tensor& tensor : file.tensors)
    std::printf("  %-22s %-4s %s\n", evade::quote_for_message(tensor.name).c_str(),
                tensor.stored_dtype.c_str(), shape_text(tensor.shape).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"evade-model: make and inspect policy model files (policy.safetensors)"};
  app.require_subcommand(1);

  RandomOptions random_options;
  CLI::App* random = app.add_subcommand("random", "Write a seeded random (placeholder) policy");
  random->add_option("--layout", random_options.layout, "Observation layout: paper or rich")
      ->capture_default_str();
  random->add_option("--hidden", random_options.hidden, "Hidden widths, comma separated")
      ->capture_default_str();
  random->add_option("--seed", random_options.seed, "Random seed")->capture_default_str();
  random->add_flag("--obs-norm", random_options.obs_norm, "Include obs_rms.mean / obs_rms.var");
  random->add_flag("--bare", random_options.bare,
                   "Omit __metadata__, as a plain SB3 actor state_dict save would");
  random->add_option("--out", random_options.out, "Output file")->required();
  random->callback([&] { run_random(random_options); });

  std::string info_path;
  CLI::App* info = app.add_subcommand("info", "Validate a model file and print its contents");
  info->add_option("file", info_path, "Model file")->required();
  info->callback([&] { run_info(info_path); });

  std::string quantize_in, quantize_out;
  CLI::App* quantize = app.add_subcommand(
      "quantize", "Write IN with int8 weights and per-output-channel float scales as OUT");
  quantize->add_option("in", quantize_in, "Float model file")->required();
  quantize->add_option("out", quantize_out, "Quantized model file to write")->required();
  quantize->callback([&] { run_quantize(quantize_in, quantize_out); });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    const std::string command =
        app.get_subcommands().empty() ? "" : " " + app.get_subcommands()[0]->get_name();
    std::fprintf(stderr, "evade-model%s: error: %s\n", command.c_str(), e.what());
    return 2;
  }
  return 0;
}
