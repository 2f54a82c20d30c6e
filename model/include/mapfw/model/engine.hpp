#pragma once
// The MAPF-World inference engine (SPEC §5, docs/model.md): the fast path and
// the world path of one weight file, batched over any number of observations
// (every agent of every episode a process holds), multi-threaded over the
// observations, with all scratch memory allocated once at construction. An
// observation's logits are bit for bit the same whatever else is in its batch.
// Thread-safe: callers sharing one engine take turns (one pass at a time).
#include <cstdint>
#include <memory>
#include <span>

#include "mapfw/model/network.hpp"
#include "mapfw/model/precision.hpp"
#include "mapfw/model/weights.hpp"

namespace mapfw::model {

struct EngineOptions {
  int threads = 0;  // 0: every hardware thread
  // The matrix products' arithmetic (precision.hpp); where the CPU lacks the
  // instructions the engine runs fp32 (Engine::precision() says which ran).
  Precision precision = kDefaultPrecision;
};

class Engine final : public Network {
 public:
  explicit Engine(std::shared_ptr<const Weights> weights, EngineOptions options = {});
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  const ModelConfig& config() const;
  const Weights& weights() const;
  int threads() const;
  // What the products run in: options.precision, or fp32 where the CPU lacks its instructions.
  Precision precision() const;

  // Fast path only. tokens: batch x 256 ids; action_logits: batch x 5.
  void fast(std::span<const uint8_t> tokens, std::span<float> action_logits) override;

  // Fast and world path on the same observations. sre: batch x 256 x 3 SRE
  // features (tokens::sre_features); action_logits: batch x 5; world_logits:
  // batch x 256 x vocab, the predicted next observation position by position.
  // Throws std::invalid_argument for a fast-only model (no world head).
  void hybrid(std::span<const uint8_t> tokens, std::span<const float> sre, std::span<float> action_logits,
              std::span<float> world_logits) override;
  bool has_world_head() const override;
  tokens::SreConvention sre_convention() const override;

  // Floating-point operations of one observation (multiply + add = 2), counting
  // the matrix products only: the figure the benchmarks turn into FLOP/s.
  static double fast_flops(const ModelConfig& config);
  static double world_flops(const ModelConfig& config);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads a weight file (read_weights) and builds an engine on it.
std::shared_ptr<Engine> load_engine(const std::string& path, EngineOptions options = {});

}  // namespace mapfw::model
