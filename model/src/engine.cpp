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
#include "mapfw/model/engine.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "layers.hpp"
#include "thread_pool.hpp"

namespace mapfw::model {

using namespace layers;

namespace {

struct BackboneBlock {
  ConstVec ln1, ln2;
  ConstMat qkv, proj, fc, fc_proj;
};

struct WorldBlock {
  ConstVec norm1, qkv_b, proj_b, norm2, fc_b, fc_proj_b;
  ConstMat qkv, proj, fc, fc_proj;
};

ConstMat mat(const Weights& w, const std::string& name) {
  const TensorSpec& s = w.spec(name);
  return ConstMat(w.tensor(name).data(), s.shape[0], s.shape[1]);
}
ConstVec vec(const Weights& w, const std::string& name) {
  const auto t = w.tensor(name);
  return ConstVec(t.data(), static_cast<Eigen::Index>(t.size()));
}

// The world tensors of a fast-only model are absent: empty maps, never read.
ConstMat mat_if(const Weights& w, const std::string& name) {
  return w.has(name) ? mat(w, name) : ConstMat(nullptr, 0, 0);
}
ConstVec vec_if(const Weights& w, const std::string& name) {
  return w.has(name) ? vec(w, name) : ConstVec(nullptr, 0);
}

// One thread's scratch, sized for one tile at construction.
struct Workspace {
  RowMat x, h, qkv, att, hidden, scores, rope_tmp;
  // The readout rows (position 255 of every observation) of the last fast block.
  RowMat x_out, h_out, q_out, att_out, hidden_out;
  Workspace(const ModelConfig& c, int tile) {
    const int n = tile * c.seq_len, d = c.d_model;
    x.resize(n, d);
    h.resize(n, d);
    qkv.resize(n, 3 * d);
    att.resize(n, d);
    hidden.resize(n, c.mlp_width());
    scores.resize(c.seq_len, c.seq_len);
    rope_tmp.resize(c.seq_len, c.world_head_dim() / 2);
    x_out.resize(tile, d);
    h_out.resize(tile, d);
    q_out.resize(tile, d);
    att_out.resize(tile, d);
    hidden_out.resize(tile, c.mlp_width());
  }
};

}  // namespace

struct Engine::Impl {
  std::shared_ptr<const Weights> weights;
  ModelConfig c;
  static constexpr int tile = 1;  // observations per tile (see the top of this file)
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
        fast_tok(mat(*weights, "fast.tok_emb")),
        fast_pos(mat(*weights, "fast.pos_emb")),
        world_tok(mat_if(*weights, "world.tok_emb")),
        sre_w(mat_if(*weights, "world.sre.weight")),
        head_w(mat_if(*weights, "world.head.weight")),
        fast_ln_f(vec(*weights, "fast.ln_f.weight")),
        sre_b(vec_if(*weights, "world.sre.bias")),
        norm_f(vec_if(*weights, "world.norm_f.weight")),
        head_b(vec_if(*weights, "world.head.bias")),
        rope(c.world ? Rope(c.seq_len, c.world_head_dim(), c.rope_base) : Rope()),
        pool(o.threads > 0 ? o.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()))) {
    const Weights& wt = *weights;
    for (int i = 0; i < c.backbone_layers; ++i) {
      const std::string p = "backbone." + std::to_string(i) + ".";
      backbone.push_back({vec(wt, p + "ln1.weight"), vec(wt, p + "ln2.weight"), mat(wt, p + "attn.qkv.weight"),
                          mat(wt, p + "attn.proj.weight"), mat(wt, p + "mlp.fc.weight"),
                          mat(wt, p + "mlp.proj.weight")});
    }
    for (int j = 0; j < c.world_layers; ++j) {
      const std::string p = "world." + std::to_string(j) + ".";
      world.push_back({vec(wt, p + "norm1.weight"), vec(wt, p + "attn.qkv.bias"), vec(wt, p + "attn.proj.bias"),
                       vec(wt, p + "norm2.weight"), vec(wt, p + "mlp.fc.bias"), vec(wt, p + "mlp.proj.bias"),
                       mat(wt, p + "attn.qkv.weight"), mat(wt, p + "attn.proj.weight"), mat(wt, p + "mlp.fc.weight"),
                       mat(wt, p + "mlp.proj.weight")});
    }
    for (int t = 0; t < pool.size(); ++t) spaces.emplace_back(c, tile);
  }

  // ---- the two input encodings ------------------------------------------------

  void embed_fast(const uint8_t* tokens, int n, Workspace& ws) const {
    for (int r = 0; r < n; ++r) ws.x.row(r) = fast_tok.row(tokens[r]) + fast_pos.row(r % c.seq_len);
  }

  void embed_world(const uint8_t* tokens, const float* sre, int n, Workspace& ws) const {
    for (int r = 0; r < n; ++r) {
      ws.x.row(r) = world_tok.row(tokens[r]);
      if (r % c.seq_len >= kFirstPad) continue;  // SRE is zero on the pads
      const float* f = sre + static_cast<size_t>(r) * kSreFeatures;
      ws.x.row(r) += sre_b + f[0] * sre_w.col(0).transpose() + f[1] * sre_w.col(1).transpose() +
                     f[2] * sre_w.col(2).transpose();
    }
  }

  // ---- blocks -------------------------------------------------------------------

  // Pre-norm GPT block (LayerNorm, no biases) over `seqs` whole observations.
  void backbone_block(const BackboneBlock& b, int seqs, Workspace& ws) const {
    const int n = seqs * c.seq_len, L = c.seq_len;
    auto x = ws.x.topRows(n);
    auto h = ws.h.topRows(n);
    auto qkv = ws.qkv.topRows(n);
    auto att = ws.att.topRows(n);
    auto hidden = ws.hidden.topRows(n);
    layer_norm(x, b.ln1, c.ln_eps, h);
    qkv.noalias() = h * b.qkv.transpose();
    for (int s = 0; s < seqs; ++s)
      attention(qkv.middleRows(s * L, L), c.backbone_heads, att.middleRows(s * L, L), ws.scores);
    x.noalias() += att * b.proj.transpose();
    layer_norm(x, b.ln2, c.ln_eps, h);
    hidden.noalias() = h * b.fc.transpose();
    gelu(hidden);
    x.noalias() += hidden * b.fc_proj.transpose();
  }

  // The last backbone block of the fast path: only position 255 is read out, so
  // keys and values are computed for every position but the query, attention
  // output and MLP for the readout position alone. Result in ws.x_out.
  void backbone_block_readout(const BackboneBlock& b, int seqs, Workspace& ws) const {
    const int n = seqs * c.seq_len, L = c.seq_len, d = c.d_model;
    auto h = ws.h.topRows(n);
    auto kv = ws.qkv.topRows(n).rightCols(2 * d);
    layer_norm(ws.x.topRows(n), b.ln1, c.ln_eps, h);
    kv.noalias() = h * b.qkv.bottomRows(2 * d).transpose();
    auto x_out = ws.x_out.topRows(seqs);
    auto h_out = ws.h_out.topRows(seqs);
    for (int s = 0; s < seqs; ++s) {
      x_out.row(s) = ws.x.row(s * L + kReadoutPosition);
      h_out.row(s) = h.row(s * L + kReadoutPosition);
    }
    auto q_out = ws.q_out.topRows(seqs);
    q_out.noalias() = h_out * b.qkv.topRows(d).transpose();
    auto att_out = ws.att_out.topRows(seqs);
    for (int s = 0; s < seqs; ++s)
      attention_one(q_out.row(s), kv.middleRows(s * L, L), c.backbone_heads, att_out.row(s), ws.scores.topRows(1));
    x_out.noalias() += att_out * b.proj.transpose();
    layer_norm(x_out, b.ln2, c.ln_eps, h_out);
    auto hidden_out = ws.hidden_out.topRows(seqs);
    hidden_out.noalias() = h_out * b.fc.transpose();
    gelu(hidden_out);
    x_out.noalias() += hidden_out * b.fc_proj.transpose();
  }

  // Pre-norm block of the world branch: RMSNorm, Linear with biases, RoPE on q and k.
  void world_block(const WorldBlock& b, int seqs, Workspace& ws) const {
    const int n = seqs * c.seq_len, L = c.seq_len, d = c.d_model, hd = c.world_head_dim();
    auto x = ws.x.topRows(n);
    auto h = ws.h.topRows(n);
    auto qkv = ws.qkv.topRows(n);
    auto att = ws.att.topRows(n);
    auto hidden = ws.hidden.topRows(n);
    rms_norm(x, b.norm1, c.rms_eps, h);
    qkv.noalias() = h * b.qkv.transpose();
    qkv.rowwise() += b.qkv_b;
    for (int s = 0; s < seqs; ++s) {
      auto seq = qkv.middleRows(s * L, L);
      for (int head = 0; head < c.world_heads; ++head) {
        apply_rope(seq.middleCols(head * hd, hd), rope, ws.rope_tmp);      // q
        apply_rope(seq.middleCols(d + head * hd, hd), rope, ws.rope_tmp);  // k
      }
      attention(seq, c.world_heads, att.middleRows(s * L, L), ws.scores);
    }
    x.noalias() += att * b.proj.transpose();
    x.rowwise() += b.proj_b;
    rms_norm(x, b.norm2, c.rms_eps, h);
    hidden.noalias() = h * b.fc.transpose();
    hidden.rowwise() += b.fc_b;
    gelu(hidden);
    x.noalias() += hidden * b.fc_proj.transpose();
    x.rowwise() += b.fc_proj_b;
  }

  // ---- the two paths over one tile ----------------------------------------------

  void fast_tile(const uint8_t* tokens, int seqs, float* logits, Workspace& ws) const {
    embed_fast(tokens, seqs * c.seq_len, ws);
    for (int i = 0; i + 1 < c.backbone_layers; ++i) backbone_block(backbone[i], seqs, ws);
    backbone_block_readout(backbone.back(), seqs, ws);
    auto h_out = ws.h_out.topRows(seqs);
    layer_norm(ws.x_out.topRows(seqs), fast_ln_f, c.ln_eps, h_out);
    Eigen::Map<RowMat> out(logits, seqs, kFastActionLogits);
    out.noalias() = h_out * fast_tok.topRows(kFastActionLogits).transpose();  // tied head
  }

  void world_tile(const uint8_t* tokens, const float* sre, int seqs, float* logits, Workspace& ws) const {
    const int n = seqs * c.seq_len;
    embed_world(tokens, sre, n, ws);
    for (const BackboneBlock& b : backbone) backbone_block(b, seqs, ws);
    for (const WorldBlock& b : world) world_block(b, seqs, ws);
    auto h = ws.h.topRows(n);
    rms_norm(ws.x.topRows(n), norm_f, c.rms_eps, h);
    Eigen::Map<RowMat> out(logits, n, c.vocab);
    out.noalias() = h * head_w.transpose();
    out.rowwise() += head_b;
  }

  // Runs fn(first, count, workspace) on every tile of the batch, the tiles
  // shared out over the pool's threads.
  template <class F>
  void for_tiles(int batch, F&& fn) {
    const int tiles = (batch + tile - 1) / tile;
    auto task = [&](int t, int worker) {
      const int first = t * tile;
      fn(first, std::min(tile, batch - first), spaces[worker]);
    };
    pool.run(tiles, task);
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
  m.for_tiles(batch, [&](int first, int count, Workspace& ws) {
    m.fast_tile(tokens.data() + static_cast<size_t>(first) * m.c.seq_len, count,
                action_logits.data() + static_cast<size_t>(first) * kFastActionLogits, ws);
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
  m.for_tiles(batch, [&](int first, int count, Workspace& ws) {
    const size_t at = static_cast<size_t>(first) * m.c.seq_len;
    m.fast_tile(tokens.data() + at, count, action_logits.data() + static_cast<size_t>(first) * kFastActionLogits, ws);
    m.world_tile(tokens.data() + at, sre.data() + at * kSreFeatures, count, world_logits.data() + at * m.c.vocab, ws);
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
