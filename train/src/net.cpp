// The MAPF-World network (libtorch). Shapes and names follow the model contract
// in docs/weights.md; the Eigen engine (model/) computes the same function.
#include "mapfw/train/net.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Parallel.h>
#include <torch/version.h>

#include "attention_kernels.hpp"
#include "gelu_kernels.hpp"
#include "softmax_kernels.hpp"

namespace mapfw::train {

namespace {

torch::Tensor rotate_half(const torch::Tensor& x) {
  const int64_t half = x.size(-1) / 2;
  return torch::cat({-x.narrow(-1, half, half), x.narrow(-1, 0, half)}, -1);
}

// Softmax over the last dimension with the trainer's own CPU kernels (softmax_kernels.hpp):
// the same function as torch::softmax, float arithmetic inside for bf16 tensors too, and the
// backward pass in one sweep over the saved output and the incoming gradient.
class RowSoftmax : public torch::autograd::Function<RowSoftmax> {
 public:
  static bool handles(const torch::Tensor& x) {
    return x.device().is_cpu() && (x.scalar_type() == torch::kFloat32 || x.scalar_type() == torch::kBFloat16) &&
           x.dim() >= 1 && x.size(-1) > 0;
  }

  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& input) {
    auto x = input.contiguous();
    auto y = torch::empty_like(x);
    const int64_t n = x.size(-1), rows = x.numel() / n;
    at::parallel_for(0, rows, 64, [&](int64_t begin, int64_t end) {
      if (x.scalar_type() == torch::kFloat32) {
        kernels::softmax_rows(x.data_ptr<float>(), y.data_ptr<float>(), begin, end, n);
      } else {
        kernels::softmax_rows(reinterpret_cast<const uint16_t*>(x.data_ptr<at::BFloat16>()),
                              reinterpret_cast<uint16_t*>(y.data_ptr<at::BFloat16>()), begin, end, n);
      }
    });
    ctx->save_for_backward({y});
    return y;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto y = ctx->get_saved_variables()[0];
    const auto dy = grads[0].to(y.scalar_type()).contiguous();
    auto dx = torch::empty_like(y);
    const int64_t n = y.size(-1), rows = y.numel() / n;
    at::parallel_for(0, rows, 64, [&](int64_t begin, int64_t end) {
      if (y.scalar_type() == torch::kFloat32) {
        kernels::softmax_backward_rows(y.data_ptr<float>(), dy.data_ptr<float>(), dx.data_ptr<float>(), begin, end, n);
      } else {
        kernels::softmax_backward_rows(reinterpret_cast<const uint16_t*>(y.data_ptr<at::BFloat16>()),
                                       reinterpret_cast<const uint16_t*>(dy.data_ptr<at::BFloat16>()),
                                       reinterpret_cast<uint16_t*>(dx.data_ptr<at::BFloat16>()), begin, end, n);
      }
    });
    return {dx};
  }
};

// GELU on bf16 CPU tensors with the own kernels; saves its input for the backward pass.
class Bf16Gelu : public torch::autograd::Function<Bf16Gelu> {
 public:
  static bool handles(const torch::Tensor& x) { return x.device().is_cpu() && x.scalar_type() == torch::kBFloat16; }

  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& input) {
    auto x = input.contiguous();
    auto y = torch::empty_like(x);
    const auto* in = reinterpret_cast<const uint16_t*>(x.data_ptr<at::BFloat16>());
    auto* out = reinterpret_cast<uint16_t*>(y.data_ptr<at::BFloat16>());
    at::parallel_for(0, x.numel(), 1 << 14, [&](int64_t begin, int64_t end) { kernels::gelu_forward(in, out, begin, end); });
    ctx->save_for_backward({x});
    return y;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto x = ctx->get_saved_variables()[0];
    const auto dy = grads[0].to(torch::kBFloat16).contiguous();
    auto dx = torch::empty_like(x);
    const auto* in = reinterpret_cast<const uint16_t*>(x.data_ptr<at::BFloat16>());
    const auto* g = reinterpret_cast<const uint16_t*>(dy.data_ptr<at::BFloat16>());
    auto* out = reinterpret_cast<uint16_t*>(dx.data_ptr<at::BFloat16>());
    at::parallel_for(0, x.numel(), 1 << 14,
                     [&](int64_t begin, int64_t end) { kernels::gelu_backward(in, g, out, begin, end); });
    return {dx};
  }
};

// The attention of every (row, head) of a packed [B, T, 3, H, hd] bf16 tensor on the trainer's
// own kernels; saves the bf16 probabilities (in pairs of query rows, [B, H, T/2, T] words) for
// the backward pass, which writes the gradient of the whole packed tensor in one go.
class PackedAttention : public torch::autograd::Function<PackedAttention> {
 public:
  static kernels::AttentionHead head(const torch::Tensor& packed, int64_t b, int64_t h) {
    const int64_t T = packed.size(1), H = packed.size(3), hd = packed.size(4);
    const auto* base = reinterpret_cast<const uint16_t*>(packed.data_ptr<at::BFloat16>()) + b * T * 3 * H * hd + h * hd;
    return {base, base + H * hd, base + 2 * H * hd, 3 * H * hd, T, hd,
            static_cast<float>(1.0 / std::sqrt(static_cast<double>(hd)))};
  }

  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& input) {
    const auto packed = input.contiguous();
    const int64_t B = packed.size(0), T = packed.size(1), H = packed.size(3), hd = packed.size(4);
    auto y = torch::empty({B, T, H, hd}, packed.options());
    auto probs = torch::empty({B, H, T / 2, T}, packed.options().dtype(torch::kInt32));
    auto* out = reinterpret_cast<uint16_t*>(y.data_ptr<at::BFloat16>());
    auto* p = reinterpret_cast<uint32_t*>(probs.data_ptr<int32_t>());
    at::parallel_for(0, B * H, 1, [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) {
        const int64_t b = i / H, h = i % H;
        kernels::bf16_attention_forward(head(packed, b, h), out + b * T * H * hd + h * hd, H * hd,
                                        p + i * (T / 2) * T);
      }
    });
    ctx->save_for_backward({packed, probs});
    return y;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto& packed = saved[0];
    const auto& probs = saved[1];
    const auto dy = grads[0].to(torch::kBFloat16).contiguous();
    const int64_t B = packed.size(0), T = packed.size(1), H = packed.size(3), hd = packed.size(4);
    auto dpacked = torch::empty_like(packed);
    const auto* g = reinterpret_cast<const uint16_t*>(dy.data_ptr<at::BFloat16>());
    const auto* p = reinterpret_cast<const uint32_t*>(probs.data_ptr<int32_t>());
    auto* d = reinterpret_cast<uint16_t*>(dpacked.data_ptr<at::BFloat16>());
    at::parallel_for(0, B * H, 1, [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) {
        const int64_t b = i / H, h = i % H;
        uint16_t* dq = d + b * T * 3 * H * hd + h * hd;
        kernels::bf16_attention_backward(head(packed, b, h), g + b * T * H * hd + h * hd, H * hd,
                                         p + i * (T / 2) * T, dq, dq + H * hd, dq + 2 * H * hd, 3 * H * hd);
      }
    });
    return {dpacked};
  }
};

// Non-causal softmax attention over [B, H, T, hd] inputs.
torch::Tensor attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v, double dropout,
                        bool training) {
#if TORCH_VERSION_MAJOR >= 2
  // Fused kernels (flash / memory-efficient) where the installed PyTorch has them.
  return at::scaled_dot_product_attention(q, k, v, {}, training ? dropout : 0.0);
#else
  // The 1/sqrt(hd) scale goes on q ([B, H, T, hd]) rather than on the scores ([B, H, T, T], T = 256
  // is 8x hd in `tiny`): the same function up to rounding, one pass over the largest tensor fewer in
  // the forward and in the backward pass.
  const double scale = 1.0 / std::sqrt(static_cast<double>(q.size(-1)));
  auto weights = row_softmax(torch::matmul(q * scale, k.transpose(-2, -1)));
  weights = torch::dropout(weights, dropout, training);
  return torch::matmul(weights, v);
#endif
}

}  // namespace

torch::Tensor exact_gelu(const torch::Tensor& x) {
  if (!Bf16Gelu::handles(x)) return torch::gelu(x);
  return Bf16Gelu::apply(x);
}

bool packed_attention_fits(const torch::Tensor& packed) {
  return packed.device().is_cpu() && packed.scalar_type() == torch::kBFloat16 && packed.dim() == 5 &&
         packed.size(2) == 3 && kernels::bf16_attention_fits(packed.size(1), packed.size(4)) &&
         kernels::bf16_attention_available();
}

torch::Tensor packed_attention(const torch::Tensor& packed) {
  if (!packed_attention_fits(packed)) throw std::invalid_argument("packed_attention: not a packed bf16 CPU tensor it fits");
  return PackedAttention::apply(packed);
}

torch::Tensor row_softmax(const torch::Tensor& x) {
  if (!RowSoftmax::handles(x)) return torch::softmax(x, -1);
  return RowSoftmax::apply(x);
}

LayerNormNoBiasImpl::LayerNormNoBiasImpl(int64_t dim, double eps) : dim_(dim), eps_(eps) {
  weight = register_parameter("weight", torch::ones({dim}));
}

torch::Tensor LayerNormNoBiasImpl::forward(const torch::Tensor& x) {
  return torch::layer_norm(x, {dim_}, weight, {}, eps_);
}

RmsNormImpl::RmsNormImpl(int64_t dim, double eps) : eps_(eps) {
  weight = register_parameter("weight", torch::ones({dim}));
}

torch::Tensor RmsNormImpl::forward(const torch::Tensor& x) {
  // Normalise in float32 even under autocast: eps 1e-8 is below bf16 resolution.
  auto xf = x.to(torch::kFloat32);
  auto normed = xf * torch::rsqrt(xf.pow(2).mean(-1, true) + eps_);
  return normed.to(x.scalar_type()) * weight;
}

SelfAttentionImpl::SelfAttentionImpl(int64_t dim, int64_t heads, bool bias, bool rope, int64_t seq_len,
                                     double rope_base, double dropout)
    : heads_(heads), head_dim_(dim / heads), rope_(rope), dropout_(dropout) {
  if (dim % heads != 0) throw std::invalid_argument("d_model must be a multiple of the head count");
  if (rope && head_dim_ % 2 != 0) throw std::invalid_argument("RoPE needs an even head dimension");
  qkv = register_module("qkv", torch::nn::Linear(torch::nn::LinearOptions(dim, 3 * dim).bias(bias)));
  proj = register_module("proj", torch::nn::Linear(torch::nn::LinearOptions(dim, dim).bias(bias)));
  if (rope) {
    const int64_t half = head_dim_ / 2;
    auto inv_freq = torch::pow(rope_base, -torch::arange(0, half, torch::kFloat64) * 2.0 / head_dim_);
    auto angles = torch::outer(torch::arange(0, seq_len, torch::kFloat64), inv_freq);  // [T, half]
    auto both = torch::cat({angles, angles}, -1);
    rope_cos_ = register_buffer("rope_cos", both.cos().to(torch::kFloat32));
    rope_sin_ = register_buffer("rope_sin", both.sin().to(torch::kFloat32));
  }
}

torch::Tensor SelfAttentionImpl::forward(const torch::Tensor& x) {
  const int64_t batch = x.size(0), length = x.size(1), dim = x.size(2);
  auto packed = qkv(x).view({batch, length, 3, heads_, head_dim_});
  if (own_attention_ && (!is_training() || dropout_ == 0.0) && packed_attention_fits(packed)) {
    // bf16 (CPU autocast) without attention dropout: the own kernels, on q, k, v where the
    // Linear put them; RoPE rotates q and k in the same [B, T, H, hd] layout.
    if (rope_) {
      auto cos = rope_cos_.narrow(0, 0, length).unsqueeze(1);  // [T, 1, hd]
      auto sin = rope_sin_.narrow(0, 0, length).unsqueeze(1);
      auto q = packed.select(2, 0), k = packed.select(2, 1);
      q = (q * cos + rotate_half(q) * sin).to(packed.scalar_type());
      k = (k * cos + rotate_half(k) * sin).to(packed.scalar_type());
      packed = torch::stack({q, k, packed.select(2, 2)}, 2);
    }
    auto y = packed_attention(packed).view({batch, length, dim});
    return torch::dropout(proj(y), dropout_, is_training());
  }
  auto q = packed.select(2, 0).transpose(1, 2);  // [B, H, T, hd]
  auto k = packed.select(2, 1).transpose(1, 2);
  auto v = packed.select(2, 2).transpose(1, 2);
  if (rope_) {
    auto cos = rope_cos_.narrow(0, 0, length);
    auto sin = rope_sin_.narrow(0, 0, length);
    q = q * cos + rotate_half(q) * sin;
    k = k * cos + rotate_half(k) * sin;
    q = q.to(v.scalar_type());
    k = k.to(v.scalar_type());
  }
  auto y = attention(q, k, v, dropout_, is_training());
  y = y.transpose(1, 2).reshape({batch, length, dim});
  return torch::dropout(proj(y), dropout_, is_training());
}

torch::Tensor SelfAttentionImpl::forward_last(const torch::Tensor& x) {
  const int64_t batch = x.size(0), length = x.size(1), dim = x.size(2);
  auto packed = qkv(x).view({batch, length, 3, heads_, head_dim_});
  auto q = packed.select(2, 0).narrow(1, length - 1, 1).transpose(1, 2);  // [B, H, 1, hd]
  auto k = packed.select(2, 1).transpose(1, 2);                           // [B, H, T, hd]
  auto v = packed.select(2, 2).transpose(1, 2);
  if (rope_) {
    auto cos = rope_cos_.narrow(0, 0, length);
    auto sin = rope_sin_.narrow(0, 0, length);
    q = (q * cos.narrow(0, length - 1, 1) + rotate_half(q) * sin.narrow(0, length - 1, 1)).to(v.scalar_type());
    k = (k * cos + rotate_half(k) * sin).to(v.scalar_type());
  }
  auto y = attention(q, k, v, dropout_, is_training());
  y = y.transpose(1, 2).reshape({batch, 1, dim});
  return torch::dropout(proj(y), dropout_, is_training());
}

MlpImpl::MlpImpl(int64_t dim, int64_t hidden, bool bias, double dropout) : dropout_(dropout) {
  fc = register_module("fc", torch::nn::Linear(torch::nn::LinearOptions(dim, hidden).bias(bias)));
  proj = register_module("proj", torch::nn::Linear(torch::nn::LinearOptions(hidden, dim).bias(bias)));
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x) {
  // torch::gelu without an approximation argument is the exact erf form; exact_gelu is it, on
  // the own kernels for bf16.
  return torch::dropout(proj(exact_gelu(fc(x))), dropout_, is_training());
}

BackboneBlockImpl::BackboneBlockImpl(const model::ModelConfig& c, double dropout) {
  ln1 = register_module("ln1", LayerNormNoBias(c.d_model, c.ln_eps));
  attn = register_module("attn", SelfAttention(c.d_model, c.backbone_heads, false, false, c.seq_len, c.rope_base,
                                               dropout));
  ln2 = register_module("ln2", LayerNormNoBias(c.d_model, c.ln_eps));
  mlp = register_module("mlp", Mlp(c.d_model, c.mlp_ratio * c.d_model, false, dropout));
}

torch::Tensor BackboneBlockImpl::forward(const torch::Tensor& x) {
  auto h = x + attn(ln1(x));
  return h + mlp(ln2(h));
}

torch::Tensor BackboneBlockImpl::forward_last(const torch::Tensor& x) {
  const int64_t length = x.size(1);
  auto h = x.narrow(1, length - 1, 1) + attn->forward_last(ln1(x));
  return h + mlp(ln2(h));
}

WorldBlockImpl::WorldBlockImpl(const model::ModelConfig& c, double dropout) {
  norm1 = register_module("norm1", RmsNorm(c.d_model, c.rms_eps));
  attn = register_module("attn", SelfAttention(c.d_model, c.world_heads, true, true, c.seq_len, c.rope_base,
                                               dropout));
  norm2 = register_module("norm2", RmsNorm(c.d_model, c.rms_eps));
  mlp = register_module("mlp", Mlp(c.d_model, c.mlp_ratio * c.d_model, true, dropout));
}

torch::Tensor WorldBlockImpl::forward(const torch::Tensor& x) {
  auto h = x + attn(norm1(x));
  return h + mlp(norm2(h));
}

FastInputImpl::FastInputImpl(const model::ModelConfig& c) {
  tok_emb = register_parameter("tok_emb", torch::randn({c.vocab, c.d_model}) * 0.02);
  pos_emb = register_parameter("pos_emb", torch::randn({c.seq_len, c.d_model}) * 0.02);
  ln_f = register_module("ln_f", LayerNormNoBias(c.d_model, c.ln_eps));
}

WorldBranchImpl::WorldBranchImpl(const model::ModelConfig& c, double dropout) {
  tok_emb = register_parameter("tok_emb", torch::randn({c.vocab, c.d_model}) * 0.02);
  sre = register_module("sre", torch::nn::Linear(torch::nn::LinearOptions(3, c.d_model).bias(true)));
  for (int j = 0; j < c.world_layers; ++j) {
    blocks.push_back(register_module(std::to_string(j), WorldBlock(c, dropout)));
  }
  norm_f = register_module("norm_f", RmsNorm(c.d_model, c.rms_eps));
  head = register_module("head", torch::nn::Linear(torch::nn::LinearOptions(c.d_model, c.vocab).bias(true)));
}

MapfWorldNetImpl::MapfWorldNetImpl(const model::ModelConfig& config, double dropout) : config_(config), dropout_(dropout) {
  fast = register_module("fast", FastInput(config));
  backbone = register_module("backbone", torch::nn::ModuleList());
  for (int i = 0; i < config.backbone_layers; ++i) backbone->push_back(BackboneBlock(config, dropout));
  world = register_module("world", WorldBranch(config, dropout));
  auto mask = torch::zeros({config.seq_len, 1});
  mask.narrow(0, 0, config.seq_len - 5).fill_(1.0f);
  sre_pad_mask_ = register_buffer("sre_pad_mask", mask);
  reset_gpt_init(0);
}

void MapfWorldNetImpl::reset_gpt_init(uint64_t seed) {
  torch::NoGradGuard no_grad;
  auto generator = at::make_generator<at::CPUGeneratorImpl>(seed);
  auto normal = [&](torch::Tensor& t, double std) {
    auto values = at::normal(0.0, std, t.sizes(), generator, torch::TensorOptions().dtype(torch::kFloat32));
    t.copy_(values);
  };
  const double residual_std = 0.02 / std::sqrt(2.0 * config_.backbone_layers);
  normal(fast->tok_emb, 0.02);
  normal(fast->pos_emb, 0.02);
  normal(world->tok_emb, 0.02);
  for (const auto& module : *backbone) {
    auto block = module->as<BackboneBlockImpl>();
    normal(block->attn->qkv->weight, 0.02);
    normal(block->attn->proj->weight, residual_std);
    normal(block->mlp->fc->weight, 0.02);
    normal(block->mlp->proj->weight, residual_std);
  }
  // The world branch keeps torch's default Linear init, U(-1/sqrt(fan_in), 1/sqrt(fan_in))
  // for weight and bias (as the release does), redrawn here so that the seed fixes every weight.
  auto torch_default = [&](torch::nn::Linear& linear) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(linear->weight.size(1)));
    linear->weight.copy_(at::rand(linear->weight.sizes(), generator) * (2 * bound) - bound);
    if (linear->bias.defined()) linear->bias.copy_(at::rand(linear->bias.sizes(), generator) * (2 * bound) - bound);
  };
  torch_default(world->sre);
  for (auto& block : world->blocks) {
    torch_default(block->attn->qkv);
    torch_default(block->attn->proj);
    torch_default(block->mlp->fc);
    torch_default(block->mlp->proj);
  }
  torch_default(world->head);
}

void MapfWorldNetImpl::set_own_attention(bool on) {
  for (const auto& module : modules(/*include_self=*/false)) {
    if (auto* attention = dynamic_cast<SelfAttentionImpl*>(module.get())) attention->set_own_attention(on);
  }
}

torch::Tensor MapfWorldNetImpl::fast_embed(const torch::Tensor& tokens) {
  auto x = torch::embedding(fast->tok_emb, tokens) + fast->pos_emb.narrow(0, 0, tokens.size(1));
  return torch::dropout(x, dropout_, is_training());
}

torch::Tensor MapfWorldNetImpl::world_embed(const torch::Tensor& tokens, const torch::Tensor& sre) {
  auto spatial = world->sre(sre) * sre_pad_mask_;  // the bias, too, is zero on the pads
  auto x = torch::embedding(world->tok_emb, tokens) + spatial;
  return torch::dropout(x, dropout_, is_training());
}

torch::Tensor MapfWorldNetImpl::run_backbone(torch::Tensor x) {
  for (const auto& module : *backbone) x = module->as<BackboneBlockImpl>()->forward(x);
  return x;
}

torch::Tensor MapfWorldNetImpl::run_backbone_last(torch::Tensor x) {
  const auto layers = static_cast<int64_t>(backbone->size());
  for (int64_t i = 0; i + 1 < layers; ++i) x = backbone[i]->as<BackboneBlockImpl>()->forward(x);
  return layers > 0 ? backbone[layers - 1]->as<BackboneBlockImpl>()->forward_last(x) : x.narrow(1, x.size(1) - 1, 1);
}

torch::Tensor MapfWorldNetImpl::fast_head(const torch::Tensor& x) {
  auto last = fast->ln_f(x.select(1, x.size(1) - 1));  // [B, D]: the last position
  return torch::matmul(last, fast->tok_emb.t()).narrow(1, 0, 5);
}

torch::Tensor MapfWorldNetImpl::world_head(torch::Tensor x) {
  for (auto& block : world->blocks) x = block->forward(x);
  return world->head(world->norm_f(x));
}

torch::Tensor MapfWorldNetImpl::forward_fast(const torch::Tensor& tokens) {
  return fast_head(run_backbone_last(fast_embed(tokens)));
}

torch::Tensor MapfWorldNetImpl::forward_world(const torch::Tensor& tokens, const torch::Tensor& sre) {
  return world_head(run_backbone(world_embed(tokens, sre)));
}

NetOutput MapfWorldNetImpl::forward_joint(const torch::Tensor& tokens, const torch::Tensor& sre) {
  // Both inputs through the backbone as one batch, except its last block: there the world
  // rows need every position and the fast rows only the last one (forward_last).
  const int64_t batch = tokens.size(0);
  auto x = torch::cat({fast_embed(tokens), world_embed(tokens, sre)}, 0);
  const auto layers = static_cast<int64_t>(backbone->size());
  for (int64_t i = 0; i + 1 < layers; ++i) x = backbone[i]->as<BackboneBlockImpl>()->forward(x);
  auto fast_rows = x.narrow(0, 0, batch), world_rows = x.narrow(0, batch, batch);
  if (layers > 0) {
    const auto last = backbone[layers - 1]->as<BackboneBlockImpl>();
    fast_rows = last->forward_last(fast_rows);
    world_rows = last->forward(world_rows);
  }
  return {fast_head(fast_rows), world_head(world_rows)};
}

ParamCount count_parameters(MapfWorldNet& net) {
  ParamCount count;
  for (const auto& item : net->named_parameters()) {
    const auto n = item.value().numel();
    count.total += n;
    if (item.key().rfind("fast.", 0) == 0 || item.key().rfind("backbone.", 0) == 0) count.fast_path += n;
  }
  return count;
}

}  // namespace mapfw::train
