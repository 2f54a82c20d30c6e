// A model's name (docs/weights.md, "Model identity"): the SHA-256 of its content,
// the same after `model export` and `model import` although the file's bytes (and
// so its file SHA-256) differ; any changed tensor byte gives another name.
#include <gtest/gtest.h>

#include <bit>
#include <filesystem>

#include "mapfw/core/sha256.hpp"
#include "mapfw/interop/checkpoint.hpp"
#include "mapfw/model/weights.hpp"

using namespace mapfw;

namespace {

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mapfw_identity_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// Written and read back, as every command names a model: by the weights read from the file.
model::Weights written(model::Weights w, const std::string& path) {
  model::write_weights(path, w);
  return model::read_weights(path);
}

}  // namespace

TEST(ModelIdentity, SurvivesExportAndImportInBothFormats) {
  struct Case {
    model::ModelConfig config;
    interop::CheckpointFormat format;
  };
  for (const Case& c : {Case{model::ModelConfig::tiny(), interop::CheckpointFormat::MapfWorld},
                        Case{model::ModelConfig::tiny().fast_only(), interop::CheckpointFormat::MapfGpt}}) {
    const std::string name = interop::checkpoint_format_name(c.format);
    model::Weights original = model::random_weights(c.config, 11);
    original.metadata = R"({"init": "random"})";
    const model::Weights a = written(original, scratch(name + "-a.mfw"));
    const std::string ckpt = scratch(name + ".pt");
    interop::export_checkpoint(a, c.format, ckpt);
    const model::Weights b = written(interop::import_checkpoint(ckpt, c.format).weights, scratch(name + "-b.mfw"));
    EXPECT_NE(a.metadata, b.metadata) << "the import records its source: the files differ";
    EXPECT_NE(sha256_hex(a.file_bytes()), sha256_hex(b.file_bytes())) << name;
    EXPECT_EQ(model::content_sha256(a), model::content_sha256(b)) << name;
    EXPECT_TRUE(is_sha256_hex(model::content_sha256(a)));
  }
}

TEST(ModelIdentity, AnyTensorByteOrConfigFieldChangesTheName) {
  const model::Weights base = model::random_weights(model::ModelConfig::tiny(), 12);
  const std::string name = model::content_sha256(base);
  model::Weights other = base;
  other.metadata = "another description";
  EXPECT_EQ(model::content_sha256(other), name) << "metadata is not content";
  for (const auto& spec : {base.specs().front(), base.specs()[base.specs().size() / 2], base.specs().back()}) {
    model::Weights changed = base;
    auto t = changed.tensor(spec.name);
    t[t.size() - 1] = std::bit_cast<float>(std::bit_cast<uint32_t>(t[t.size() - 1]) ^ 1u);  // the lowest bit of one float
    EXPECT_NE(model::content_sha256(changed), name) << spec.name;
  }
  model::ModelConfig eps = model::ModelConfig::tiny();
  eps.ln_eps = 2e-5f;  // the same tensors under another configuration
  model::Weights reconfigured(eps);
  for (const auto& spec : base.specs()) {
    const auto from = base.tensor(spec.name);
    std::copy(from.begin(), from.end(), reconfigured.tensor(spec.name).begin());
  }
  EXPECT_NE(model::content_sha256(reconfigured), name);
}
