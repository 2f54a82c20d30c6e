#pragma once
// The MAPF-World network in the libtorch C++ frontend (SPEC §5, docs/weights.md).
// Parameter names as torch reports them (named_parameters) are exactly the tensor
// names of the engine's weight file, so export and import are a name-by-name copy.
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "mapfw/model/config.hpp"

namespace mapfw::train {

// torch::softmax(x, -1) with the trainer's own CPU kernels for float32 and bf16 (float
// arithmetic inside) and their one-sweep backward pass; other devices and types go to torch.
torch::Tensor row_softmax(const torch::Tensor& x);

// softmax(q k^T / sqrt(hd)) v over the qkv Linear's packed output [B, T, 3, H, hd] (q, k, v
// along dim 2), as [B, T, H, hd], on the trainer's AVX512_BF16 kernels (attention_kernels.hpp):
// bf16 CPU tensors only, no dropout. packed_attention_fits says where it applies; elsewhere
// the attention is libtorch's products and row_softmax.
// torch::gelu(x) (the exact erf form) with the trainer's own CPU kernels for bf16 tensors
// (float arithmetic inside, gelu_kernels.hpp) and their backward; other types go to torch.
torch::Tensor exact_gelu(const torch::Tensor& x);

bool packed_attention_fits(const torch::Tensor& packed);
torch::Tensor packed_attention(const torch::Tensor& packed);

// LayerNorm with a weight and no bias (the backbone and the fast path).
class LayerNormNoBiasImpl : public torch::nn::Module {
 public:
  LayerNormNoBiasImpl(int64_t dim, double eps);
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor weight;

 private:
  int64_t dim_;
  double eps_;
};
TORCH_MODULE(LayerNormNoBias);

// RMSNorm with a weight (the world branch).
class RmsNormImpl : public torch::nn::Module {
 public:
  RmsNormImpl(int64_t dim, double eps);
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor weight;

 private:
  double eps_;
};
TORCH_MODULE(RmsNorm);

// Non-causal multi-head self-attention; q, k, v packed in that order in `qkv`,
// heads contiguous inside each. With `rope`, 1-D rotary embedding (rotate-half on
// the pairs (d, d + head_dim/2)) over sequence positions is applied to q and k.
class SelfAttentionImpl : public torch::nn::Module {
 public:
  SelfAttentionImpl(int64_t dim, int64_t heads, bool bias, bool rope, int64_t seq_len, double rope_base,
                    double dropout);
  torch::Tensor forward(const torch::Tensor& x);
  // The output at the last position only ([B, 1, D]): its query against every key and value.
  torch::Tensor forward_last(const torch::Tensor& x);
  // Whether forward may use packed_attention (where it fits); on by default.
  void set_own_attention(bool on) { own_attention_ = on; }
  torch::nn::Linear qkv{nullptr}, proj{nullptr};

 private:
  int64_t heads_, head_dim_;
  bool rope_, own_attention_ = true;
  double dropout_;
  torch::Tensor rope_cos_, rope_sin_;  // [T, head_dim] buffers
};
TORCH_MODULE(SelfAttention);

class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(int64_t dim, int64_t hidden, bool bias, double dropout);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear fc{nullptr}, proj{nullptr};

 private:
  double dropout_;
};
TORCH_MODULE(Mlp);

// Pre-norm GPT block of the shared backbone: LayerNorm (weight only), no biases.
class BackboneBlockImpl : public torch::nn::Module {
 public:
  BackboneBlockImpl(const model::ModelConfig& config, double dropout);
  torch::Tensor forward(const torch::Tensor& x);
  // forward(x) at the last position only ([B, 1, D]), for a last block whose other outputs
  // nobody reads (the fast head reads position 255 alone): the same function, at 1/T of
  // the attention, projection and MLP work.
  torch::Tensor forward_last(const torch::Tensor& x);
  LayerNormNoBias ln1{nullptr}, ln2{nullptr};
  SelfAttention attn{nullptr};
  Mlp mlp{nullptr};
};
TORCH_MODULE(BackboneBlock);

// Pre-norm block of the world branch: RMSNorm, Linear with biases, RoPE attention.
class WorldBlockImpl : public torch::nn::Module {
 public:
  WorldBlockImpl(const model::ModelConfig& config, double dropout);
  torch::Tensor forward(const torch::Tensor& x);
  RmsNorm norm1{nullptr}, norm2{nullptr};
  SelfAttention attn{nullptr};
  Mlp mlp{nullptr};
};
TORCH_MODULE(WorldBlock);

// The fast-path input: token embedding (tied with the action head) + learned positions.
class FastInputImpl : public torch::nn::Module {
 public:
  explicit FastInputImpl(const model::ModelConfig& config);
  torch::Tensor tok_emb, pos_emb;
  LayerNormNoBias ln_f{nullptr};
};
TORCH_MODULE(FastInput);

// The world path: its own embedding + SRE, the world blocks, the final norm and head.
class WorldBranchImpl : public torch::nn::Module {
 public:
  WorldBranchImpl(const model::ModelConfig& config, double dropout);
  torch::Tensor tok_emb;
  torch::nn::Linear sre{nullptr};
  std::vector<WorldBlock> blocks;  // registered as "0", "1", ...
  RmsNorm norm_f{nullptr};
  torch::nn::Linear head{nullptr};
};
TORCH_MODULE(WorldBranch);

struct NetOutput {
  torch::Tensor fast_logits;   // [B, 5]
  torch::Tensor world_logits;  // [B, 256, 67]
};

class MapfWorldNetImpl : public torch::nn::Module {
 public:
  // `dropout` applies to embeddings, attention weights and residual branches while training.
  explicit MapfWorldNetImpl(const model::ModelConfig& config, double dropout = 0.0);

  // tokens: int64 [B, 256]. Returns the 5 action logits read at position 255.
  torch::Tensor forward_fast(const torch::Tensor& tokens);
  // tokens: int64 [B, 256]; sre: float [B, 256, 3] from mapfw::tokens::sre_features.
  torch::Tensor forward_world(const torch::Tensor& tokens, const torch::Tensor& sre);
  // Both paths, the two inputs concatenated along the batch through one backbone pass.
  NetOutput forward_joint(const torch::Tensor& tokens, const torch::Tensor& sre);

  const model::ModelConfig& config() const { return config_; }
  // GPT-2 style init of the fast path and backbone (the world branch keeps torch's defaults).
  void reset_gpt_init(uint64_t seed);
  // Every attention layer's SelfAttention::set_own_attention (the trainer's --attention).
  void set_own_attention(bool on);

  FastInput fast{nullptr};
  torch::nn::ModuleList backbone{nullptr};
  WorldBranch world{nullptr};

 private:
  torch::Tensor fast_embed(const torch::Tensor& tokens);
  torch::Tensor world_embed(const torch::Tensor& tokens, const torch::Tensor& sre);
  torch::Tensor run_backbone(torch::Tensor x);
  // The backbone where only the last position of the output is read ([B, 1, D]).
  torch::Tensor run_backbone_last(torch::Tensor x);
  torch::Tensor fast_head(const torch::Tensor& x);
  torch::Tensor world_head(torch::Tensor x);

  model::ModelConfig config_;
  double dropout_;
  torch::Tensor sre_pad_mask_;  // [256, 1]: 1 on the 251 observation positions, 0 on the pads
};
TORCH_MODULE(MapfWorldNet);

// Parameter count (fast path alone = tok_emb + pos_emb + backbone + ln_f).
struct ParamCount {
  int64_t total = 0;
  int64_t fast_path = 0;
};
ParamCount count_parameters(MapfWorldNet& net);

}  // namespace mapfw::train
