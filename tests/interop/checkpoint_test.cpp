// PyTorch checkpoints in and out, against reference networks written in PyTorch
// (torch_reference.py): each published-style shape and format, with and without
// torch.compile's prefix; every refusal; export -> import bit for bit, and the
// exports loaded by torch.load(weights_only=True) into the reference networks.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <functional>
#include <fstream>
#include <iostream>
#include <sstream>
#include <tuple>

#include "cli_runner.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/interop/checkpoint.hpp"
#include "mapfw/interop/token_lines.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/tokens/sre.hpp"

namespace mapfw {
namespace {

namespace fs = std::filesystem;
using interop::CheckpointFormat;

const std::string kScript = std::string(MAPFW_SOURCE_DIR) + "/tests/interop/torch_reference.py";

// One folder of reference checkpoints and logits for every test of this file. CTest runs
// each test in its own process, so the folder is kept in the build tree, named after the
// script's contents, and made once: generated under a temporary name, then renamed (a
// process that loses the race uses the winner's, which is the same: the script is seeded).
class Checkpoints : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string script = test::read_file_bytes(kScript);
    char tag[32];
    std::snprintf(tag, sizeof tag, "%016zx", std::hash<std::string>{}(script));
    dir_ = (fs::path(MAPFW_BINARY_DIR) / "tests" / "interop" / ("reference-" + std::string(tag))).string();
    if (fs::exists(fs::path(dir_) / "refusals.tsv")) return;
    const std::string tmp = dir_ + ".tmp-" + std::to_string(getpid());
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    generated_ = test::run_shell("/usr/bin/python3 " + kScript + " generate " + tmp);
    if (generated_.code != 0) return;
    std::error_code ec;
    fs::rename(tmp, dir_, ec);
    if (ec) fs::remove_all(tmp);  // another process made it first
  }
  void SetUp() override { ASSERT_EQ(generated_.code, 0) << generated_.out; }
  static std::string file(const std::string& name) { return (fs::path(dir_) / name).string(); }

  static std::vector<double> doubles(const std::string& name) {
    std::ifstream in(file(name), std::ios::binary | std::ios::ate);
    std::vector<double> v(static_cast<size_t>(in.tellg()) / sizeof(double));
    in.seekg(0);
    in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
    return v;
  }

  static std::string dir_;
  static test::CommandResult generated_;
};
std::string Checkpoints::dir_;
test::CommandResult Checkpoints::generated_{0, {}, {}};

struct Case {
  std::string format, shape;
  bool compiled;
  int backbone_heads;  // for the release's format outside its presets
};

std::string stem(const Case& c) { return c.format + "-" + c.shape; }

// Our logits for the 64 observations against PyTorch's.
void check_parity(const Case& c, const model::Weights& imported, const std::vector<double>& want_fast,
                  const std::vector<double>& want_world, const std::string& tokens_path) {
  const std::vector<uint8_t> tokens = interop::read_token_lines(tokens_path);
  const size_t n = tokens.size() / 256;
  ASSERT_EQ(n, 64u);
  model::Engine engine(std::make_shared<const model::Weights>(imported), {.threads = 2});
  std::vector<float> fast(n * 5);
  std::vector<float> world;
  if (c.format == "mapf-world") {
    ASSERT_TRUE(engine.has_world_head());
    EXPECT_EQ(engine.sre_convention(), tokens::SreConvention::Release);
    std::vector<float> sre(n * 256 * 3);
    for (size_t i = 0; i < n; ++i)
      tokens::sre_features(std::span(tokens).subspan(i * 256, 256), std::span(sre).subspan(i * 768, 768),
                           engine.sre_convention());
    world.resize(n * 256 * 67);
    engine.hybrid(tokens, sre, fast, world);
  } else {
    EXPECT_FALSE(engine.has_world_head());
    engine.fast(tokens, fast);
  }
  ASSERT_EQ(want_fast.size(), fast.size());
  double max_fast = 0;
  int argmax_differs = 0;
  for (size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 5; ++a) max_fast = std::max(max_fast, std::abs(fast[i * 5 + a] - want_fast[i * 5 + a]));
    const auto ours = std::max_element(fast.begin() + i * 5, fast.begin() + i * 5 + 5) - (fast.begin() + i * 5);
    const auto theirs = std::max_element(want_fast.begin() + i * 5, want_fast.begin() + i * 5 + 5) - (want_fast.begin() + i * 5);
    argmax_differs += ours != theirs;
  }
  std::cout << "parity " << stem(c) << (c.compiled ? " (_orig_mod.)" : "") << ": fast max|diff| " << max_fast;
  EXPECT_LE(max_fast, 1e-4) << stem(c);
  EXPECT_EQ(argmax_differs, 0) << stem(c);
  if (!world.empty()) {
    ASSERT_EQ(want_world.size(), world.size());
    double max_world = 0;
    int differs = 0, near_ties = 0;
    for (size_t r = 0; r < n * 256; ++r) {
      const float* o = world.data() + r * 67;
      const double* t = want_world.data() + r * 67;
      for (int v = 0; v < 67; ++v) max_world = std::max(max_world, std::abs(o[v] - t[v]));
      const int ours = static_cast<int>(std::max_element(o, o + 67) - o), theirs = static_cast<int>(std::max_element(t, t + 67) - t);
      if (ours != theirs) {
        // Only a tie closer than the tolerance may break either way.
        if (std::abs(t[ours] - t[theirs]) < 1e-4) ++near_ties;
        else ++differs;
      }
    }
    std::cout << ", world max|diff| " << max_world << " (" << n * 256 << " positions, argmax differs at " << differs
              << ", near-ties " << near_ties << ")";
    EXPECT_LE(max_world, 1e-4) << stem(c);
    EXPECT_EQ(differs, 0) << stem(c);
  }
  std::cout << "\n";
}

bool same_bits(std::span<const float> a, std::span<const float> b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                    [](float x, float y) { return std::bit_cast<uint32_t>(x) == std::bit_cast<uint32_t>(y); });
}

const Case kCases[] = {{"mapf-gpt", "tiny", false, 0},   {"mapf-gpt", "tiny", true, 0},
                       {"mapf-gpt", "small", false, 0},  {"mapf-gpt", "small", true, 0},
                       {"mapf-world", "tiny", false, 2}, {"mapf-world", "tiny", true, 2},
                       {"mapf-world", "small", false, 0}, {"mapf-world", "small", true, 0}};

TEST_F(Checkpoints, ImportedNetworksMatchPyTorch) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(stem(c) + (c.compiled ? "-compiled" : ""));
    interop::ImportOptions o;
    o.backbone_heads = c.backbone_heads;
    const auto imported = interop::import_checkpoint(file(stem(c) + (c.compiled ? "-compiled" : "") + ".pt"),
                                                     interop::parse_checkpoint_format(c.format), o);
    const std::vector<double> world = c.format == "mapf-world" ? doubles(stem(c) + ".world.f64") : std::vector<double>{};
    check_parity(c, imported.weights, doubles(stem(c) + ".fast.f64"), world, file("tokens.txt"));
  }
}

TEST_F(Checkpoints, PublishedShapesImportAndFastOnlyModelsHaveNoWorldHead) {
  // MAPF-GPT-2M's shape (5/5/160) is imported above with its logits checked.
  const auto gpt = interop::import_checkpoint(file("mapf-gpt-small.pt"), CheckpointFormat::MapfGpt);
  EXPECT_FALSE(gpt.weights.config().world);
  EXPECT_EQ(gpt.weights.config().fast_parameter_count(), gpt.weights.parameter_count());
  EXPECT_FALSE(gpt.weights.has("world.tok_emb"));
  EXPECT_NE(gpt.weights.metadata.find("\"imported_from\": \"mapf-gpt\""), std::string::npos) << gpt.weights.metadata;
  // MAPF-GPT-6M and -85M (8/8/256, 12/12/768), as torch.compile'd training saves them.
  for (auto [l, h, d] : {std::tuple{8, 8, 256}, std::tuple{12, 12, 768}}) {
    const std::string name = "published-" + std::to_string(l) + "-" + std::to_string(h) + "-" + std::to_string(d) + ".pt";
    SCOPED_TRACE(name);
    const auto w = interop::import_checkpoint(file(name), CheckpointFormat::MapfGpt);
    EXPECT_EQ(w.weights.config().backbone_layers, l);
    EXPECT_EQ(w.weights.config().backbone_heads, h);
    EXPECT_EQ(w.weights.config().d_model, d);
    EXPECT_EQ(w.weights.tensor("backbone.0.mlp.fc.weight")[7], 0.01f);
  }
}

TEST_F(Checkpoints, EveryRefusalNamesTheTensorOrField) {
  std::ifstream rows(file("refusals.tsv"));
  std::string line;
  int checked = 0;
  while (std::getline(rows, line)) {
    std::istringstream f(line);
    std::string name, format, expect;
    std::getline(f, name, '\t');
    std::getline(f, format, '\t');
    std::getline(f, expect);
    SCOPED_TRACE(name);
    interop::ImportOptions o;
    o.backbone_heads = 2;  // the tiny release shape
    try {
      interop::import_checkpoint(file(name), interop::parse_checkpoint_format(format), o);
      ADD_FAILURE() << name << " was imported, expected: " << expect;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(expect), std::string::npos) << what;
      EXPECT_EQ(what.rfind(file(name), 0), 0u) << "names the file: " << what;
    }
    ++checked;
  }
  EXPECT_GE(checked, 24);
}

TEST_F(Checkpoints, ExportThenImportGivesTheSameTensorsAndTorchLoadsTheExports) {
  const test::TempDir out_dir;  // the exports, beside links to the reference logits and tokens
  for (const auto& entry : fs::directory_iterator(dir_))
    if (entry.path().extension() == ".f64" || entry.path().filename() == "tokens.txt")
      fs::create_symlink(entry.path(), fs::path(out_dir.path()) / entry.path().filename());
  for (const Case& c : kCases) {
    if (c.compiled) continue;
    SCOPED_TRACE(stem(c));
    interop::ImportOptions o;
    o.backbone_heads = c.backbone_heads;
    const auto format = interop::parse_checkpoint_format(c.format);
    const model::Weights first = interop::import_checkpoint(file(stem(c) + ".pt"), format, o).weights;
    // Through the weight file, as `mapfw model import` then `export` would go.
    const std::string mfw = out_dir.file(stem(c) + ".mfw");
    model::Weights written = first;
    model::write_weights(mfw, written);
    const model::Weights loaded = model::read_weights(mfw);
    std::vector<CheckpointFormat> targets = {format};
    if (format == CheckpointFormat::MapfWorld) targets.push_back(CheckpointFormat::MapfGpt);  // its fast path alone
    for (CheckpointFormat to : targets) {
      const std::string out = out_dir.file("export-" + std::string(interop::checkpoint_format_name(to)) + "-" + c.shape +
                                           (to == format ? "" : "-from-world") + ".pt");
      interop::export_checkpoint(loaded, to, out);
      const model::Weights back = interop::import_checkpoint(out, to).weights;  // no --backbone-heads: the export records them
      const model::ModelConfig want = to == format ? loaded.config() : loaded.config().fast_only();
      EXPECT_EQ(back.config(), want) << back.config().describe() << " vs " << want.describe();
      ASSERT_EQ(back.specs().size(), tensor_specs(want).size());
      for (const auto& spec : back.specs())
        EXPECT_TRUE(same_bits(back.tensor(spec.name), loaded.tensor(spec.name))) << spec.name;
    }
  }
  const auto fast_only = interop::import_checkpoint(file("mapf-gpt-tiny.pt"), CheckpointFormat::MapfGpt).weights;
  try {
    interop::export_checkpoint(fast_only, CheckpointFormat::MapfWorld, out_dir.file("never.pt"));
    ADD_FAILURE() << "a fast-only model was exported to the release's format";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no world head"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out_dir.file("never.pt")));
  const auto r = test::run_shell("/usr/bin/python3 " + kScript + " verify " + out_dir.path());
  std::cout << r.out;
  EXPECT_EQ(r.code, 0) << r.out;
}

}  // namespace
}  // namespace mapfw
