// The generator library: exact literals, names, quoting, the shape and determinism of the
// generated text, and refusals of models and names (no files involved).
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "codegen_test_util.hpp"
#include "evade/codegen/generate.hpp"
#include "evade/codegen/hexfloat.hpp"
#include "evade/codegen/identifier.hpp"
#include "evade/codegen/quoting.hpp"
#include "evade/model_file/content_hash.hpp"

namespace {

using codegen_test::small_file;
using evade::ModelFileError;

// True if word occurs in text as a whole identifier.
bool has_word(const std::string& text, const std::string& word) {
  const auto ident = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
    const bool starts = at == 0 || !ident(text[at - 1]);
    const bool ends = at + word.size() == text.size() || !ident(text[at + word.size()]);
    if (starts && ends) return true;
  }
  return false;
}

const std::vector<std::string> kCommand = {
    "evade-codegen", "m.safetensors", "--name", "p", "--out", "d"};

evade::GeneratedSources generate(const evade::SafetensorsFile& file,
                                 const std::string& name = "p") {
  return evade::generate_sources(file, "test", "m.safetensors", name, kCommand);
}

TEST(Hexfloat, LiteralsParseBackToTheSameBits) {
  EXPECT_EQ(evade::hexfloat_literal(1.0f), "0x1p+0f");
  EXPECT_EQ(evade::hexfloat_literal(-0.0f), "-0x0p+0f");
  EXPECT_EQ(evade::hexfloat_literal(0.0f), "0x0p+0f");
  EXPECT_EQ(evade::hexfloat_literal(3.14159265f), "0x1.921fb6p+1f");
  EXPECT_EQ(evade::hexfloat_literal(std::numeric_limits<float>::max()), "0x1.fffffep+127f");
  EXPECT_EQ(evade::hexfloat_literal(std::numeric_limits<float>::denorm_min()), "0x1p-149f");
  EXPECT_EQ(evade::hexfloat_literal(-0.375f), "-0x1.8p-2f");
  std::mt19937 rng(1);
  int checked = 0;
  for (int k = 0; k < 200000; ++k) {
    const float v = codegen_test::from_bits(static_cast<uint32_t>(rng()));
    if (!std::isfinite(v)) continue;
    const std::string text = evade::hexfloat_literal(v);
    const float back = std::strtof(text.c_str(), nullptr);  // strtof ignores the 'f' suffix
    ASSERT_EQ(evade::float_bits(back), evade::float_bits(v)) << text;
    ++checked;
  }
  EXPECT_GT(checked, 190000);
  EXPECT_THROW(evade::hexfloat_literal(std::numeric_limits<float>::quiet_NaN()),
               std::invalid_argument);
  EXPECT_THROW(evade::hexfloat_literal(std::numeric_limits<float>::infinity()),
               std::invalid_argument);
  EXPECT_EQ(evade::bits_literal(1.0f), "0x3f800000u");
}

TEST(PolicyName, AcceptsIdentifiersOnly) {
  std::string why;
  for (const char* good : {"policy", "my_policy", "P2", "evade_shipped_policy", "a"})
    EXPECT_TRUE(evade::is_valid_policy_name(good, &why)) << good << ": " << why;
  for (const char* bad :
       {"", "1policy", "my-policy", "my policy", "class", "namespace", "and", "__x", "_Policy",
        "_p", "a__b", "evade", "std", "../evil", "p/q", "p.hpp", "caf\xc3\xa9"})
    EXPECT_FALSE(evade::is_valid_policy_name(bad, &why)) << bad;
  EXPECT_FALSE(evade::is_valid_policy_name(std::string(65, 'a'), &why));
  EXPECT_TRUE(evade::is_valid_policy_name(std::string(64, 'a'), &why));
}

TEST(Quoting, ShellWordsAndStringBodiesAreSafe) {
  EXPECT_EQ(evade::shell_quote("models/policy.safetensors"), "models/policy.safetensors");
  EXPECT_EQ(evade::shell_quote("a b"), "'a b'");
  EXPECT_EQ(evade::shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(evade::shell_quote("x\ny"), "$'x\\x0ay'");
  EXPECT_EQ(evade::shell_quote("dir\\"), "'dir\\'");  // never ends in a backslash
  EXPECT_EQ(evade::shell_quote(""), "''");
  EXPECT_EQ(evade::cpp_string_body("a\"b\\c\nd"), "a\\\"b\\\\c\\012d");
}

TEST(GeneratedText, IsDeterministicAndCarriesTheContract) {
  const evade::SafetensorsFile file = small_file("rich", true);
  const evade::GeneratedSources a = generate(file);
  const evade::GeneratedSources b = generate(file);
  EXPECT_EQ(a.header, b.header);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.golden, b.golden);

  // The strict-FP pragma comes before every other include, and fast math is refused.
  const size_t strict =
      a.source.find("#include \"evade/runtime/strict_fp.hpp\"\nEVADE_STRICT_FP_FILE\n");
  ASSERT_NE(strict, std::string::npos);
  EXPECT_EQ(a.source.find("#include"), strict);
  EXPECT_NE(a.source.find("#if defined(__FAST_MATH__)\n#error"), std::string::npos);
  EXPECT_NE(a.source.find("#if FLT_EVAL_METHOD != 0\n#error"), std::string::npos);

  // The API of the issue, and the comment block.
  for (const char* text :
       {"void policy(const float obs[kObsDim], float action[kActDim]) noexcept;",
        "void controller_step(const evade::RawInputs& in, State* state, float qdot_cmd[kActDim]) "
        "noexcept;",
        "void reset(State* state) noexcept;", "constexpr int kObsDim = 32;",
        "constexpr int kActDim = 6;", "constexpr int kHidden0 = 8;", "constexpr int kHidden1 = 4;",
        "constexpr bool kHasObsNorm = true;", "// Model file     \"m.safetensors\"",
        "(stated in the file and verified)",
        "// Network        32 -> 8 (ReLU) -> 4 (ReLU) -> 6 (mu)",
        "// Observation    layout \"rich\" (32)",
        "//   evade-codegen m.safetensors --name p --out d", "namespace p {"})
    EXPECT_NE(a.header.find(text), std::string::npos) << text;
  EXPECT_NE(a.header.find(evade::tensor_content_hash(file.tensors)), std::string::npos);

  // Nothing that needs a heap, exceptions, RTTI, virtual calls or libm.
  const auto code_only = [](const std::string& text) {  // without // comments
    std::string code;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) code += l.substr(0, l.find("//")) + "\n";
    return code;
  };
  for (const std::string& code : {code_only(a.header), code_only(a.source)}) {
    const std::string* text = &code;
    for (const char* word :
         {"new", "delete", "throw", "try", "catch", "virtual", "typeid", "dynamic_cast", "malloc",
          "vector", "string", "exp", "tanh", "sin", "cos", "sqrt", "cmath"})
      EXPECT_FALSE(has_word(*text, word)) << word;
  }
  // Readable: no long lines, at most kValuesPerLine literals per line.
  std::istringstream lines(a.source);
  std::string line;
  size_t longest = 0;
  while (std::getline(lines, line)) {
    longest = std::max(longest, line.size());
    size_t literals = 0;
    for (size_t at = line.find("p+"); at != std::string::npos; at = line.find("p+", at + 1))
      ++literals;
    for (size_t at = line.find("p-"); at != std::string::npos; at = line.find("p-", at + 1))
      ++literals;
    EXPECT_LE(literals, static_cast<size_t>(evade::kValuesPerLine) + 1) << line;
  }
  EXPECT_LE(longest, 150u);
}

// Every weight literal, parsed back, is the model's value at its panel position.
TEST(GeneratedText, WeightLiteralsAreTheModelsValuesInPanelLayout) {
  const evade::PolicyModel model = evade::make_random_policy("paper", {40, 24}, 9, true);
  const evade::GeneratedSources g = generate(evade::policy_to_safetensors(model));
  const auto array_values = [&](const std::string& name) {
    return codegen_test::float_array_literals(g.source, name);
  };
  const auto expect_panels = [&](const std::string& name, const std::vector<float>& w, int out,
                                 int in) {
    const std::vector<float> values = array_values(name);
    ASSERT_EQ(values.size(), w.size()) << name;
    for (int j = 0; j < out; ++j)
      for (int i = 0; i < in; ++i)
        ASSERT_EQ(evade::float_bits(
                      values[static_cast<size_t>(evade::policy_panel_index(in, out, i, j))]),
                  evade::float_bits(w[static_cast<size_t>(j) * in + i]))
            << name << " W[" << j << "][" << i << "]";
  };
  expect_panels("kLayer0Weights", model.weights[0], 40, 20);
  expect_panels("kLayer1Weights", model.weights[1], 24, 40);
  expect_panels("kMuWeights", model.mu_w, 6, 24);
  const std::vector<float> bias = array_values("kLayer1Bias");
  ASSERT_EQ(bias.size(), model.biases[1].size());
  for (size_t k = 0; k < bias.size(); ++k)
    EXPECT_EQ(evade::float_bits(bias[k]), evade::float_bits(model.biases[1][k]));
  const std::vector<float> inv_std = array_values("kObsInvStd");
  ASSERT_EQ(inv_std.size(), 20u);
  for (size_t k = 0; k < inv_std.size(); ++k)
    EXPECT_EQ(inv_std[k], static_cast<float>(1.0 / std::sqrt(static_cast<double>(model.obs_var[k]) +
                                                             model.obs_norm_eps)));
}

TEST(GeneratedText, HostileMetadataCannotEscapeComments) {
  evade::SafetensorsFile file = small_file();
  file.metadata["git_commit"] = "abc\n#error injected\n";
  const evade::GeneratedSources g = generate(file);
  EXPECT_EQ(g.source.find("\n#error injected"), std::string::npos);
  EXPECT_NE(g.source.find("// Trained at     commit \"abc\\012#error injected\\012\""),
            std::string::npos);
}

TEST(Generate, RefusesBadNames) {
  const evade::SafetensorsFile file = small_file();
  for (const char* bad : {"", "9x", "my-policy", "class", "__p", "../p"}) {
    try {
      generate(file, bad);
      ADD_FAILURE() << bad;
    } catch (const evade::CodegenError& e) {
      EXPECT_NE(std::string(e.what()).find("--name"), std::string::npos) << e.what();
    }
  }
}

// The model reader's refusals reach the generator unchanged (ModelFileError naming the field).
TEST(Generate, RefusesBadModels) {
  struct Case {
    const char* what;
    void (*edit)(evade::SafetensorsFile*);
    const char* expected;
  };
  const Case cases[] = {
      {"NaN weight",
       [](evade::SafetensorsFile* f) {
         for (evade::Tensor& t : f->tensors)
           if (t.name == "latent_pi.2.weight")
             t.values[3] = std::numeric_limits<float>::quiet_NaN();
       },
       "is NaN"},
      {"Inf bias",
       [](evade::SafetensorsFile* f) {
         for (evade::Tensor& t : f->tensors)
           if (t.name == "mu.bias") t.values[0] = std::numeric_limits<float>::infinity();
       },
       "is +Inf"},
      {"unknown layout", [](evade::SafetensorsFile* f) { f->metadata["obs_layout"] = "fancy"; },
       "unknown observation layout"},
      {"layout disagrees with shapes",
       [](evade::SafetensorsFile* f) { f->metadata["obs_layout"] = "rich"; },
       "takes 20 observations, but obs_layout 'rich' has 32"},
      {"unknown format version",
       [](evade::SafetensorsFile* f) { f->metadata["format_version"] = "2"; },
       "unknown format version 2"},
      {"wrong head shape",
       [](evade::SafetensorsFile* f) {
         for (evade::Tensor& t : f->tensors)
           if (t.name == "mu.bias") {
             t.shape = {5};
             t.values.resize(5);
           }
       },
       "mu.bias"},
      {"missing layer",
       [](evade::SafetensorsFile* f) {
         std::vector<evade::Tensor> kept;
         for (evade::Tensor& t : f->tensors)
           if (t.name != "latent_pi.2.bias") kept.push_back(t);
         f->tensors = kept;
       },
       "latent_pi.2.bias"},
  };
  for (const Case& c : cases) {
    evade::SafetensorsFile file = small_file();
    c.edit(&file);
    file.metadata.erase("content_hash");  // so the edit itself is what is refused
    try {
      generate(file);
      ADD_FAILURE() << c.what << ": accepted";
    } catch (const ModelFileError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos)
          << c.what << ": " << e.what();
    }
  }
}

TEST(Generate, RefusesNetworksTooLargeToCompile) {
  evade::PolicyModel deep = evade::make_random_policy("paper", std::vector<int>(17, 2), 1, false);
  EXPECT_THROW(generate(evade::policy_to_safetensors(deep)), evade::CodegenError);
  evade::PolicyModel wide = evade::make_random_policy("paper", {2100, 2000}, 1, false);
  try {
    generate(evade::policy_to_safetensors(wide));
    ADD_FAILURE() << "accepted";
  } catch (const evade::CodegenError& e) {
    EXPECT_NE(std::string(e.what()).find("parameters"), std::string::npos) << e.what();
  }
}

}  // namespace
