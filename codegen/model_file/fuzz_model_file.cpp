// libFuzzer target: no input may crash, hang or read out of bounds in the model file reader, and
// whatever it accepts must survive a write/read round trip bit for bit. Refusals are
// ModelFileError; any other exception escapes and is reported as a crash.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "evade/model_file/policy_model.hpp"
#include "evade/model_file/safetensors.hpp"

namespace {

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * 4) == 0);
}

// serialize(parse(x)) must parse to the same metadata, names, shapes and value bits.
void check_round_trip(const evade::SafetensorsFile& file) {
  const std::vector<uint8_t> bytes = evade::serialize_safetensors(file);
  const evade::SafetensorsFile again =
      evade::parse_safetensors(bytes.data(), bytes.size(), "again");
  if (again.metadata != file.metadata || again.tensors.size() != file.tensors.size()) std::abort();
  for (size_t i = 0; i < file.tensors.size(); ++i) {
    const evade::Tensor& a = file.tensors[i];
    const evade::Tensor& b = again.tensors[i];
    if (a.name != b.name || a.shape != b.shape || !same_bits(a.values, b.values)) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  evade::SafetensorsFile file;
  try {
    file = evade::parse_safetensors(data, size, "fuzz");
  } catch (const evade::ModelFileError&) {
    return 0;
  }
  check_round_trip(file);
  try {
    const evade::PolicyModel model = evade::policy_from_safetensors(file, "fuzz");
    // An accepted policy must be writable and read back unchanged.
    const evade::SafetensorsFile written = evade::policy_to_safetensors(model);
    const evade::PolicyModel again = evade::policy_from_safetensors(written, "again");
    if (!same_bits(again.mu_w, model.mu_w) || again.hidden != model.hidden) std::abort();
  } catch (const evade::ModelFileError&) {
  }
  return 0;
}
