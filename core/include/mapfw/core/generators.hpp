#pragma once
// Map generators, deterministic by seed (SPEC §3). Each returns a MapSpec whose
// name encodes the family and seed, e.g. "random-seed-007".
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mapfw/core/map_spec.hpp"

namespace mapfw {

struct RandomMapParams {
  int min_side = 17, max_side = 21;        // rows and cols drawn independently
  double min_density = 0.1, max_density = 0.3;
};
// Exactly floor(rows*cols*density) obstacles on distinct random cells (pogema-toolbox's generator).
MapSpec generate_random_map(const RandomMapParams& params, uint64_t seed);

struct MazeParams {
  int min_side = 17, max_side = 21;  // final sides are odd: 2*floor(side/2)+1
};
// PRIMAL2-style mazes as pogema-toolbox builds them (reference/pogema.md §4.3).
MapSpec generate_maze(const MazeParams& params, uint64_t seed);

struct WarehouseParams {
  int shelf_rows = 8;         // rows of shelf blocks
  int blocks_per_row = 3;     // shelf blocks per row
  int block_length = 10;      // shelf cells per block
  int flank = 7;              // columns on each side holding the start stations
};
// Layout of `wfi_warehouse` (kiva.map, 33x46 with the defaults): `@` start
// stations on the flanks, `$` endpoints beside shelves, `!` corridors.
MapSpec generate_warehouse(const WarehouseParams& params, uint64_t seed);
// Rows and cols the layout of `params` has, in 64 bits (the parameters may be
// hostile: callers bound the cells before generate_warehouse allocates them).
std::pair<int64_t, int64_t> warehouse_shape(const WarehouseParams& params);

// 5x5 cooperation puzzles: corridors, dead ends and rings.
MapSpec generate_puzzle(uint64_t seed);
MapSpec generate_empty(int rows, int cols);

// `count` maps of a family ("random", "mazes", "warehouse", "puzzles", "empty")
// for seeds seed, seed+1, ...; throws std::invalid_argument for an unknown family.
std::vector<MapSpec> generate_family(const std::string& family, int count, uint64_t seed);
const std::vector<std::string>& generator_families();

}  // namespace mapfw
