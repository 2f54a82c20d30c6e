#include "mapfw/osm/generator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mapfw/core/errors.hpp"
#include "mapfw/osm/morphology.hpp"

namespace mapfw::osm {
namespace {
constexpr uint8_t kFree = 1, kBlocked = 0;
}

GenerateOptions GenerateOptions::for_preset(Preset preset) {
  GenerateOptions o;
  o.read.preset = preset;
  if (preset == Preset::Roads) {
    o.resolution_m = 12.0;
    o.tile = 256;
    o.stride = 128;
    o.background = Background::Blocked;
    o.cleanup = Cleanup{0, 0, 0, 0};
    o.filter = TileFilter{0.25, 0.70, 0.90, 0.75};
  }
  return o;
}

TileGenerator::TileGenerator(const FeatureSet& features, const GenerateOptions& options)
    : set_(features), options_(options) {
  const double res = options_.resolution_m;
  if (!(res > 0) || !std::isfinite(res)) throw InputError("--resolution-m", 0, "must be a positive number of metres");
  if (options_.tile < 8) throw InputError("--tile", 0, "must be at least 8 cells");
  if (options_.stride < 1) throw InputError("--stride", 0, "must be at least 1 cell");
  // The grid's size as doubles first: a hostile region at a fine resolution overflows int.
  const double cols_d = std::floor(set_.region_m.width() / res), rows_d = std::floor(set_.region_m.height() / res);
  if (!(cols_d <= kMaxRegionSide && rows_d <= kMaxRegionSide)) {
    char buffer[320];
    std::snprintf(buffer, sizeof buffer,
                  "the region is %.0f x %.0f m, which at %g m per cell is %.0f x %.0f cells: more than the %lld cells a "
                  "side may have (map a part of it with --bbox, or use a coarser resolution)",
                  set_.region_m.width(), set_.region_m.height(), res, cols_d, rows_d, static_cast<long long>(kMaxRegionSide));
    throw InputError("--resolution-m", 0, buffer);
  }
  grid_cols_ = static_cast<int>(cols_d);
  grid_rows_ = static_cast<int>(rows_d);
  if (grid_cols_ < options_.tile || grid_rows_ < options_.tile) {
    char buffer[256];
    std::snprintf(buffer, sizeof buffer,
                  "the region is %.0f x %.0f m, which at %g m per cell is %d x %d cells: smaller than one %d-cell "
                  "tile (use a coarser resolution, a smaller --tile or a larger region)",
                  set_.region_m.width(), set_.region_m.height(), res, std::max(grid_cols_, 0),
                  std::max(grid_rows_, 0), options_.tile);
    throw InputError("--resolution-m", 0, buffer);
  }
  tiles_x_ = (grid_cols_ - options_.tile) / options_.stride + 1;
  tiles_y_ = (grid_rows_ - options_.tile) / options_.stride + 1;
  if (int64_t{tiles_x_} * tiles_y_ > kMaxRegionTiles) {
    char buffer[320];
    std::snprintf(buffer, sizeof buffer,
                  "the region (%d x %d cells at %g m per cell) makes %d x %d = %lld tiles of %d cells, more than the "
                  "limit of %lld (map a part of it with --bbox, or use a coarser resolution or a larger --stride)",
                  grid_cols_, grid_rows_, res, tiles_x_, tiles_y_, static_cast<long long>(int64_t{tiles_x_} * tiles_y_),
                  options_.tile, static_cast<long long>(kMaxRegionTiles));
    throw InputError("--resolution-m", 0, buffer);
  }
  top_y_ = set_.region_m.min_y + grid_rows_ * res;

  // Wide enough that every clean-up step sees a tile's cells exactly as it would
  // in the whole region (openings reach k cells, smoothing one per pass, and a
  // speck smaller than N cells spans fewer than N).
  const Cleanup& c = options_.cleanup;
  margin_ = 2 * std::max(c.open_free, c.open_blocked) + c.smooth_passes + std::min(c.min_speck_cells, 64) + 2;

  bucket_m_ = options_.tile * res;
  buckets_x_ = static_cast<int>(std::ceil(grid_cols_ * res / bucket_m_)) + 1;
  buckets_y_ = static_cast<int>(std::ceil(grid_rows_ * res / bucket_m_)) + 1;
  if (int64_t{buckets_x_} * buckets_y_ > kMaxBuckets) {  // a stride far above the tile side
    char buffer[256];
    std::snprintf(buffer, sizeof buffer, "the feature index of the region needs %d x %d buckets, more than the limit of %lld",
                  buckets_x_, buckets_y_, static_cast<long long>(kMaxBuckets));
    throw InputError("--stride", 0, buffer);
  }
  buckets_.resize(static_cast<size_t>(buckets_x_) * buckets_y_);
  int64_t entries = 0;
  const double reach = margin_ * res;
  const RectM& region = set_.region_m;
  for (uint32_t i = 0; i < set_.features.size(); ++i) {
    const Feature& f = set_.features[i];
    const double pad = f.is_area ? 0.0 : draw_radius_m(f, res);
    const RectM b{f.bounds.min_x - pad, f.bounds.min_y - pad, f.bounds.max_x + pad, f.bounds.max_y + pad};
    if (b.max_x < region.min_x - reach || b.min_x > region.max_x + reach || b.max_y < region.min_y - reach ||
        b.min_y > region.max_y + reach)
      continue;
    const auto bucket = [&](double v, double origin, int count) {
      return std::clamp(static_cast<int>(std::floor((v - origin) / bucket_m_)), 0, count - 1);
    };
    const int x0 = bucket(b.min_x, region.min_x, buckets_x_), x1 = bucket(b.max_x, region.min_x, buckets_x_);
    const int y0 = bucket(b.min_y, region.min_y, buckets_y_), y1 = bucket(b.max_y, region.min_y, buckets_y_);
    entries += int64_t{x1 - x0 + 1} * (y1 - y0 + 1);
    if (entries > kMaxBucketEntries) {
      char buffer[256];
      std::snprintf(buffer, sizeof buffer,
                    "the features cover more than %lld bucket cells of the region's index (%zu features, %d x %d buckets)",
                    static_cast<long long>(kMaxBucketEntries), set_.features.size(), buckets_x_, buckets_y_);
      throw InputError("--input", 0, buffer);
    }
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) buckets_[static_cast<size_t>(y) * buckets_x_ + x].push_back(i);
  }
}

std::string TileGenerator::tile_name(int ix, int iy) const {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "-tile_%03d_%03d", ix, iy);
  return options_.name + buffer;
}

Window TileGenerator::region_window(int row0, int col0, int rows, int cols) const {
  const double res = options_.resolution_m;
  return Window{set_.region_m.min_x + col0 * res, top_y_ - row0 * res, res, rows, cols};
}

Cell TileGenerator::cell_of(double lon, double lat) const {
  const PointM p = set_.projection.forward(lon, lat);
  const int col = static_cast<int>(std::floor((p.x - set_.region_m.min_x) / options_.resolution_m));
  const int row = static_cast<int>(std::floor((top_y_ - p.y) / options_.resolution_m));
  if (row < 0 || col < 0 || row >= grid_rows_ || col >= grid_cols_) return {-1, -1};
  return {row, col};
}

std::vector<uint32_t> TileGenerator::features_near(const RectM& rect) const {
  const auto bucket = [&](double v, double origin, int count) {
    return std::clamp(static_cast<int>(std::floor((v - origin) / bucket_m_)), 0, count - 1);
  };
  const RectM& region = set_.region_m;
  std::vector<uint32_t> ids;
  for (int y = bucket(rect.min_y, region.min_y, buckets_y_); y <= bucket(rect.max_y, region.min_y, buckets_y_); ++y)
    for (int x = bucket(rect.min_x, region.min_x, buckets_x_); x <= bucket(rect.max_x, region.min_x, buckets_x_); ++x) {
      const auto& b = buckets_[static_cast<size_t>(y) * buckets_x_ + x];
      ids.insert(ids.end(), b.begin(), b.end());
    }
  // Ids are positions in the drawing order, so sorting restores it.
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

Raster TileGenerator::draw(const Window& window) const {
  Raster raster(window, options_.background == Background::Free ? kFree : kBlocked);
  const RectM rect = window.rect();
  for (uint32_t id : features_near(rect)) {
    const Feature& f = set_.features[id];
    const uint8_t value = layer_is_free(f.layer) ? kFree : kBlocked;
    if (f.is_area) {
      if (f.bounds.max_x < rect.min_x || f.bounds.min_x > rect.max_x || f.bounds.max_y < rect.min_y ||
          f.bounds.min_y > rect.max_y)
        continue;
      raster.fill_polygon(f, value);
    } else {
      raster.fill_buffered_line(f, draw_radius_m(f, window.resolution_m), value);
    }
  }
  return raster;
}

void TileGenerator::clean(Mask& mask) const {
  const Cleanup& c = options_.cleanup;
  open_blocked(mask, c.open_blocked);
  open_free(mask, c.open_free);
  majority_smooth(mask, c.smooth_passes);
  remove_small_components(mask, kBlocked, c.min_speck_cells);
  remove_small_components(mask, kFree, c.min_speck_cells);
}

TileRecord TileGenerator::make_tile(int ix, int iy, Grid& tile) const {
  const int T = options_.tile, m = margin_;
  const int col0 = ix * options_.stride;
  const int row0 = grid_rows_ - T - iy * options_.stride;  // iy counts from the south
  Raster raster = draw(region_window(row0 - m, col0 - m, T + 2 * m, T + 2 * m));
  Mask mask{raster.rows(), raster.cols(), std::move(raster.cells())};
  clean(mask);

  std::vector<uint8_t> cells(static_cast<size_t>(T) * T);
  for (int r = 0; r < T; ++r)
    for (int c = 0; c < T; ++c) cells[static_cast<size_t>(r) * T + c] = mask.at(r + m, c + m);
  tile = Grid(T, T, std::move(cells));

  TileRecord record;
  record.name = tile_name(ix, iy);
  record.ix = ix;
  record.iy = iy;
  record.stats = measure_tile(tile);
  record.reject = reject_reason(record.stats, options_.filter);
  if (record.kept() && options_.largest_component_only && record.stats.components > 1) {
    const std::vector<int>& label = tile.components();
    const int lcc = largest_component(tile);
    std::vector<uint8_t> only(tile.size());
    for (int v = 0; v < tile.size(); ++v) only[v] = label[v] == lcc ? 1 : 0;
    tile = Grid(T, T, std::move(only));
  }
  return record;
}

}  // namespace mapfw::osm
