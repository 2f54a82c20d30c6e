#pragma once
// Helpers shared by the OSM tests: data paths, temporary folders, probing cells by coordinates.
#include <string>

#include "mapfw/osm/generator.hpp"
#include "test_files.hpp"

namespace osm_test {

inline std::string data(const std::string& name) { return std::string(MAPFW_SHARED_DIR) + "/data/osm/" + name; }

// A fresh folder (removed first if a previous run left it; the process id keeps test cases that
// CTest runs in parallel apart).
inline std::string fresh_dir(const std::string& name) { return mapfw::test::fresh_temp_dir("osm-" + name).string(); }

inline std::string slurp(const std::string& path) { return mapfw::test::read_file_bytes(path); }

// The drawn (not cleaned) value of the region cell holding lon/lat: 1 free, 0 blocked, -1 outside.
inline int drawn_value(const mapfw::osm::TileGenerator& g, double lon, double lat) {
  const mapfw::Cell cell = g.cell_of(lon, lat);
  if (cell.row < 0) return -1;
  return g.draw(g.region_window(cell.row, cell.col, 1, 1)).at(0, 0);
}

// The value of that cell in its finished (cleaned) tile, for tiles laid side by side
// (stride == tile); -1 when no tile holds it.
inline int tile_value(const mapfw::osm::TileGenerator& g, int tile, double lon, double lat) {
  const mapfw::Cell cell = g.cell_of(lon, lat);
  if (cell.row < 0) return -1;
  const int ix = cell.col / tile, iy = (g.grid_rows() - 1 - cell.row) / tile;
  if (ix >= g.tiles_x() || iy >= g.tiles_y()) return -1;
  mapfw::Grid grid;
  g.make_tile(ix, iy, grid);
  const int row = cell.row - (g.grid_rows() - tile - iy * tile), col = cell.col - ix * tile;
  return grid.is_free(row, col) ? 1 : 0;
}

}  // namespace osm_test
