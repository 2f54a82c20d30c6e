// `mapfw osm`: OpenStreetMap extract -> MovingAI tiles + maps.yaml + provenance (SPEC §9, docs/osm.md).
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "command_registry.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/osm/map_set.hpp"

namespace mapfw::app {
namespace {

struct OsmArgs {
  std::string input, out, bbox, preset = "paper", name, background;
  double resolution_m = 0, min_free = 0, max_free = 0, min_lcc = 0, min_coverage = 0, width_scale = 1;
  int tile = 0, stride = 0, open_free = 0, open_blocked = 0, smooth = 0, min_speck = 0;
  int max_tiles = 0, downsample = 0, preview_tiles = 9;
  bool lcc_only = false, quiet = false;
};

// Options given on the command line override the preset's defaults; the rest keep them.
struct Given {
  CLI::Option *resolution, *tile, *stride, *background, *open_free, *open_blocked, *smooth, *min_speck, *min_free,
      *max_free, *min_lcc, *min_coverage;
};

// One line on stderr, redrawn in place on a terminal, every 10 % otherwise.
class ProgressBar {
 public:
  explicit ProgressBar(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}
  void operator()(int done, int total, int kept) {
    if (quiet_ || total <= 0) return;
    const int tenth = done * 10 / total;
    if (!tty_ && tenth == last_tenth_ && done != total) return;
    last_tenth_ = tenth;
    constexpr int kWidth = 30;
    const int filled = done * kWidth / total;
    std::fprintf(stderr, "%s[osm] [%.*s%*s] %d/%d tiles, %d kept%s", tty_ ? "\r" : "", filled,
                 "##############################", kWidth - filled, "", done, total, kept,
                 tty_ && done != total ? "" : "\n");
    std::fflush(stderr);
  }

 private:
  bool quiet_, tty_;
  int last_tenth_ = -1;
};

void run_osm(const OsmArgs& a, const Given& given) {
  osm::GenerateOptions o = osm::GenerateOptions::for_preset(osm::parse_preset(a.preset));
  if (!a.bbox.empty()) o.read.bbox = osm::parse_geobox(a.bbox, "--bbox");
  o.read.width_scale = a.width_scale;
  if (given.resolution->count()) o.resolution_m = a.resolution_m;
  if (given.tile->count()) {
    o.tile = a.tile;
    if (!given.stride->count()) o.stride = o.read.preset == osm::Preset::Roads ? a.tile / 2 : a.tile;
  }
  if (given.stride->count()) o.stride = a.stride;
  if (given.background->count()) {
    if (a.background != "free" && a.background != "blocked")
      throw InputError("--background", 0, "expected free or blocked, got '" + a.background + "'");
    o.background = a.background == "free" ? osm::Background::Free : osm::Background::Blocked;
  }
  if (given.open_free->count()) o.cleanup.open_free = a.open_free;
  if (given.open_blocked->count()) o.cleanup.open_blocked = a.open_blocked;
  if (given.smooth->count()) o.cleanup.smooth_passes = a.smooth;
  if (given.min_speck->count()) o.cleanup.min_speck_cells = a.min_speck;
  if (given.min_free->count()) o.filter.min_free = a.min_free;
  if (given.max_free->count()) o.filter.max_free = a.max_free;
  if (given.min_lcc->count()) o.filter.min_lcc = a.min_lcc;
  if (given.min_coverage->count()) o.filter.min_coverage = a.min_coverage;
  o.largest_component_only = a.lcc_only;
  o.name = a.name;
  if (o.name.empty()) {
    o.name = std::filesystem::path(a.input).filename().string();
    o.name = o.name.substr(0, o.name.find('.'));
  }

  osm::MapSetOptions out;
  out.out_dir = a.out;
  out.max_tiles = a.max_tiles;
  out.downsample = a.downsample;
  out.preview_tiles = a.preview_tiles;

  ProgressBar bar(a.quiet);
  if (!a.quiet) {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(a.input, ec);
    if (!ec) std::fprintf(stderr, "[osm] reading %s (%.1f MB), preset %s\n", a.input.c_str(), bytes / 1e6, a.preset.c_str());
  }
  const auto start = std::chrono::steady_clock::now();
  const osm::MapSetSummary s = osm::write_map_set(a.input, o, out, std::ref(bar));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  int kept = 0;
  for (const auto& t : s.tiles) kept += t.kept() ? 1 : 0;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("%s: preset %s, %g m/cell, grid %d x %d cells, %llu features\n", a.input.c_str(), a.preset.c_str(),
              o.resolution_m, s.grid_cols, s.grid_rows, static_cast<unsigned long long>(s.features));
  const double cpu_s = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  std::printf("tiles %zu, kept %d, written %zu, mean free ratio %.3f, %.2f s (cpu %.2f s), peak memory %.0f MB\n",
              s.tiles.size(), kept, s.selected.size(), s.selected_mean_free, seconds, cpu_s, usage.ru_maxrss / 1024.0);
  std::printf("reading %.2f s (cpu %.2f s), then hashing, tiling, writing %.2f s (cpu %.2f s, %.1fx the reading)\n",
              s.read_seconds, s.read_cpu_seconds, s.tile_seconds, s.tile_cpu_seconds,
              s.read_cpu_seconds > 0 ? s.tile_cpu_seconds / s.read_cpu_seconds : 0.0);
  std::printf("wrote %s, %s%s%s\n", s.maps_yaml.c_str(), s.provenance_json.c_str(),
              s.preview_png.empty() ? "" : (", " + s.preview_png).c_str(),
              s.downsampled_yaml.empty() ? "" : (", " + s.downsampled_yaml).c_str());
  std::printf("%s\n", osm::kAttribution);
  if (s.selected.empty()) throw CommandFailed("no tile passed the filters (see " + s.provenance_json + ")", ExitCode::Failed);
}

void setup(CLI::App& root) {
  auto args = std::make_shared<OsmArgs>();
  auto given = std::make_shared<Given>();
  CLI::App* cmd = root.add_subcommand("osm", "Generate grid maps from an OpenStreetMap extract (.osm, .osm.bz2, .osm.pbf)");
  cmd->add_option("--input", args->input, "OSM file")->required();
  cmd->add_option("--out", args->out, "output directory")->required();
  cmd->add_option("--bbox", args->bbox, "W,S,E,N in degrees: map only this part of the data");
  cmd->add_option("--preset", args->preset, "paper (walkable tags, 1 m/cell) or roads (buffered roads, 12 m/cell)")
      ->capture_default_str();
  cmd->add_option("--name", args->name, "prefix of the tile names (default: input file name)");
  given->resolution = cmd->add_option("--resolution-m", args->resolution_m, "metres per cell (paper 1, roads 12)");
  given->tile = cmd->add_option("--tile", args->tile, "tile side in cells (256)");
  given->stride = cmd->add_option("--stride", args->stride, "tile step in cells (paper: the tile side, roads: half)");
  given->background = cmd->add_option("--background", args->background,
                                      "what untagged land becomes: free or blocked (paper free, roads blocked)");
  given->open_free = cmd->add_option("--open-free", args->open_free, "close free gaps narrower than N cells (paper 2)");
  given->open_blocked = cmd->add_option("--open-blocked", args->open_blocked, "remove obstacles thinner than N cells");
  given->smooth = cmd->add_option("--smooth", args->smooth, "3x3 majority passes for boundary smoothing");
  given->min_speck = cmd->add_option("--min-speck", args->min_speck, "remove components under N cells (paper 4)");
  given->min_free = cmd->add_option("--min-free", args->min_free, "keep tiles with free ratio >= X");
  given->max_free = cmd->add_option("--max-free", args->max_free, "keep tiles with free ratio <= X");
  given->min_lcc = cmd->add_option("--min-lcc", args->min_lcc, "keep tiles whose largest component holds >= X of the free cells");
  given->min_coverage = cmd->add_option("--min-coverage", args->min_coverage, "keep tiles with block coverage >= X");
  cmd->add_option("--max-tiles", args->max_tiles, "write at most N tiles, best score first, spread out (0: all)");
  cmd->add_option("--downsample", args->downsample, "also write maps_NxN.yaml, e.g. 60 for the European suite");
  cmd->add_option("--preview-tiles", args->preview_tiles, "tiles in preview.png")->capture_default_str();
  cmd->add_option("--width-scale", args->width_scale, "multiply walkable way widths")->capture_default_str();
  cmd->add_flag("--largest-component-only", args->lcc_only, "block free cells outside each tile's largest component");
  cmd->add_flag("--quiet", args->quiet, "no progress bar");
  cmd->callback([args, given] { run_osm(*args, *given); });
}

const bool registered = register_command({"osm", setup, 60});

}  // namespace
}  // namespace mapfw::app
