#pragma once
// Limits on what an input file may claim, checked before anything is sized from
// it (docs/core.md, "Input limits"). Kept apart from the types they limit so a
// change here does not rebuild everything that includes grid.hpp.
#include <climits>
#include <cstdint>

namespace mapfw {

// Cell ids (CellId) are 32-bit, so a grid has at most 2^31 - 1 cells; larger ones
// are refused (Grid throws std::invalid_argument, the map parsers an InputError).
inline constexpr int64_t kMaxGridCells = INT32_MAX;

}  // namespace mapfw
