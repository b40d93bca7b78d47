// libFuzzer target for the generator path: bytes -> parse_safetensors -> generate_sources.
// No input may crash, hang or read out of bounds; refusals are ModelFileError or CodegenError,
// any other exception escapes and is reported as a crash. For every accepted model, the sources
// must be printable ASCII without line splices, and the weight arrays must hold exactly the
// model's values (parsed back from the hexfloat literals) in panel layout; for a quantized model
// the int8 arrays its q (decimal literals) in panel layout and the scale arrays its scales.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "evade/codegen/generate.hpp"
#include "evade/codegen/generated_tables.hpp"
#include "evade/codegen/hexfloat.hpp"
#include "evade/model_file/policy_model.hpp"
#include "evade/model_file/safetensors.hpp"
#include "evade/runtime/policy_kernels.hpp"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

void check_text(const std::string& text) {
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    require(c == '\n' || (c >= 0x20 && c <= 0x7e));
    require(!(c == '\\' && i + 1 < text.size() && text[i + 1] == '\n'));
  }
}

void check_panels(const std::string& source, const std::string& name, const std::vector<float>& w,
                  int out, int in) {
  const std::vector<float> values = evade::generated_float_table(source, name);
  require(values.size() == w.size());
  for (int j = 0; j < out; ++j)
    for (int i = 0; i < in; ++i)
      require(evade::float_bits(
                  values[static_cast<size_t>(evade::policy_panel_index(in, out, i, j))]) ==
              evade::float_bits(w[static_cast<size_t>(j) * in + i]));
}

void check_quantized(const std::string& source, const std::string& layer,
                     const evade::QuantizedMatrix& q, int out, int in) {
  const std::vector<int> values = evade::generated_int8_table(source, layer + "Weights");
  require(values.size() == q.q.size());
  for (int j = 0; j < out; ++j)
    for (int i = 0; i < in; ++i)
      require(values[static_cast<size_t>(evade::policy_panel_index(in, out, i, j))] ==
              q.q[static_cast<size_t>(j) * in + i]);
  const std::vector<float> scales = evade::generated_float_table(source, layer + "Scale");
  require(scales.size() == q.scale.size());
  for (size_t j = 0; j < scales.size(); ++j)
    require(evade::float_bits(scales[j]) == evade::float_bits(q.scale[j]));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  evade::SafetensorsFile file;
  try {
    file = evade::parse_safetensors(data, size, "fuzz");
  } catch (const evade::ModelFileError&) {
    return 0;
  }
  evade::GeneratedSources sources;
  try {
    sources =
        evade::generate_sources(file, "fuzz", "fuzz.safetensors", "fuzz_policy",
                                {"evade-codegen", "fuzz.safetensors", "--name", "fuzz_policy"});
  } catch (const evade::ModelFileError&) {
    return 0;
  } catch (const evade::CodegenError&) {
    return 0;
  }
  check_text(sources.header);
  check_text(sources.source);
  check_text(sources.golden);
  const evade::PolicyModel model = evade::policy_from_safetensors(file, "fuzz");
  int in = model.obs_dim;
  for (size_t k = 0; k < model.hidden.size(); ++k) {
    const std::string layer = "kLayer" + std::to_string(k);
    if (model.quantized)
      check_quantized(sources.source, layer, model.quantized_hidden[k], model.hidden[k], in);
    else
      check_panels(sources.source, layer + "Weights", model.weights[k], model.hidden[k], in);
    in = model.hidden[k];
  }
  if (model.quantized)
    check_quantized(sources.source, "kMu", model.quantized_mu, model.act_dim, in);
  else
    check_panels(sources.source, "kMuWeights", model.mu_w, model.act_dim, in);
  return 0;
}
