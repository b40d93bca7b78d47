// evade-codegen on the command line: it writes the three files; every bad input (model file,
// --name, --out, arguments) gives exit status 2, a message saying what is wrong, and no files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <limits>
#include <string>

#include "codegen_test_util.hpp"
#include "evade/model_file/content_hash.hpp"

namespace {

using codegen_test::RunResult;
using codegen_test::ScratchDir;

const std::string kTool = std::string(EVADE_BIN_DIR) + "/evade-codegen";

RunResult codegen(const ScratchDir& dir, const std::string& arguments) {
  return codegen_test::run(kTool + " " + arguments, dir.file("log.txt"));
}

// A scratch dir with a valid model m.safetensors and an empty output dir out/.
struct Workspace {
  ScratchDir dir;
  std::string model = dir.file("m.safetensors");
  std::string out = dir.file("out");
  Workspace() {
    codegen_test::write_bytes(model, codegen_test::bytes_of(codegen_test::small_file()));
    std::filesystem::create_directory(out);
  }
  std::vector<std::string> outputs() const { return dir.entries("out"); }
};

TEST(CodegenCli, WritesTheThreeFiles) {
  Workspace w;
  const RunResult r = codegen(w.dir, w.model + " --name my_policy --out " + w.out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(w.outputs(),
            (std::vector<std::string>{"my_policy.cpp", "my_policy.hpp", "my_policy_golden.hpp"}));
  EXPECT_NE(r.output.find("wrote " + w.out + "/my_policy.cpp"), std::string::npos) << r.output;
  const std::string header = codegen_test::read_text(w.out + "/my_policy.hpp");
  EXPECT_NE(header.find("//   evade-codegen " + w.model + " --name my_policy --out " + w.out),
            std::string::npos);
  // Running again gives the same bytes.
  const std::string source = codegen_test::read_text(w.out + "/my_policy.cpp");
  ASSERT_EQ(codegen(w.dir, w.model + " --name my_policy --out " + w.out).status, 0);
  EXPECT_EQ(codegen_test::read_text(w.out + "/my_policy.cpp"), source);
}

struct BadCase {
  const char* what;
  std::string arguments;
  const char* message;
};

void expect_refused(const Workspace& w, const BadCase& c) {
  const RunResult r = codegen(w.dir, c.arguments);
  EXPECT_EQ(r.status, 2) << c.what << "\n" << r.output;
  EXPECT_NE(r.output.find("evade-codegen: error: "), std::string::npos) << c.what << "\n"
                                                                        << r.output;
  EXPECT_NE(r.output.find(c.message), std::string::npos) << c.what << "\n" << r.output;
  EXPECT_TRUE(w.outputs().empty()) << c.what << ": left files behind";
}

TEST(CodegenCli, RefusesBadArgumentsAndNames) {
  Workspace w;
  const std::string ok = " --out " + w.out;
  const BadCase cases[] = {
      {"no arguments", "", "model is required"},
      {"no --name", w.model + ok, "--name is required"},
      {"no --out", w.model + " --name p", "--out is required"},
      {"unknown flag", w.model + " --name p --fast" + ok, "--fast"},
      {"two models", w.model + " " + w.model + " --name p" + ok, "not expected"},
      {"name starts with a digit", w.model + " --name 1p" + ok, "must start with a letter"},
      {"name with a dash", w.model + " --name my-policy" + ok, "may only contain"},
      {"name is a keyword", w.model + " --name class" + ok, "keyword"},
      {"reserved name", w.model + " --name __p" + ok, "reserved"},
      {"path in the name", w.model + " --name ../p" + ok, "must start with a letter"},
      {"empty name", w.model + " --name ''" + ok, "is empty"},
      {"--out missing", w.model + " --name p --out " + w.dir.file("absent"), "no such directory"},
      {"--out is a file", w.model + " --name p --out " + w.model, "not a directory"},
      {"unknown arithmetic", w.model + " --name p --arithmetic fmaa" + ok,
       "--arithmetic 'fmaa': must be strict or fma"},
      {"arithmetic in capitals", w.model + " --name p --arithmetic FMA" + ok, "--arithmetic 'FMA'"},
      {"empty arithmetic", w.model + " --name p --arithmetic ''" + ok, "--arithmetic ''"},
      {"panel width 0", w.model + " --name p --panel-width 0" + ok, "--panel-width"},
      {"panel width 257", w.model + " --name p --panel-width 257" + ok, "--panel-width"},
      {"panel width not a number", w.model + " --name p --panel-width x" + ok, "--panel-width"},
  };
  for (const BadCase& c : cases) expect_refused(w, c);
}

TEST(CodegenCli, ArithmeticAndPanelWidth) {
  Workspace w;
  const RunResult r =
      codegen(w.dir, w.model + " --name p --out " + w.out + " --arithmetic fma --panel-width 16");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string header = codegen_test::read_text(w.out + "/p.hpp");
  EXPECT_NE(header.find("kArithmetic = evade::PolicyArithmetic::kFma;"), std::string::npos);
  EXPECT_NE(header.find("--arithmetic fma --panel-width 16"), std::string::npos);  // regenerate
  EXPECT_NE(codegen_test::read_text(w.out + "/p.cpp").find("constexpr int kPanelWidth = 16;"),
            std::string::npos);
  ASSERT_EQ(codegen(w.dir, w.model + " --name q --out " + w.out + " --arithmetic strict").status,
            0);
  EXPECT_NE(codegen_test::read_text(w.out + "/q.hpp").find("evade::PolicyArithmetic::kStrict;"),
            std::string::npos);
}

TEST(CodegenCli, RefusesAnUnwritableOutputDirectory) {
  Workspace w;
  if (::geteuid() == 0) {
    // Root ignores permission bits; /proc refuses new files for everyone.
    const RunResult r = codegen(w.dir, w.model + " --name p --out /proc");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("/proc/p."), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("cannot create a temporary file"), std::string::npos) << r.output;
  } else {
    std::filesystem::permissions(
        w.out, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    expect_refused(w, {"read-only --out", w.model + " --name p --out " + w.out, "not writable"});
  }
}

TEST(CodegenCli, RefusesBadModelFiles) {
  Workspace w;
  const evade::SafetensorsFile good = codegen_test::small_file();
  const std::vector<uint8_t> bytes = codegen_test::bytes_of(good);
  const auto write_variant = [&](const std::string& name, evade::SafetensorsFile file) {
    file.metadata.erase("content_hash");
    codegen_test::write_bytes(w.dir.file(name), codegen_test::bytes_of(file));
    return w.dir.file(name);
  };
  const auto with_tensor_value = [&](const char* tensor, float value) {
    evade::SafetensorsFile f = good;
    for (evade::Tensor& t : f.tensors)
      if (t.name == tensor) t.values[1] = value;
    return f;
  };
  evade::SafetensorsFile rich = good, fancy = good, v2 = good,
                         edited = with_tensor_value("mu.weight", 0.5f);
  rich.metadata["obs_layout"] = "rich";
  fancy.metadata["obs_layout"] = "fancy";
  v2.metadata["format_version"] = "2";
  const std::string truncated = w.dir.file("truncated.safetensors");
  codegen_test::write_bytes(truncated,
                            std::vector<uint8_t>(bytes.begin(), bytes.begin() + bytes.size() / 2));
  std::vector<uint8_t> corrupt = bytes;
  corrupt[12] = '#';  // inside the JSON header
  const std::string corrupt_path = w.dir.file("corrupt.safetensors");
  codegen_test::write_bytes(corrupt_path, corrupt);
  std::vector<uint8_t> hostile(bytes.begin(), bytes.begin() + 16);
  for (int k = 0; k < 8; ++k) hostile[static_cast<size_t>(k)] = 0xff;  // header "length" 2^64 - 1
  const std::string hostile_path = w.dir.file("hostile.safetensors");
  codegen_test::write_bytes(hostile_path, hostile);
  // Weights edited after the hash was written: the stated content hash no longer matches.
  evade::SafetensorsFile tampered = edited;
  tampered.metadata["content_hash"] = evade::tensor_content_hash(good.tensors);
  const std::string tampered_path = w.dir.file("tampered.safetensors");
  codegen_test::write_bytes(tampered_path, codegen_test::bytes_of(tampered));

  const std::string ok = " --name p --out " + w.out;
  const BadCase cases[] = {
      {"missing file", w.dir.file("absent.safetensors") + ok, "cannot open"},
      {"directory as model", w.out + ok, "not a regular file"},
      {"truncated", truncated + ok, "truncated"},
      {"corrupt header", corrupt_path + ok, "unknown key"},
      {"hostile header length", hostile_path + ok, "header length"},
      {"NaN weight",
       write_variant(
           "nan.safetensors",
           with_tensor_value("latent_pi.0.weight", std::numeric_limits<float>::quiet_NaN())) +
           ok,
       "is NaN"},
      {"Inf weight",
       write_variant("inf.safetensors",
                     with_tensor_value("mu.weight", -std::numeric_limits<float>::infinity())) +
           ok,
       "is -Inf"},
      {"layout disagrees with shapes", write_variant("rich.safetensors", rich) + ok,
       "obs_layout 'rich' has 32"},
      {"unknown layout", write_variant("fancy.safetensors", fancy) + ok,
       "unknown observation layout"},
      {"unknown format version", write_variant("v2.safetensors", v2) + ok,
       "unknown format version 2"},
      {"content hash mismatch", tampered_path + ok, "hashes to"},
  };
  for (const BadCase& c : cases) expect_refused(w, c);
}

TEST(CodegenCli, AFailedRunKeepsThePreviousFiles) {
  Workspace w;
  ASSERT_EQ(codegen(w.dir, w.model + " --name p --out " + w.out).status, 0);
  const std::string before = codegen_test::read_text(w.out + "/p.cpp");
  const std::string broken = w.dir.file("broken.safetensors");
  codegen_test::write_bytes(broken, {1, 2, 3});
  EXPECT_EQ(codegen(w.dir, broken + " --name p --out " + w.out).status, 2);
  EXPECT_EQ(codegen_test::read_text(w.out + "/p.cpp"), before);
  EXPECT_EQ(w.outputs(),
            (std::vector<std::string>{"p.cpp", "p.hpp", "p_golden.hpp"}));  // no temporaries
}

TEST(CodegenCli, HelpAndVersion) {
  Workspace w;
  RunResult r = codegen(w.dir, "--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("--name"), std::string::npos) << r.output;
  r = codegen(w.dir, "--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("evade-codegen 1"), std::string::npos) << r.output;
}

}  // namespace
