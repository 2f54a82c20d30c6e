#pragma once
// The map set of an OSM extract, a whole run: file -> tiles -> selected maps on disk, with provenance,
// attribution and a preview; and the 60 x 60 European-suite maps in memory.
#include <functional>
#include <string>
#include <vector>

#include "mapfw/core/map_spec.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/osm/generator.hpp"

namespace mapfw::osm {

// Every output carries this line (ODbL 1.0 §4.3).
inline constexpr const char* kAttribution = "© OpenStreetMap contributors, ODbL 1.0";
inline constexpr const char* kAttributionUrl = "https://www.openstreetmap.org/copyright";

struct MapSetOptions {
  std::string out_dir;
  int max_tiles = 0;      // 0: every tile that passes the filter
  int preview_tiles = 9;  // tiles shown in preview.png
  int downsample = 0;     // > 0: also write maps_<n>x<n>.yaml (downsample_connected)
};

// Called after each tile: tiles done, tiles in all, tiles kept so far.
using Progress = std::function<void(int done, int total, int kept)>;

struct MapSetSummary {
  FileDigest input;
  GeoBox region;
  int grid_rows = 0, grid_cols = 0;
  uint64_t features = 0;
  std::vector<TileRecord> tiles;    // every tile, in generation order
  std::vector<std::string> selected;  // names written to maps.yaml
  double selected_mean_free = 0;
  // Wall time of reading the file (libosmium, area assembly, projection) and of
  // everything after it; reported, never written to the outputs (they stay reproducible).
  double read_seconds = 0, tile_seconds = 0;
  double read_cpu_seconds = 0, tile_cpu_seconds = 0;  // process CPU time (all threads) of the same stages
  std::string maps_yaml, provenance_json, preview_png, downsampled_yaml;
};

// Writes <out>/maps/<name>.map per selected tile, <out>/maps.yaml,
// <out>/provenance.json, <out>/preview.png, <out>/ATTRIBUTION.txt and, when
// asked, <out>/maps_<n>x<n>.yaml. Tiles stream to disk as they are made; only
// their measures stay in memory. The same input and options give the same bytes.
MapSetSummary write_map_set(const std::string& input, const GenerateOptions& options,
                             const MapSetOptions& output, const Progress& progress = {});

// Chooses up to `max_tiles` kept tiles by score, greedily, with centres at least
// 0.6 tile sides apart, then fills up with the best remaining ones (the
// authors' release). Returns indices into `tiles` in ascending order; all kept
// tiles when max_tiles <= 0.
std::vector<size_t> select_tiles(const std::vector<TileRecord>& tiles, int max_tiles, int tile, int stride);

// The European-suite maps for one OSM extract: the selected tiles of a run with
// `options`, each downsampled to size x size with downsample_connected, named
// like the tiles. Nothing is written to disk.
// Writes maps as a maps.yaml whose first line is the ODbL attribution comment.
void write_attributed_maps_yaml(const std::vector<MapSpec>& maps, const std::string& path);

// Usage for a suite over several cities:
//   std::vector<MapSpec> all;
//   for (city : cities) { o.name = city.name; append(all, european_suite_maps(city.pbf, o)); }
//   write_attributed_maps_yaml(all, "europe/maps.yaml");
std::vector<MapSpec> european_suite_maps(const std::string& input, const GenerateOptions& options, int size = 60,
                                         int max_tiles = 0, const Progress& progress = {});

}  // namespace mapfw::osm
