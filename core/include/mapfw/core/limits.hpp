#pragma once
// Limits on what an input may claim, checked before anything is sized from it
// (docs/core.md, "Input limits"): map files, generator parameters, suites and
// job specs share them. Kept apart from the types they limit so a change here
// does not rebuild everything that includes grid.hpp.
#include <climits>
#include <cstdint>

namespace mapfw {

// Cell ids (CellId) are 32-bit, so a grid has at most 2^31 - 1 cells; larger ones
// are refused (Grid throws std::invalid_argument, the map parsers an InputError).
inline constexpr int64_t kMaxGridCells = INT32_MAX;

// A generated map's side (random, mazes, empty, warehouse): 4096 x 4096 is already
// ~400 MB as a Grid (about 25 bytes a cell with its move table and components).
inline constexpr int kMaxGeneratedSide = 4096;

// The maps of one job or one suite family, in cells: ~400 MB as Grids. The published
// suites need under 1 million (128 maps of 64 x 64, 137 of 60 x 60).
inline constexpr int64_t kMaxTotalCells = int64_t{1} << 24;

inline constexpr int kMaxMaps = 100000;          // maps of one job or one generator entry
inline constexpr int kMaxAgents = 100000;        // agents in one episode
inline constexpr int kMaxHorizon = 1000000;      // steps of one episode
inline constexpr int kMaxListEntries = 100000;   // seeds (or agent counts) listed or in a range
inline constexpr int64_t kMaxEpisodes = 50000000;  // episodes of one job or one suite family

}  // namespace mapfw
