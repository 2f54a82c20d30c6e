#pragma once
// Where the maps of a suite family come from, and the operations on map lists
// that suite files describe: regex selection by name (pogema-toolbox's
// `map_name` patterns, anchored ^...$), cutting maps into tiles (the MovingAI
// family: 64x64 crops of 256x256 city maps), and picking an evenly spread subset
// (the quick variants).
#include <string>
#include <vector>

#include "mapfw/core/map_spec.hpp"

namespace mapfw::eval {

// Maps whose name matches `pattern` as a whole (ECMAScript regex), in list order.
// Throws InputError naming `source` for an invalid pattern.
std::vector<MapSpec> select_by_name(const std::vector<MapSpec>& maps, const std::string& pattern,
                                    const std::string& source);

// Cuts `map` into rows x cols tiles, row-major from the top-left corner, dropping
// partial tiles at the right and bottom edges. Tile k of a map named M is named
// M_NN (k zero-padded to two digits): Berlin_1_256.map gives Berlin_1_256_00 to
// Berlin_1_256_15, the names of MAPF-GPT's 04-movingai suite. Tiles keep no
// start/target pools or fixed agents. Throws std::invalid_argument when the map
// is smaller than one tile.
std::vector<MapSpec> crop_tiles(const MapSpec& map, int rows, int cols);

// `count` maps spread evenly over the list (indices floor(i * size / count)); the
// whole list when count <= 0 or count >= size.
std::vector<MapSpec> pick_evenly(const std::vector<MapSpec>& maps, int count);

// Every `.map` file in `dir` (not recursive) whose file name matches `pattern`,
// sorted by name; each map is named after its file stem. Throws InputError naming
// the folder when it does not exist.
std::vector<MapSpec> load_map_folder(const std::string& dir, const std::string& pattern = ".*\\.map");

}  // namespace mapfw::eval
