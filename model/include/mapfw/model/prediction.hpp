#pragma once
// Turning the world head's per-position logits into tokens (docs/model.md,
// "decoding a prediction"): the neighbours' next greedy-bit tokens that Slow
// injects, and the whole predicted next observation that Thinking acts on.
// Every choice is over the logit slice of the position's region
// (tokens::region_slice), by argmax or by a sample from the softmax.
#include <cstdint>
#include <span>

#include "mapfw/core/rng.hpp"

namespace mapfw::model {

// Index into `logits` of the argmax (lowest index on ties) or, with rng, of a
// sample from softmax(logits).
int pick(std::span<const float> logits, Rng* rng);

// Whether agent slot `slot` (0..12) of an observation holds an agent.
bool slot_present(std::span<const uint8_t> obs, int slot);

// For every neighbour slot (1..12) present in `obs`, writes the predicted
// greedy-bit token of that slot at its greedy position in `out` (256 tokens;
// other positions untouched). world_logits: 256 x 67 for `obs`.
void predict_greedy(std::span<const float> world_logits, std::span<const uint8_t> obs, Rng* rng,
                    std::span<uint8_t> out);

// Replaces, in `obs`, the greedy-bit token of every neighbour slot present in
// both `obs` and `predicted` by the predicted one. Returns how many it replaced.
int inject_greedy(std::span<uint8_t> obs, std::span<const uint8_t> predicted);

// The predicted next observation, a valid 256-token observation: cost-to-go
// over ids 0..43; positions as a move delta (-2..2) applied to the current
// value, clamped to the window (the observer stays at (0, 0)); goals over the
// values -20..20; history over n,w,u,d,l,r; greedy bits; absent slots and the
// pads stay pad.
void predict_observation(std::span<const float> world_logits, std::span<const uint8_t> obs, Rng* rng,
                         std::span<uint8_t> next);

}  // namespace mapfw::model
