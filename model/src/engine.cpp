// The forward pass, top to bottom (docs/model.md):
//   fast:  x = fast.tok_emb[tokens] + fast.pos_emb -> backbone -> fast.ln_f
//          -> tied head at position 255 -> 5 action logits
//   world: x = world.tok_emb[tokens] + SRE(features) -> backbone -> world blocks
//          -> world.norm_f -> world.head -> 256 x vocab logits
// Each thread runs one observation at a time through the network with its own
// scratch matrices, so the threads never wait on each other inside a pass, and
// every matrix product has the same shape whatever the batch: an observation's
// logits are bit for bit the same alone or among others. (Tiles of several
// observations made Eigen's GEMM round a row differently with the tile's row
// count, so a sampled or shielded evaluation episode depended on which other
// episodes shared its pass; one-observation tiles measured as fast, docs/model.md.)
// Precision (docs/model.md): every product with a weight matrix goes through
// product(), which is Eigen's fp32 product as ever, or our bf16/int8 kernels
// (lowp_gemm.hpp) on weights packed at construction; in bf16 and int8 the
// attention's two products run in bf16. Softmax, the norms and GELU stay fp32.
#include "mapfw/model/engine.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "layers.hpp"
#include "lowp_gemm.hpp"
#include "thread_pool.hpp"

namespace mapfw::model {

using namespace layers;

namespace {

// A weight matrix [out, in] packed for the engine's precision (empty in fp32).
struct Packed {
  lowp::PackedBf16 bf16;
  lowp::PackedInt8 int8;
};

Packed pack(ConstMatRef w, Precision p) {
  Packed out;
  const int n = static_cast<int>(w.rows()), k = static_cast<int>(w.cols());
  if (p == Precision::Bf16) lowp::pack_bf16(w.data(), n, k, w.outerStride(), 1, out.bf16);
  if (p == Precision::Int8) lowp::pack_int8(w.data(), n, k, w.outerStride(), out.int8);
  return out;
}

// A block's four weight matrices packed; q and kv: the readout block's query rows
// and key/value rows of qkv (the last backbone block only).
struct BlockPacks {
  Packed qkv, proj, fc, fc_proj, q, kv;
};

struct BackboneBlock {
  ConstVec ln1, ln2;
  ConstMat qkv, proj, fc, fc_proj;
  BlockPacks p;
};

struct WorldBlock {
  ConstVec norm1, qkv_b, proj_b, norm2, fc_b, fc_proj_b;
  ConstMat qkv, proj, fc, fc_proj;
  BlockPacks p;
};

// Bound by the tensor table's ids (tensor_table.hpp); block: backbone or world block.
ConstMat mat(const Weights& w, TensorId id, int block = 0) {
  const TensorSpec& s = w.spec(id, block);
  return ConstMat(w.tensor(id, block).data(), s.shape[0], s.shape[1]);
}
ConstVec vec(const Weights& w, TensorId id, int block = 0) {
  const auto t = w.tensor(id, block);
  return ConstVec(t.data(), static_cast<Eigen::Index>(t.size()));
}

// The world tensors of a fast-only model are absent: empty maps, never read.
ConstMat mat_if(const Weights& w, TensorId id) { return w.config().world ? mat(w, id) : ConstMat(nullptr, 0, 0); }
ConstVec vec_if(const Weights& w, TensorId id) { return w.config().world ? vec(w, id) : ConstVec(nullptr, 0); }

// One thread's scratch for one observation, allocated at construction.
struct Workspace {
  RowMat x, h, qkv, att, hidden, scores, rope_tmp;
  // The readout row (position 255) of the last fast block: one-row matrices,
  // not vectors, so that their products take the same Eigen kernels as ever.
  RowMat x_out, h_out, q_out, att_out, hidden_out;
  // bf16 / int8: the activations in low precision, and one head's keys and values packed.
  lowp::Scratch scratch;
  lowp::PackedBf16 keys, values;
  Workspace(const ModelConfig& c, Precision precision) {
    const int L = c.seq_len, d = c.d_model;
    x.resize(L, d);
    h.resize(L, d);
    qkv.resize(L, 3 * d);
    att.resize(L, d);
    hidden.resize(L, c.mlp_width());
    scores.resize(L, L);
    rope_tmp.resize(L, c.world_head_dim() / 2);
    x_out.resize(1, d);
    h_out.resize(1, d);
    q_out.resize(1, d);
    att_out.resize(1, d);
    hidden_out.resize(1, c.mlp_width());
    if (precision == Precision::Fp32) return;
    // Sized once for the largest product and head, so that a pass allocates nothing.
    scratch.reserve(L, std::max({c.mlp_width(), L, d}));
    const int hd = std::max(c.backbone_head_dim(), c.world_head_dim());
    const size_t pairs = static_cast<size_t>((hd + 1) / 2), blocks = static_cast<size_t>((hd + lowp::kLanes - 1) / lowp::kLanes);
    keys.data.resize(static_cast<size_t>((L + lowp::kLanes - 1) / lowp::kLanes) * pairs * lowp::kLanes * 2);
    values.data.resize(blocks * static_cast<size_t>((L + 1) / 2) * lowp::kLanes * 2);
  }
};

}  // namespace

struct Engine::Impl {
  std::shared_ptr<const Weights> weights;
  ModelConfig c;
  Precision precision;  // what runs: the one asked for, or fp32 where the CPU lacks its instructions
  // The attention's two products in bf16 (bf16 and int8 engines, where the CPU has AVX512_BF16).
  bool bf16_attention;
  Packed world_head_p;
  // The world tensors are bound only when the model has them (null maps otherwise).
  ConstMat fast_tok, fast_pos, world_tok, sre_w, head_w;
  ConstVec fast_ln_f, sre_b, norm_f, head_b;
  std::vector<BackboneBlock> backbone;
  std::vector<WorldBlock> world;
  Rope rope;
  std::vector<Workspace> spaces;
  ThreadPool pool;
  // One pass at a time: the workspaces belong to the pool's threads, so callers
  // sharing an engine (e.g. several evaluation threads) take turns.
  std::mutex call_mutex;

  Impl(std::shared_ptr<const Weights> w, EngineOptions o)
      : weights(std::move(w)),
        c(weights->config()),
        precision(available_precision(o.precision)),
        bf16_attention(precision != Precision::Fp32 && cpu_supports(Precision::Bf16)),
        fast_tok(mat(*weights, TensorId::FastTokEmb)),
        fast_pos(mat(*weights, TensorId::FastPosEmb)),
        world_tok(mat_if(*weights, TensorId::WorldTokEmb)),
        sre_w(mat_if(*weights, TensorId::SreWeight)),
        head_w(mat_if(*weights, TensorId::WorldHead)),
        fast_ln_f(vec(*weights, TensorId::FastNorm)),
        sre_b(vec_if(*weights, TensorId::SreBias)),
        norm_f(vec_if(*weights, TensorId::WorldNormF)),
        head_b(vec_if(*weights, TensorId::WorldHeadBias)),
        rope(c.world ? Rope(c.seq_len, c.world_head_dim(), c.rope_base) : Rope()),
        pool(o.threads > 0 ? o.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()))) {
    const Weights& wt = *weights;
    using enum TensorId;
    for (int i = 0; i < c.backbone_layers; ++i)
      backbone.push_back({vec(wt, BlockLn1, i), vec(wt, BlockLn2, i), mat(wt, BlockQkv, i), mat(wt, BlockProj, i),
                          mat(wt, BlockFc, i), mat(wt, BlockFcProj, i), {}});
    for (int j = 0; j < c.world_layers; ++j)
      world.push_back({vec(wt, WorldNorm1, j), vec(wt, WorldQkvBias, j), vec(wt, WorldProjBias, j),
                       vec(wt, WorldNorm2, j), vec(wt, WorldFcBias, j), vec(wt, WorldFcProjBias, j),
                       mat(wt, WorldQkv, j), mat(wt, WorldProj, j), mat(wt, WorldFc, j), mat(wt, WorldFcProj, j), {}});
    if (precision != Precision::Fp32) {
      const Precision p = precision;
      auto pack_block = [p](auto& b) {
        b.p = {pack(b.qkv, p), pack(b.proj, p), pack(b.fc, p), pack(b.fc_proj, p), {}, {}};
      };
      for (BackboneBlock& b : backbone) pack_block(b);
      for (WorldBlock& b : world) pack_block(b);
      const int d = c.d_model;
      backbone.back().p.q = pack(backbone.back().qkv.topRows(d), p);
      backbone.back().p.kv = pack(backbone.back().qkv.bottomRows(2 * d), p);
      if (c.world) world_head_p = pack(head_w, p);
    }
    for (int t = 0; t < pool.size(); ++t) spaces.emplace_back(c, precision);
  }

  // ---- the two input encodings ------------------------------------------------

  void embed_fast(const uint8_t* tokens, Workspace& ws) const {
    for (int r = 0; r < c.seq_len; ++r) ws.x.row(r) = fast_tok.row(tokens[r]) + fast_pos.row(r);
  }

  void embed_world(const uint8_t* tokens, const float* sre, Workspace& ws) const {
    for (int r = 0; r < c.seq_len; ++r) {
      ws.x.row(r) = world_tok.row(tokens[r]);
      if (r >= kFirstPad) continue;  // SRE is zero on the pads
      const float* f = sre + static_cast<size_t>(r) * kSreFeatures;
      ws.x.row(r) += sre_b + f[0] * sre_w.col(0).transpose() + f[1] * sre_w.col(1).transpose() +
                     f[2] * sre_w.col(2).transpose();
    }
  }

  // ---- products -----------------------------------------------------------------

  // out = x w^T (accumulate: out += x w^T) for a weight w [out, in]: Eigen's fp32
  // product (the reference, the expression the engine always evaluated), or the
  // bf16 / int8 kernel on w's packed copy p.
  template <class W, class X, class Out>
  void product(const W& w, const Packed& p, const X& x, Out&& out, bool accumulate, Workspace& ws) const {
    switch (precision) {
      case Precision::Fp32:
        if (accumulate)
          out.noalias() += x * w.transpose();
        else
          out.noalias() = x * w.transpose();
        return;
      case Precision::Bf16:
        lowp::gemm_bf16(x.data(), static_cast<int>(x.rows()), x.outerStride(), p.bf16, out.data(), out.outerStride(),
                        accumulate, ws.scratch);
        return;
      case Precision::Int8:
        lowp::gemm_int8(x.data(), static_cast<int>(x.rows()), x.outerStride(), p.int8, out.data(), out.outerStride(),
                        accumulate, ws.scratch);
        return;
    }
  }

  // Non-causal attention (layers::attention) with its two products in bf16 when
  // the engine runs bf16 or int8: q k^T and softmax(.) v, fp32 accumulation.
  // (int8 would quantize the probabilities of a softmax row to its maximum's 1/127.)
  void attend(MatRef qkv, int heads, MatRef out, MatRef scores, Workspace& ws) const {
    if (!bf16_attention) return attention(qkv, heads, out, scores);
    const int L = static_cast<int>(qkv.rows()), d = static_cast<int>(out.cols()), hd = d / heads;
    const float scale = 1.0f / std::sqrt(static_cast<float>(hd));
    for (int h = 0; h < heads; ++h) {
      const float* q = qkv.data() + h * hd;
      const float* k = qkv.data() + d + h * hd;
      const float* v = qkv.data() + 2 * d + h * hd;
      lowp::pack_bf16(k, L, hd, qkv.outerStride(), 1, ws.keys);
      lowp::gemm_bf16(q, L, qkv.outerStride(), ws.keys, scores.data(), scores.outerStride(), false, ws.scratch);
      softmax_rows(scores, scale);
      lowp::pack_bf16(v, hd, L, 1, qkv.outerStride(), ws.values);  // W[i][j] = v[j][i]
      lowp::gemm_bf16(scores.data(), L, scores.outerStride(), ws.values, out.data() + h * hd, out.outerStride(), false,
                      ws.scratch);
    }
  }

  // The same for one query row q [1, D] against kv [L, 2D] (layers::attention_one).
  void attend_one(ConstMatRef q, ConstMatRef kv, int heads, MatRef out, MatRef scores, Workspace& ws) const {
    if (!bf16_attention) return attention_one(q, kv, heads, out, scores);
    const int L = static_cast<int>(kv.rows()), d = static_cast<int>(out.cols()), hd = d / heads;
    const float scale = 1.0f / std::sqrt(static_cast<float>(hd));
    for (int h = 0; h < heads; ++h) {
      lowp::pack_bf16(kv.data() + h * hd, L, hd, kv.outerStride(), 1, ws.keys);
      lowp::gemm_bf16(q.data() + h * hd, 1, q.outerStride(), ws.keys, scores.data(), scores.outerStride(), false,
                      ws.scratch);
      softmax_rows(scores, scale);
      lowp::pack_bf16(kv.data() + d + h * hd, hd, L, 1, kv.outerStride(), ws.values);
      lowp::gemm_bf16(scores.data(), 1, scores.outerStride(), ws.values, out.data() + h * hd, out.outerStride(), false,
                      ws.scratch);
    }
  }

  // ---- blocks -------------------------------------------------------------------

  // The second half of a backbone block, on all rows of x (the whole observation, or
  // the readout row alone): x += fc_proj(gelu(fc(LayerNorm(x)))); h and hidden are scratch.
  void backbone_mlp(const BackboneBlock& b, RowMat& x, RowMat& h, RowMat& hidden, Workspace& ws) const {
    layer_norm(x, b.ln2, c.ln_eps, h);
    product(b.fc, b.p.fc, h, hidden, false, ws);
    gelu(hidden);
    product(b.fc_proj, b.p.fc_proj, hidden, x, true, ws);
  }

  // Pre-norm GPT block (LayerNorm, no biases) over the observation in ws.x.
  void backbone_block(const BackboneBlock& b, Workspace& ws) const {
    layer_norm(ws.x, b.ln1, c.ln_eps, ws.h);
    product(b.qkv, b.p.qkv, ws.h, ws.qkv, false, ws);
    attend(ws.qkv, c.backbone_heads, ws.att, ws.scores, ws);
    product(b.proj, b.p.proj, ws.att, ws.x, true, ws);
    backbone_mlp(b, ws.x, ws.h, ws.hidden, ws);
  }

  // The last backbone block of the fast path: only position 255 is read out, so
  // keys and values are computed for every position but the query, attention
  // output and MLP for the readout position alone. Result in ws.x_out.
  void backbone_block_readout(const BackboneBlock& b, Workspace& ws) const {
    const int d = c.d_model;
    auto kv = ws.qkv.rightCols(2 * d);
    layer_norm(ws.x, b.ln1, c.ln_eps, ws.h);
    product(b.qkv.bottomRows(2 * d), b.p.kv, ws.h, kv, false, ws);
    ws.x_out.row(0) = ws.x.row(kReadoutPosition);
    ws.h_out.row(0) = ws.h.row(kReadoutPosition);
    product(b.qkv.topRows(d), b.p.q, ws.h_out, ws.q_out, false, ws);
    attend_one(ws.q_out, kv, c.backbone_heads, ws.att_out, ws.scores.topRows(1), ws);
    product(b.proj, b.p.proj, ws.att_out, ws.x_out, true, ws);
    backbone_mlp(b, ws.x_out, ws.h_out, ws.hidden_out, ws);
  }

  // Pre-norm block of the world branch: RMSNorm, Linear with biases, RoPE on q and k.
  void world_block(const WorldBlock& b, Workspace& ws) const {
    const int d = c.d_model, hd = c.world_head_dim();
    rms_norm(ws.x, b.norm1, c.rms_eps, ws.h);
    product(b.qkv, b.p.qkv, ws.h, ws.qkv, false, ws);
    ws.qkv.rowwise() += b.qkv_b;
    for (int head = 0; head < c.world_heads; ++head) {
      apply_rope(ws.qkv.middleCols(head * hd, hd), rope, ws.rope_tmp);      // q
      apply_rope(ws.qkv.middleCols(d + head * hd, hd), rope, ws.rope_tmp);  // k
    }
    attend(ws.qkv, c.world_heads, ws.att, ws.scores, ws);
    product(b.proj, b.p.proj, ws.att, ws.x, true, ws);
    ws.x.rowwise() += b.proj_b;
    rms_norm(ws.x, b.norm2, c.rms_eps, ws.h);
    product(b.fc, b.p.fc, ws.h, ws.hidden, false, ws);
    ws.hidden.rowwise() += b.fc_b;
    gelu(ws.hidden);
    product(b.fc_proj, b.p.fc_proj, ws.hidden, ws.x, true, ws);
    ws.x.rowwise() += b.fc_proj_b;
  }

  // ---- the two paths over one observation ---------------------------------------

  // tokens: the observation's 256 ids; logits: its 5 action logits.
  void fast_one(const uint8_t* tokens, float* logits, Workspace& ws) const {
    embed_fast(tokens, ws);
    for (int i = 0; i + 1 < c.backbone_layers; ++i) backbone_block(backbone[i], ws);
    backbone_block_readout(backbone.back(), ws);
    layer_norm(ws.x_out, fast_ln_f, c.ln_eps, ws.h_out);
    Eigen::Map<RowMat> out(logits, 1, kFastActionLogits);
    // The tied head stays fp32 in every precision: 5 x D multiply-adds, nothing to gain.
    out.noalias() = ws.h_out * fast_tok.topRows(kFastActionLogits).transpose();
  }

  // sre: the observation's 256 x 3 features; logits: its 256 x vocab world logits.
  void world_one(const uint8_t* tokens, const float* sre, float* logits, Workspace& ws) const {
    embed_world(tokens, sre, ws);
    for (const BackboneBlock& b : backbone) backbone_block(b, ws);
    for (const WorldBlock& b : world) world_block(b, ws);
    rms_norm(ws.x, norm_f, c.rms_eps, ws.h);
    Eigen::Map<RowMat> out(logits, c.seq_len, c.vocab);
    product(head_w, world_head_p, ws.h, out, false, ws);
    out.rowwise() += head_b;
  }

  // Runs fn(observation, workspace) on every observation of the batch, shared
  // out over the pool's threads.
  template <class F>
  void for_each_observation(int batch, F&& fn) {
    auto task = [&](int observation, int worker) { fn(observation, spaces[worker]); };
    pool.run(batch, task);
  }

  int check_batch(std::span<const uint8_t> tokens) const {
    if (tokens.size() % c.seq_len != 0)
      throw std::invalid_argument("engine: " + std::to_string(tokens.size()) + " tokens is not a whole number of " +
                                  std::to_string(c.seq_len) + "-token observations");
    for (size_t i = 0; i < tokens.size(); ++i)
      if (tokens[i] >= c.vocab)
        throw std::invalid_argument("engine: token " + std::to_string(tokens[i]) + " at observation " +
                                    std::to_string(i / c.seq_len) + " position " + std::to_string(i % c.seq_len) +
                                    " is outside the vocabulary of " + std::to_string(c.vocab));
    return static_cast<int>(tokens.size() / c.seq_len);
  }
};

Engine::Engine(std::shared_ptr<const Weights> weights, EngineOptions options)
    : impl_(std::make_unique<Impl>(std::move(weights), options)) {}
Engine::~Engine() = default;

const ModelConfig& Engine::config() const { return impl_->c; }
const Weights& Engine::weights() const { return *impl_->weights; }
int Engine::threads() const { return impl_->pool.size(); }
Precision Engine::precision() const { return impl_->precision; }

static void check_size(const char* what, size_t got, size_t want) {
  if (got != want)
    throw std::invalid_argument(std::string("engine: ") + what + " holds " + std::to_string(got) + " floats, expected " +
                                std::to_string(want));
}

void Engine::fast(std::span<const uint8_t> tokens, std::span<float> action_logits) {
  Impl& m = *impl_;
  const int batch = m.check_batch(tokens);
  check_size("action_logits", action_logits.size(), static_cast<size_t>(batch) * kFastActionLogits);
  std::lock_guard lock(m.call_mutex);
  m.for_each_observation(batch, [&](int i, Workspace& ws) {
    m.fast_one(tokens.data() + static_cast<size_t>(i) * m.c.seq_len,
               action_logits.data() + static_cast<size_t>(i) * kFastActionLogits, ws);
  });
}

bool Engine::has_world_head() const { return impl_->c.world; }
tokens::SreConvention Engine::sre_convention() const { return impl_->c.sre; }

void Engine::hybrid(std::span<const uint8_t> tokens, std::span<const float> sre, std::span<float> action_logits,
                    std::span<float> world_logits) {
  Impl& m = *impl_;
  if (!m.c.world)
    throw std::invalid_argument("engine: the model has no world head (a fast-only model): only the Fast modes run it");
  const int batch = m.check_batch(tokens);
  const size_t positions = static_cast<size_t>(batch) * m.c.seq_len;
  check_size("sre", sre.size(), positions * kSreFeatures);
  check_size("action_logits", action_logits.size(), static_cast<size_t>(batch) * kFastActionLogits);
  check_size("world_logits", world_logits.size(), positions * m.c.vocab);
  std::lock_guard lock(m.call_mutex);
  m.for_each_observation(batch, [&](int i, Workspace& ws) {
    const size_t at = static_cast<size_t>(i) * m.c.seq_len;
    m.fast_one(tokens.data() + at, action_logits.data() + static_cast<size_t>(i) * kFastActionLogits, ws);
    m.world_one(tokens.data() + at, sre.data() + at * kSreFeatures, world_logits.data() + at * m.c.vocab, ws);
  });
}

std::shared_ptr<Engine> load_engine(const std::string& path, EngineOptions options) {
  return std::make_shared<Engine>(std::make_shared<const Weights>(read_weights(path)), options);
}

// ---- FLOP counts ------------------------------------------------------------------

static double block_flops(const ModelConfig& c) {
  const double L = c.seq_len, d = c.d_model, r = c.mlp_ratio;
  return 2 * L * (3 * d * d + d * d + 2 * r * d * d) + 2 * (2 * L * L * d);
}

double Engine::fast_flops(const ModelConfig& c) {
  const double L = c.seq_len, d = c.d_model, r = c.mlp_ratio;
  const double readout = 2 * L * 2 * d * d + 2 * d * d + 2 * 2 * L * d + 2 * d * d + 2 * 2 * r * d * d;
  return (c.backbone_layers - 1) * block_flops(c) + readout + 2 * d * kFastActionLogits;
}

double Engine::world_flops(const ModelConfig& c) {
  if (!c.world) return 0;
  const double L = c.seq_len, d = c.d_model;
  return (c.backbone_layers + c.world_layers) * block_flops(c) + 2 * L * d * c.vocab;
}

}  // namespace mapfw::model
