// The `maps:` entries of a suite family: our generators, map files, folders of
// .map files and OSM extracts, followed by the optional crop / names / pick steps.
#include <algorithm>
#include <stdexcept>

#include "mapfw/core/limits.hpp"

#include "mapfw/core/generators.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/eval/suite_maps.hpp"
#include "suite_yaml.hpp"
#include "suite_osm.hpp"

namespace mapfw::eval::detail {

namespace {

std::vector<MapSpec> generate(const YamlContext& ctx, const YAML::Node& src, const std::string& field) {
  check_keys(ctx, src, field, {"generator", "count", "seed", "params", "names", "pick"});
  const std::string family = get_string(ctx, src["generator"], field + ".generator");
  const int count = src["count"] ? get_int(ctx, src["count"], field + ".count") : 1;
  const int first_seed = src["seed"] ? get_int(ctx, src["seed"], field + ".seed") : 0;
  if (count < 1 || count > kMaxMaps)
    fail(ctx, src["count"], field + ".count", "must be in [1, " + std::to_string(kMaxMaps) + "]");
  if (first_seed < 0) fail(ctx, src["seed"], field + ".seed", "must not be negative");
  // Seeds in 64 bits: a first seed near INT_MAX must not wrap.
  auto seed = [&](int i) { return static_cast<uint64_t>(first_seed) + static_cast<uint64_t>(i); };
  // Every map of the entry has at most (max_side + 2)^2 cells: the total is bounded once the first
  // map has shown the parameters are valid, before the others are made.
  auto require_cells = [&](int64_t cells_per_map) {
    require_cells_left(ctx, src["count"], field + ".count",
                       std::to_string(count) + " maps of up to " + std::to_string(cells_per_map) + " cells",
                       cells_per_map * count);
  };
  auto side = [](int s) { return static_cast<int64_t>(std::clamp(s, 0, kMaxGeneratedSide)) + 2; };  // mazes add a border
  const YAML::Node params = src["params"] ? src["params"] : YAML::Node(YAML::NodeType::Map);
  const std::string pfield = field + ".params";
  auto param_int = [&](const char* key, int fallback) {
    return params[key] ? get_int(ctx, params[key], pfield + "." + key) : fallback;
  };
  auto param_double = [&](const char* key, double fallback) {
    return params[key] ? get_double(ctx, params[key], pfield + "." + key) : fallback;
  };
  std::vector<MapSpec> maps;
  try {
    if (family == "random") {
      check_keys(ctx, params, pfield, {"min_side", "max_side", "min_density", "max_density"});
      RandomMapParams p;
      p.min_side = param_int("min_side", p.min_side);
      p.max_side = param_int("max_side", p.max_side);
      p.min_density = param_double("min_density", p.min_density);
      p.max_density = param_double("max_density", p.max_density);
      maps.push_back(generate_random_map(p, seed(0)));  // checks the parameters
      require_cells(side(p.max_side) * side(p.max_side));
      for (int i = 1; i < count; ++i) maps.push_back(generate_random_map(p, seed(i)));
    } else if (family == "mazes") {
      check_keys(ctx, params, pfield, {"min_side", "max_side"});
      MazeParams p;
      p.min_side = param_int("min_side", p.min_side);
      p.max_side = param_int("max_side", p.max_side);
      maps.push_back(generate_maze(p, seed(0)));  // checks the parameters
      require_cells(side(p.max_side) * side(p.max_side));
      for (int i = 1; i < count; ++i) maps.push_back(generate_maze(p, seed(i)));
    } else if (family == "warehouse") {
      check_keys(ctx, params, pfield, {"shelf_rows", "blocks_per_row", "block_length", "flank"});
      WarehouseParams p;
      p.shelf_rows = param_int("shelf_rows", p.shelf_rows);
      p.blocks_per_row = param_int("blocks_per_row", p.blocks_per_row);
      p.block_length = param_int("block_length", p.block_length);
      p.flank = param_int("flank", p.flank);
      if (count != 1) fail(ctx, src["count"], field + ".count", "the warehouse layout is fixed: vary the seeds instead");
      const auto [rows, cols] = warehouse_shape(p);
      // Sides past the generator's limit are refused by it, naming them; only a layout that
      // could be made is held to the budget.
      if (rows <= kMaxGeneratedSide && cols <= kMaxGeneratedSide) require_cells(rows * cols);
      maps.push_back(generate_warehouse(p, 0));
    } else if (family == "puzzles") {
      check_keys(ctx, params, pfield, {});
      require_cells(64);  // puzzles are 5 x 5 and smaller
      for (int i = 0; i < count; ++i) maps.push_back(generate_puzzle(seed(i)));
    } else if (family == "empty") {
      check_keys(ctx, params, pfield, {"rows", "cols"});
      const int rows = param_int("rows", 16), cols = param_int("cols", rows);
      if (rows < 1 || cols < 1 || rows > kMaxGeneratedSide || cols > kMaxGeneratedSide)
        fail(ctx, params, pfield, "rows and cols must be in [1, " + std::to_string(kMaxGeneratedSide) + "]");
      require_cells(int64_t{rows} * cols);
      for (int i = 0; i < count; ++i) maps.push_back(generate_empty(rows, cols));
    } else {
      std::string known;
      for (const auto& f : generator_families()) known += (known.empty() ? "" : ", ") + f;
      fail(ctx, src["generator"], field + ".generator", "unknown generator '" + family + "' (known: " + known + ")");
    }
  } catch (const std::invalid_argument& e) {
    fail(ctx, src, field, e.what());
  }
  return maps;
}

// `crop: 64` (square tiles) or `crop: {rows: 64, cols: 64}`.
std::vector<MapSpec> apply_crop(const YamlContext& ctx, const YAML::Node& crop, const std::string& field,
                                const std::vector<MapSpec>& maps) {
  int rows = 0, cols = 0;
  if (crop.IsMap()) {
    check_keys(ctx, crop, field, {"rows", "cols"});
    if (!crop["rows"]) fail(ctx, crop, field, "needs 'rows'");
    rows = get_int(ctx, crop["rows"], field + ".rows");
    cols = crop["cols"] ? get_int(ctx, crop["cols"], field + ".cols") : rows;
  } else {
    rows = cols = get_int(ctx, crop, field);
  }
  if (rows < 1 || cols < 1) fail(ctx, crop, field, "tile sides must be at least 1");
  std::vector<MapSpec> out;
  try {
    for (const auto& m : maps) {
      auto tiles = crop_tiles(m, rows, cols);
      out.insert(out.end(), tiles.begin(), tiles.end());
    }
  } catch (const std::invalid_argument& e) {
    fail(ctx, crop, field, e.what());
  }
  return out;
}

}  // namespace

std::vector<MapSpec> load_map_source(const YamlContext& ctx, const YAML::Node& src, const std::string& field) {
  if (!src || !src.IsMap()) fail(ctx, src, field, "expected a mapping with one of generator, file, folder, osm");
  std::vector<MapSpec> maps;
  if (src["generator"]) {
    maps = generate(ctx, src, field);
  } else if (src["file"]) {
    check_keys(ctx, src, field, {"file", "crop", "names", "pick"});
    const std::string path = resolve_path(ctx, src["file"], field + ".file");
    maps = load_maps(path);
  } else if (src["folder"]) {
    check_keys(ctx, src, field, {"folder", "pattern", "crop", "names", "pick"});
    const std::string dir = resolve_path(ctx, src["folder"], field + ".folder");
    const std::string pattern = src["pattern"] ? get_string(ctx, src["pattern"], field + ".pattern") : ".*\\.map";
    maps = load_map_folder(dir, pattern);
    if (maps.empty()) throw MissingInput(dir, 0, field + ".folder: no .map file matches '" + pattern + "'");
  } else if (src["osm"]) {
    check_keys(ctx, src, field, {"osm", "name", "size", "max_tiles", "preset", "names", "pick"});
    OsmSuiteSource osm;
    osm.path = resolve_path(ctx, src["osm"], field + ".osm");
    if (src["size"]) osm.size = get_int(ctx, src["size"], field + ".size");
    if (src["max_tiles"]) osm.max_tiles = get_int(ctx, src["max_tiles"], field + ".max_tiles");
    if (src["preset"]) osm.preset = get_string(ctx, src["preset"], field + ".preset");
    if (src["name"]) osm.name = get_string(ctx, src["name"], field + ".name");
    if (osm.size < 2 || osm.size > kMaxGeneratedSide)
      fail(ctx, src["size"], field + ".size", "must be in [2, " + std::to_string(kMaxGeneratedSide) + "]");
    if (osm.max_tiles < 0) fail(ctx, src["max_tiles"], field + ".max_tiles", "must not be negative");
    // One tile must fit what is left of the budget (and all of them when max_tiles says how many).
    const int64_t tile_cells = int64_t{osm.size} * osm.size;
    const int tiles = std::max(osm.max_tiles, 1);
    require_cells_left(ctx, src["size"], field + ".size",
                       std::to_string(tiles) + " tile(s) of " + std::to_string(tile_cells) + " cells", tile_cells * tiles);
    maps = load_osm_maps(osm, ctx.source + ": " + field + ".osm");
  } else {
    fail(ctx, src, field, "needs one of generator, file, folder, osm");
  }
  if (src["crop"]) maps = apply_crop(ctx, src["crop"], field + ".crop", maps);
  if (src["names"]) {
    const std::string pattern = get_string(ctx, src["names"], field + ".names");
    maps = select_by_name(maps, pattern, ctx.source);
    if (maps.empty()) fail(ctx, src["names"], field + ".names", "no map name matches '" + pattern + "'");
  }
  if (src["pick"]) {
    const int pick = get_int(ctx, src["pick"], field + ".pick");
    if (pick < 1) fail(ctx, src["pick"], field + ".pick", "must be at least 1");
    maps = pick_evenly(maps, pick);
  }
  charge_cells(ctx, src, field, maps);
  return maps;
}

}  // namespace mapfw::eval::detail
