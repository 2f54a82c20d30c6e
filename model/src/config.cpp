#include "mapfw/model/config.hpp"

#include <stdexcept>

#include "mapfw/model/tensor_table.hpp"

namespace mapfw::model {

ModelConfig ModelConfig::small() { return ModelConfig{}; }

ModelConfig ModelConfig::base() {
  ModelConfig c;
  c.world_layers = 8;
  c.world_heads = 8;
  return c;
}

ModelConfig ModelConfig::tiny() {
  ModelConfig c;
  c.d_model = 64;
  c.backbone_layers = 2;
  c.backbone_heads = 2;
  c.world_layers = 1;
  c.world_heads = 2;
  return c;
}

ModelConfig ModelConfig::preset(const std::string& name) {
  if (name == "tiny") return tiny();
  if (name == "small") return small();
  if (name == "base") return base();
  throw std::invalid_argument("unknown model preset '" + name + "' (expected tiny, small or base)");
}

ModelConfig ModelConfig::fast_only() const {
  ModelConfig c = *this;
  c.world = false;
  c.world_layers = 0;
  c.world_heads = 0;
  c.sre = tokens::SreConvention::Paper;
  return c;
}

void ModelConfig::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("model config: " + what); };
  if (vocab < kFastActionLogits) fail("vocab must be at least " + std::to_string(kFastActionLogits));
  if (vocab > kMaxWidth) fail("vocab " + std::to_string(vocab) + " exceeds " + std::to_string(kMaxWidth));
  if (seq_len != kReadoutPosition + 1) fail("seq_len must be " + std::to_string(kReadoutPosition + 1));
  if (d_model <= 0 || mlp_ratio <= 0) fail("d_model and mlp_ratio must be positive");
  if (d_model > kMaxWidth) fail("d_model " + std::to_string(d_model) + " exceeds " + std::to_string(kMaxWidth));
  if (mlp_ratio > kMaxMlpRatio) fail("mlp_ratio " + std::to_string(mlp_ratio) + " exceeds " + std::to_string(kMaxMlpRatio));
  if (backbone_layers < 1 || world_layers < 0) fail("need at least one backbone layer");
  if (backbone_layers > kMaxLayers || world_layers > kMaxLayers)
    fail("more than " + std::to_string(kMaxLayers) + " layers");
  if (backbone_heads <= 0 || d_model % backbone_heads != 0) fail("backbone_heads must divide d_model");
  if (!(ln_eps > 0) || !(rms_eps > 0) || !(rope_base > 1)) fail("eps must be > 0 and rope_base > 1");
  if (!world) {
    if (world_layers != 0 || world_heads != 0) fail("a fast-only model has world_layers = world_heads = 0");
    return;
  }
  if (world_heads <= 0 || d_model % world_heads != 0) fail("world_heads must divide d_model");
  if (world_head_dim() % 2 != 0) fail("world head dimension must be even (RoPE rotates pairs)");
}

// Counted over the tensor table (tensor_table.hpp), the one list of the file's tensors.
int64_t ModelConfig::fast_parameter_count() const { return stored_parameter_count(*this, false); }

int64_t ModelConfig::parameter_count() const { return stored_parameter_count(*this, world); }

std::string ModelConfig::describe() const {
  const std::string w = world ? std::to_string(world_layers) + "x" + std::to_string(world_heads) +
                                    (sre == tokens::SreConvention::Release ? " (release SRE)" : "")
                              : std::string("none");
  return "d" + std::to_string(d_model) + " backbone " + std::to_string(backbone_layers) + "x" +
         std::to_string(backbone_heads) + " world " + w + " vocab " + std::to_string(vocab) + " seq " +
         std::to_string(seq_len);
}

}  // namespace mapfw::model
