#include "mapfw/eval/suite_maps.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <stdexcept>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/map_io.hpp"
#include "name_pattern.hpp"

namespace mapfw::eval {

using detail::compile_name_pattern;

std::vector<MapSpec> select_by_name(const std::vector<MapSpec>& maps, const std::string& pattern,
                                    const std::string& source) {
  const std::regex re = compile_name_pattern(pattern, source, "map name pattern");
  std::vector<MapSpec> out;
  for (const auto& m : maps)
    if (std::regex_match(m.name, re)) out.push_back(m);
  return out;
}

std::vector<MapSpec> crop_tiles(const MapSpec& map, int rows, int cols) {
  const Grid& g = map.grid;
  if (rows < 1 || cols < 1 || g.rows() < rows || g.cols() < cols)
    throw std::invalid_argument("map '" + map.name + "' (" + std::to_string(g.rows()) + "x" + std::to_string(g.cols()) +
                                ") is smaller than one " + std::to_string(rows) + "x" + std::to_string(cols) + " tile");
  const int tiles_down = g.rows() / rows, tiles_across = g.cols() / cols;
  std::vector<MapSpec> out;
  for (int ty = 0; ty < tiles_down; ++ty)
    for (int tx = 0; tx < tiles_across; ++tx) {
      std::vector<uint8_t> free(static_cast<size_t>(rows) * cols);
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) free[static_cast<size_t>(r) * cols + c] = g.is_free(ty * rows + r, tx * cols + c);
      MapSpec tile;
      char suffix[16];
      std::snprintf(suffix, sizeof suffix, "_%02d", ty * tiles_across + tx);
      tile.name = map.name + suffix;
      tile.grid = Grid(rows, cols, std::move(free));
      out.push_back(std::move(tile));
    }
  return out;
}

std::vector<MapSpec> pick_evenly(const std::vector<MapSpec>& maps, int count) {
  if (count <= 0 || count >= static_cast<int>(maps.size())) return maps;
  std::vector<MapSpec> out;
  for (int i = 0; i < count; ++i) out.push_back(maps[static_cast<size_t>(i) * maps.size() / count]);
  return out;
}

std::vector<MapSpec> load_map_folder(const std::string& dir, const std::string& pattern) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, 0, "not a folder of .map files");
  const std::regex re = compile_name_pattern(pattern, dir, "file name pattern");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".map" &&
        std::regex_match(entry.path().filename().string(), re))
      files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<MapSpec> out;
  for (const auto& f : files) {
    auto maps = load_maps(f.string());
    out.insert(out.end(), maps.begin(), maps.end());
  }
  return out;
}

}  // namespace mapfw::eval
