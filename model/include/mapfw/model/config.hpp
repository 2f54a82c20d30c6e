#pragma once
// The MAPF-World network configuration (SPEC §5, docs/weights.md). It is stored
// in every weight file, so the engine never assumes a size: the named presets
// below exist only to create new (random or to-be-trained) weights.
#include <cstdint>
#include <string>

#include "mapfw/tokens/sre.hpp"

namespace mapfw::model {

struct ModelConfig {
  int vocab = 67;
  int seq_len = 256;
  int d_model = 160;
  int backbone_layers = 5;
  int backbone_heads = 5;
  int world_layers = 4;
  int world_heads = 4;
  int mlp_ratio = 4;
  float ln_eps = 1e-5f;   // LayerNorm of the fast path and the backbone
  float rms_eps = 1e-8f;  // RMSNorm of the world branch
  float rope_base = 10000.0f;
  // false: a fast-only model (an imported MAPF-GPT network): no world embedding,
  // SRE, world blocks or head; only the Fast modes can run it.
  bool world = true;
  // Which vector the SRE gives agent-block offsets 4..9 (tokens/sre.hpp): ours
  // (the paper's displacement) or the authors' release's (the position), so an
  // imported release checkpoint sees the inputs it was trained on.
  tokens::SreConvention sre = tokens::SreConvention::Paper;

  // The authors' release: "small" (~2.85M parameters, the 3M model) and "base" (~4.08M).
  static ModelConfig small();
  static ModelConfig base();
  // A few-thousand-times cheaper network for tests and CPU runs.
  static ModelConfig tiny();
  // "tiny", "small" or "base"; throws std::invalid_argument naming the bad name.
  static ModelConfig preset(const std::string& name);

  int backbone_head_dim() const { return d_model / backbone_heads; }
  int world_head_dim() const { return world_heads > 0 ? d_model / world_heads : 0; }
  // validate() bounds d_model and mlp_ratio so that this product fits an int.
  int mlp_width() const { return d_model * mlp_ratio; }

  // Throws std::invalid_argument when the sizes cannot form the network
  // (e.g. heads not dividing d_model, odd RoPE head dimension) or exceed the
  // bounds below (so that every size product fits 64 bits, and mlp_width() an int).
  void validate() const;
  static constexpr int kMaxWidth = 1 << 16;   // d_model, vocab
  static constexpr int kMaxLayers = 1 << 12;  // backbone_layers, world_layers
  static constexpr int kMaxMlpRatio = 64;

  // A fast-only copy of this configuration (no world branch).
  ModelConfig fast_only() const;

  // Parameter counts (every tensor of docs/weights.md; the fast path alone is
  // the fast embeddings, the backbone and the final LayerNorm; its head is tied).
  int64_t parameter_count() const;
  int64_t fast_parameter_count() const;

  // e.g. "d160 backbone 5x5 world 4x4 vocab 67 seq 256" ("world none" for a fast-only model)
  std::string describe() const;

  friend bool operator==(const ModelConfig&, const ModelConfig&) = default;
};

// Fixed facts of the MAPF-GPT observation the network reads (SPEC §4).
inline constexpr int kFastActionLogits = 5;  // fast head: the first 5 vocabulary entries
inline constexpr int kReadoutPosition = 255; // fast head reads the last (pad) position
inline constexpr int kSreFeatures = 3;       // (r, sin theta, cos theta)
inline constexpr int kFirstPad = 251;        // positions 251..255 are pads (no SRE)

}  // namespace mapfw::model
