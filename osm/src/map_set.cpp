#include "mapfw/osm/map_set.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/osm/downsample.hpp"
#include "mapfw/osm/png.hpp"

namespace fs = std::filesystem;

namespace mapfw::osm {
namespace {

nlohmann::ordered_json box_json(const GeoBox& b) {
  return {{"west", b.west}, {"south", b.south}, {"east", b.east}, {"north", b.north}};
}

nlohmann::ordered_json options_json(const GenerateOptions& o) {
  nlohmann::ordered_json j;
  j["preset"] = preset_name(o.read.preset);
  j["resolution_m"] = o.resolution_m;
  j["tile_cells"] = o.tile;
  j["stride_cells"] = o.stride;
  j["tile_m"] = o.tile * o.resolution_m;
  j["stride_m"] = o.stride * o.resolution_m;
  j["background"] = o.background == Background::Free ? "free" : "blocked";
  j["width_scale"] = o.read.width_scale;
  j["cleanup"] = {{"open_blocked", o.cleanup.open_blocked},
                  {"open_free", o.cleanup.open_free},
                  {"smooth_passes", o.cleanup.smooth_passes},
                  {"min_speck_cells", o.cleanup.min_speck_cells}};
  j["filter"] = {{"min_free", o.filter.min_free},
                 {"max_free", o.filter.max_free},
                 {"min_largest_component", o.filter.min_lcc},
                 {"min_coverage", o.filter.min_coverage}};
  j["largest_component_only"] = o.largest_component_only;
  j["name"] = o.name;
  if (o.read.bbox) j["bbox_requested"] = box_json(*o.read.bbox);
  return j;
}

nlohmann::ordered_json tile_json(const TileRecord& t, bool selected) {
  nlohmann::ordered_json j;
  j["name"] = t.name;
  j["ix"] = t.ix;
  j["iy"] = t.iy;
  j["free_ratio"] = std::round(t.stats.free_ratio * 1e4) / 1e4;
  j["largest_component"] = std::round(t.stats.lcc_share * 1e4) / 1e4;
  j["coverage"] = std::round(t.stats.coverage * 1e4) / 1e4;
  j["components"] = t.stats.components;
  j["junctions"] = t.stats.junctions;
  j["score"] = std::round(t.stats.score * 1e4) / 1e4;
  j["kept"] = t.kept();
  j["selected"] = selected;
  if (!t.kept()) j["reject"] = t.reject;
  return j;
}

// The maps side by side in a near-square arrangement, 4 px apart, free white and obstacles dark.
void write_preview(const std::vector<Grid>& maps, const std::string& path, const std::string& description) {
  if (maps.empty()) return;
  const int n = static_cast<int>(maps.size());
  const int per_row = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows_of_tiles = (n + per_row - 1) / per_row;
  const int side = maps.front().rows(), gap = 4;
  GreyImage image(per_row * side + (per_row + 1) * gap, rows_of_tiles * side + (rows_of_tiles + 1) * gap, 160);
  for (int i = 0; i < n; ++i) {
    const int x0 = gap + (i % per_row) * (side + gap), y0 = gap + (i / per_row) * (side + gap);
    for (int r = 0; r < maps[i].rows(); ++r)
      for (int c = 0; c < maps[i].cols(); ++c) image.at(x0 + c, y0 + r) = maps[i].is_free(r, c) ? 255 : 40;
  }
  write_png(image, path, {{"Copyright", kAttribution}, {"Source", kAttributionUrl}, {"Description", description}});
}

void write_text(const std::string& path, const std::string& text) { write_file_atomically(path, text); }

// maps.yaml opens with the attribution as a YAML comment, then the maps one by
// one, read back from their .map files so memory holds a single map at a time.
void write_attribution_comment(std::ostream& out) { out << "# " << kAttribution << " (" << kAttributionUrl << ")\n"; }

void write_yaml_from_files(const std::string& path, const std::vector<std::string>& names, const std::string& maps_dir,
                           int downsample) {
  std::ostringstream out;
  write_attribution_comment(out);
  for (const std::string& name : names) {
    Grid grid = read_movingai_map(maps_dir + "/" + name + ".map");
    if (downsample > 0) grid = downsample_connected(grid, downsample, downsample);
    MapSpec spec;
    spec.name = name;
    spec.grid = std::move(grid);
    write_maps_yaml(std::vector<MapSpec>{std::move(spec)}, out);
  }
  write_file_atomically(path, out.view());
}

// Makes every tile in row-major order, reporting progress. A kept tile is handed to
// on_kept(index, record, tile) while it is in memory; afterwards only its record stays.
template <typename OnKept>
std::vector<TileRecord> make_all_tiles(const TileGenerator& generator, const Progress& progress, OnKept&& on_kept) {
  std::vector<TileRecord> records;
  const int total = generator.tile_count();
  int kept = 0;
  Grid tile;
  for (int iy = 0; iy < generator.tiles_y(); ++iy)
    for (int ix = 0; ix < generator.tiles_x(); ++ix) {
      TileRecord record = generator.make_tile(ix, iy, tile);
      if (record.kept()) {
        on_kept(records.size(), record, tile);
        ++kept;
      }
      records.push_back(std::move(record));
      if (progress) progress(static_cast<int>(records.size()), total, kept);
    }
  return records;
}

}  // namespace

void write_attributed_maps_yaml(const std::vector<MapSpec>& maps, const std::string& path) {
  std::ostringstream out;
  write_attribution_comment(out);
  write_maps_yaml(maps, out);
  write_file_atomically(path, out.view());
}

std::vector<size_t> select_tiles(const std::vector<TileRecord>& tiles, int max_tiles, int tile, int stride) {
  std::vector<size_t> kept;
  for (size_t i = 0; i < tiles.size(); ++i)
    if (tiles[i].kept()) kept.push_back(i);
  if (max_tiles <= 0 || static_cast<int>(kept.size()) <= max_tiles) return kept;
  std::vector<size_t> by_score = kept;
  std::stable_sort(by_score.begin(), by_score.end(),
                   [&](size_t a, size_t b) { return tiles[a].stats.score > tiles[b].stats.score; });
  std::vector<size_t> chosen;
  std::vector<uint8_t> taken(tiles.size(), 0);
  const double min_distance = 0.6 * tile;
  for (size_t i : by_score) {
    if (static_cast<int>(chosen.size()) == max_tiles) break;
    const bool far = std::all_of(chosen.begin(), chosen.end(), [&](size_t j) {
      return std::hypot(double(tiles[i].ix - tiles[j].ix), double(tiles[i].iy - tiles[j].iy)) * stride >= min_distance;
    });
    if (far) {
      chosen.push_back(i);
      taken[i] = 1;
    }
  }
  for (size_t i : by_score) {
    if (static_cast<int>(chosen.size()) == max_tiles) break;
    if (!taken[i]) chosen.push_back(i);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

MapSetSummary write_map_set(const std::string& input, const GenerateOptions& options, const MapSetOptions& output,
                             const Progress& progress) {
  if (output.out_dir.empty()) throw InputError("--out", 0, "an output directory is required");
  if (output.downsample < 0 || output.downsample > options.tile)
    throw InputError("--downsample", 0, "must be between 1 and the tile size (" + std::to_string(options.tile) +
                                            "), got " + std::to_string(output.downsample));
  MapSetSummary summary;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const FeatureSet features = read_features(input, options.read);  // first: it explains a bad file best
  const auto read_done = std::chrono::steady_clock::now();
  const std::clock_t cpu_read_done = std::clock();
  summary.read_seconds = std::chrono::duration<double>(read_done - start).count();
  summary.read_cpu_seconds = double(cpu_read_done - cpu_start) / CLOCKS_PER_SEC;
  summary.input = sha256_file(input);
  const TileGenerator generator(features, options);
  summary.region = features.region;
  summary.grid_rows = generator.grid_rows();
  summary.grid_cols = generator.grid_cols();
  summary.features = features.features.size();

  const std::string maps_dir = output.out_dir + "/maps";
  std::error_code ec;
  fs::create_directories(maps_dir, ec);
  if (ec) throw InputError(output.out_dir, 0, "cannot create the output directory: " + ec.message());
  // A previous run's maps would otherwise mix with this one's.
  for (const auto& entry : fs::directory_iterator(maps_dir))
    if (entry.path().extension() == ".map") fs::remove(entry.path());

  // Pass over every tile: kept ones go to disk at once, only measures stay.
  summary.tiles = make_all_tiles(generator, progress, [&](size_t, const TileRecord& record, const Grid& tile) {
    write_movingai_map(tile, maps_dir + "/" + record.name + ".map");
  });
  const int total = generator.tile_count();
  const int kept = static_cast<int>(
      std::count_if(summary.tiles.begin(), summary.tiles.end(), [](const TileRecord& t) { return t.kept(); }));

  const std::vector<size_t> chosen = select_tiles(summary.tiles, output.max_tiles, options.tile, options.stride);
  std::vector<uint8_t> is_selected(summary.tiles.size(), 0);
  double free_sum = 0;
  for (size_t i : chosen) {
    is_selected[i] = 1;
    summary.selected.push_back(summary.tiles[i].name);
    free_sum += summary.tiles[i].stats.free_ratio;
  }
  summary.selected_mean_free = chosen.empty() ? 0.0 : free_sum / chosen.size();
  for (size_t i = 0; i < summary.tiles.size(); ++i)
    if (summary.tiles[i].kept() && !is_selected[i]) fs::remove(maps_dir + "/" + summary.tiles[i].name + ".map");

  summary.maps_yaml = output.out_dir + "/maps.yaml";
  write_yaml_from_files(summary.maps_yaml, summary.selected, maps_dir, 0);
  if (output.downsample > 0) {
    const std::string n = std::to_string(output.downsample);
    summary.downsampled_yaml = output.out_dir + "/maps_" + n + "x" + n + ".yaml";
    write_yaml_from_files(summary.downsampled_yaml, summary.selected, maps_dir, output.downsample);
  }

  std::vector<Grid> preview;
  for (size_t k = 0; k < summary.selected.size() && static_cast<int>(k) < output.preview_tiles; ++k)
    preview.push_back(read_movingai_map(maps_dir + "/" + summary.selected[k] + ".map"));
  if (!preview.empty()) {
    summary.preview_png = output.out_dir + "/preview.png";
    write_preview(preview, summary.preview_png,
                  "mapfw osm " + std::string(preset_name(options.read.preset)) + ": " + fs::path(input).filename().string());
  }

  nlohmann::ordered_json p;
  p["attribution"] = kAttribution;
  p["attribution_url"] = kAttributionUrl;
  p["generator"] = "mapfw osm";
  p["input"] = {{"file", fs::path(input).filename().string()},
                {"sha256", summary.input.sha256_hex},
                {"bytes", summary.input.bytes}};
  p["bbox"] = {{"data", box_json(features.data_bounds)}, {"region", box_json(features.region)}};
  p["projection"] = {{"kind", "spherical transverse Mercator"},
                     {"lon0", features.projection.lon0()},
                     {"lat0", features.projection.lat0()},
                     {"region_m", {{"width", features.region_m.width()}, {"height", features.region_m.height()}}}};
  p["parameters"] = options_json(options);
  if (output.max_tiles > 0) p["parameters"]["max_tiles"] = output.max_tiles;
  if (output.downsample > 0) p["parameters"]["downsample"] = output.downsample;
  nlohmann::ordered_json layers;
  for (int l = 0; l < kNumLayers; ++l) layers[layer_name(static_cast<Layer>(l))] = features.per_layer[l];
  p["counts"] = {{"nodes", features.nodes},
                 {"ways", features.ways},
                 {"relations", features.relations},
                 {"areas", features.areas},
                 {"features", layers},
                 {"grid", {{"rows", summary.grid_rows}, {"cols", summary.grid_cols}}},
                 {"tiles", total},
                 {"kept", kept},
                 {"selected", static_cast<int>(chosen.size())}};
  nlohmann::ordered_json tiles = nlohmann::ordered_json::array();
  for (size_t i = 0; i < summary.tiles.size(); ++i) tiles.push_back(tile_json(summary.tiles[i], is_selected[i]));
  p["tiles"] = std::move(tiles);
  summary.tile_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - read_done).count();
  summary.tile_cpu_seconds = double(std::clock() - cpu_read_done) / CLOCKS_PER_SEC;
  summary.provenance_json = output.out_dir + "/provenance.json";
  write_text(summary.provenance_json, p.dump(2) + "\n");
  write_text(output.out_dir + "/ATTRIBUTION.txt",
             std::string("Map data ") + kAttribution + ".\n" +
                 "These maps are derived from OpenStreetMap data, available under the Open Database License 1.0: " +
                 kAttributionUrl + "\nA redistributed derived database must carry this notice and stay under ODbL.\n");
  return summary;
}

std::vector<MapSpec> european_suite_maps(const std::string& input, const GenerateOptions& options, int size,
                                         int max_tiles, const Progress& progress) {
  const FeatureSet features = read_features(input, options.read);
  const TileGenerator generator(features, options);
  std::vector<Grid> small(generator.tile_count());  // size x size maps of kept tiles, so memory stays small
  std::vector<TileRecord> records = make_all_tiles(generator, progress, [&](size_t i, const TileRecord&, const Grid& tile) {
    small[i] = downsample_connected(tile, size, size);
  });
  std::vector<MapSpec> maps;
  for (size_t i : select_tiles(records, max_tiles, options.tile, options.stride)) {
    MapSpec spec;
    spec.name = records[i].name;
    spec.grid = std::move(small[i]);
    maps.push_back(std::move(spec));
  }
  return maps;
}

}  // namespace mapfw::osm
