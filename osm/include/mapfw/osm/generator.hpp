#pragma once
// From features to filtered tiles. The region is never rasterised as a whole:
// each tile is drawn on its own, with a margin wide enough for the clean-up
// steps, from the features a bucket index finds for it. Memory therefore grows
// with the features and one tile, not with the region (batch mode).
#include <functional>
#include <string>
#include <vector>

#include "mapfw/core/grid.hpp"
#include "mapfw/osm/features.hpp"
#include "mapfw/osm/morphology.hpp"
#include "mapfw/osm/raster.hpp"
#include "mapfw/osm/tile_stats.hpp"

namespace mapfw::osm {

// Bounds on the plan of one region, checked before anything is sized from it: a file of a
// few hundred bytes whose nodes (or --bbox) span a continent at 1 m per cell is refused with
// its size, not planned (10 degrees at 1 m once made 18.8 million tiles and hung). A million
// 256-cell tiles is 256 km x 256 km at 1 m, far beyond a city (Helsinki's extract: 18 tiles)
// and hours of work at several ms a tile.
inline constexpr int64_t kMaxRegionSide = int64_t{1} << 24;     // cells per side of the region grid
inline constexpr int64_t kMaxRegionTiles = 1000000;             // tiles planned in one region
inline constexpr int64_t kMaxBuckets = 4 * kMaxRegionTiles;     // cells of the feature index (one per tile side)
inline constexpr int64_t kMaxBucketEntries = int64_t{1} << 26;  // feature ids in it (256 MB)

// What a cell no rule speaks for becomes.
enum class Background { Free, Blocked };

struct Cleanup {
  int open_blocked = 0;     // remove obstacle slivers thinner than this many cells
  int open_free = 2;        // remove free gaps narrower than this many cells
  int smooth_passes = 0;    // 3x3 majority passes (boundary smoothing)
  int min_speck_cells = 4;  // obstacle and free components smaller than this are removed
};

struct GenerateOptions {
  ReadOptions read;  // preset, bounding box, width scale
  double resolution_m = 1.0;
  int tile = 256;
  int stride = 256;
  Background background = Background::Free;
  Cleanup cleanup;
  TileFilter filter;
  bool largest_component_only = false;  // block every free cell outside a kept tile's largest component
  std::string name = "osm";             // tile names: <name>-tile_<ix>_<iy>
  // The defaults of each preset: paper = 1 m/cell, 256-cell tiles side by side,
  // free background; roads = 12 m/cell (3072 m tiles), stride 128 (1536 m),
  // blocked background, no clean-up, the release's filter thresholds.
  static GenerateOptions for_preset(Preset preset);
};

// One tile of the region: ix counts columns from the west, iy rows from the south.
struct TileRecord {
  std::string name;
  int ix = 0, iy = 0;
  TileStats stats;
  std::string reject;  // empty when kept
  bool kept() const { return reject.empty(); }
};

class TileGenerator {
 public:
  // Throws InputError when the region at this resolution holds no whole tile,
  // or when an option is out of range.
  TileGenerator(const FeatureSet& features, const GenerateOptions& options);

  int grid_rows() const { return grid_rows_; }
  int grid_cols() const { return grid_cols_; }
  int tiles_x() const { return tiles_x_; }
  int tiles_y() const { return tiles_y_; }
  int tile_count() const { return tiles_x_ * tiles_y_; }
  std::string tile_name(int ix, int iy) const;

  // Draws, cleans, measures and filters one tile. `tile` receives the map
  // (after largest_component_only, when set).
  TileRecord make_tile(int ix, int iy, Grid& tile) const;
  // Draws an arbitrary window (no clean-up): used by tests and diagnostics.
  Raster draw(const Window& window) const;
  // The window of region cells (row 0 = north edge of the region).
  Window region_window(int row0, int col0, int rows, int cols) const;
  // The region cell containing a longitude/latitude, or {-1,-1} outside the region.
  Cell cell_of(double lon, double lat) const;

 private:
  std::vector<uint32_t> features_near(const RectM& rect) const;
  void clean(Mask& mask) const;

  const FeatureSet& set_;
  GenerateOptions options_;
  int grid_rows_ = 0, grid_cols_ = 0, tiles_x_ = 0, tiles_y_ = 0, margin_ = 0;
  double top_y_ = 0;
  // Bucket index over the region: buckets of one tile's side, feature ids in drawing order.
  double bucket_m_ = 1;
  int buckets_x_ = 0, buckets_y_ = 0;
  std::vector<std::vector<uint32_t>> buckets_;
};

}  // namespace mapfw::osm
