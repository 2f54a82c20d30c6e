#pragma once
// A deliberately naive MAPF-World forward pass in double precision, written
// from the contract (docs/weights.md) with plain loops and no Eigen: the
// independent computation the engine's outputs are checked against.
#include <array>
#include <cstdint>
#include <vector>

#include "mapfw/model/weights.hpp"

namespace reference {

using Matrix = std::vector<std::vector<double>>;  // [rows][cols]

// 5 action logits for one 256-token observation.
std::array<double, 5> fast_logits(const mapfw::model::Weights& w, const std::vector<uint8_t>& tokens);
// [256][vocab] world logits; sre is [256*3].
Matrix world_logits(const mapfw::model::Weights& w, const std::vector<uint8_t>& tokens, const std::vector<float>& sre);

}  // namespace reference
