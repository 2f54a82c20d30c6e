#pragma once
// Spatial Relational Encoding inputs (paper §SRE, SPEC §5): for every one of the
// 256 positions a polar triple (r, sin θ, cos θ), θ = atan2(y, x), of a 2-vector
// (x = row offset, y = column offset) in raw cell units. The model turns each
// triple into an embedding with one shared Linear(3, d) and adds it to the
// world path's token embedding. The pads 251..255 get zeros here, and the model
// must also drop the Linear's bias there (SPEC: "zeros on the pads").
//
// Vectors per position (docs/tokens.md §SRE):
//   window cell k (0..120): the cell's fixed offset (k/11 - 5, k%11 - 5);
//   agent block offsets 0,1: the agent's relative position;
//   offsets 2,3: its relative goal;
//   offsets 4..9: its displacement goal - position (the paper's Δp; the
//                 authors' release uses the position here instead);
//   absent agents (pad block) read as (0, 0) and give (0, 0, 1).
#include <cstdint>
#include <span>

namespace mapfw::tokens {

inline constexpr int kSreDims = 3;

// The vector of agent-block offsets 4..9: Paper = the displacement above (what
// our models are trained with); Release = the agent's relative position, as the
// authors' release computes it (what its checkpoints were trained with).
enum class SreConvention : uint8_t { Paper = 0, Release = 1 };

// tokens: 256 ids; out: 256*3 floats, row-major [position][r, sin, cos].
// Throws std::invalid_argument on wrong sizes or ids >= 67.
void sre_features(std::span<const uint8_t> tokens, std::span<float> out,
                  SreConvention convention = SreConvention::Paper);

// Whether position p receives an SRE embedding at all (false on the pads).
constexpr bool sre_applies(int position) { return position < 251; }

}  // namespace mapfw::tokens
