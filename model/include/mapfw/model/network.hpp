#pragma once
// What the Fast/Slow/Thinking policies need from a model: the fast path and the
// joint fast+world pass over a batch of observations. The Eigen Engine is the
// implementation; tests script their own to check the policies' bookkeeping.
#include <cstdint>
#include <span>

#include "mapfw/tokens/sre.hpp"

namespace mapfw::model {

class Network {
 public:
  virtual ~Network() = default;
  // tokens: batch x 256; action_logits: batch x 5.
  virtual void fast(std::span<const uint8_t> tokens, std::span<float> action_logits) = 0;
  // Also world_logits: batch x 256 x 67 for the predicted next observation; sre: batch x 256 x 3.
  virtual void hybrid(std::span<const uint8_t> tokens, std::span<const float> sre, std::span<float> action_logits,
                      std::span<float> world_logits) = 0;
  // False for a fast-only model (no world branch): hybrid() throws, and only
  // the Fast modes can run it.
  virtual bool has_world_head() const { return true; }
  // How the caller computes the SRE features hybrid() takes (tokens::sre_features).
  virtual tokens::SreConvention sre_convention() const { return tokens::SreConvention::Paper; }
};

}  // namespace mapfw::model
