// The Helsinki centre extract (data/osm/helsinki.osm.pbf) at 1 m per cell, the paper preset.
#include <gtest/gtest.h>

#include "mapfw/core/map_io.hpp"
#include "mapfw/osm/map_set.hpp"
#include "mapfw/osm/downsample.hpp"
#include "osm_test_util.hpp"

using namespace mapfw;
using namespace mapfw::osm;

namespace {
const std::string kHelsinki = osm_test::data("helsinki.osm.pbf");

GenerateOptions paper() {
  GenerateOptions o = GenerateOptions::for_preset(Preset::Paper);
  o.name = "Finland-Helsinki";
  return o;
}

// One run shared by the tests below (about a second).
const MapSetSummary& run_once() {
  static const MapSetSummary summary = [] {
    MapSetOptions out;
    out.out_dir = osm_test::fresh_dir("helsinki_a");
    out.downsample = 60;
    return write_map_set(kHelsinki, paper(), out);
  }();
  return summary;
}
}  // namespace

TEST(OsmHelsinki, KnownBuildingsBlockedAndFootwayFree) {
  const FeatureSet set = read_features(kHelsinki, {});
  const TileGenerator g(set, paper());
  // Buildings, at the centroid of their way's nodes: Hopeatalo, Ateneum, Kiasma.
  EXPECT_EQ(osm_test::tile_value(g, 256, 24.9366467, 60.1674049), 0);
  EXPECT_EQ(osm_test::tile_value(g, 256, 24.9442259, 60.1700155), 0);
  EXPECT_EQ(osm_test::tile_value(g, 256, 24.9366756, 60.1720145), 0);
  // Ateneuminkuja (highway=footway, way 8035183) between buildings: free after clean-up,
  // and free even when everything no rule names is blocked.
  EXPECT_EQ(osm_test::tile_value(g, 256, 24.9453729, 60.1697711), 1);
  GenerateOptions walkable_only = paper();
  walkable_only.background = Background::Blocked;
  EXPECT_EQ(osm_test::drawn_value(TileGenerator(set, walkable_only), 24.9453729, 60.1697711), 1);
}

TEST(OsmHelsinki, TilesAreCountedKeptAndConnected) {
  const MapSetSummary& s = run_once();
  // The region is about 1.0 x 1.66 km: 3 x 6 tiles of 256 m side by side.
  EXPECT_EQ(s.tiles.size(), 18u);
  ASSERT_FALSE(s.selected.empty());
  const std::vector<MapSpec> maps = read_maps_yaml(s.maps_yaml);
  ASSERT_EQ(maps.size(), s.selected.size());
  const TileFilter filter;
  for (const MapSpec& m : maps) {
    EXPECT_EQ(m.grid.rows(), 256);
    EXPECT_EQ(m.grid.cols(), 256);
    const TileStats st = measure_tile(m.grid);
    EXPECT_GE(st.lcc_share, filter.min_lcc) << m.name;
    EXPECT_GE(st.free_ratio, filter.min_free) << m.name;
    EXPECT_LE(st.free_ratio, filter.max_free) << m.name;
    EXPECT_EQ(m.name.rfind("Finland-Helsinki-tile_", 0), 0u) << m.name;
    // The .map next to it holds the same grid.
    EXPECT_EQ(read_movingai_map(std::filesystem::path(s.maps_yaml).parent_path().string() + "/maps/" + m.name + ".map")
                  .free_mask(),
              m.grid.free_mask());
  }
  // Rejected tiles say why.
  for (const TileRecord& t : s.tiles)
    if (!t.kept()) {
      EXPECT_FALSE(t.reject.empty());
    }
}

TEST(OsmHelsinki, OutputsCarryAttributionAndProvenance) {
  const MapSetSummary& s = run_once();
  const std::string yaml = osm_test::slurp(s.maps_yaml);
  EXPECT_EQ(yaml.rfind("# © OpenStreetMap contributors, ODbL 1.0", 0), 0u);
  const std::string provenance = osm_test::slurp(s.provenance_json);
  EXPECT_NE(provenance.find("\"attribution\": \"© OpenStreetMap contributors, ODbL 1.0\""), std::string::npos);
  EXPECT_NE(provenance.find(s.input.sha256_hex), std::string::npos);
  EXPECT_EQ(s.input.sha256_hex.size(), 64u);
  EXPECT_NE(provenance.find("\"resolution_m\": 1.0"), std::string::npos);
  EXPECT_NE(osm_test::slurp(s.preview_png).find("OpenStreetMap contributors"), std::string::npos);
  EXPECT_EQ(osm_test::slurp(s.preview_png).substr(1, 3), "PNG");
}

TEST(OsmHelsinki, SameInputSameBytes) {
  const MapSetSummary& a = run_once();
  MapSetOptions out;
  out.out_dir = osm_test::fresh_dir("helsinki_b");
  out.downsample = 60;
  const MapSetSummary b = write_map_set(kHelsinki, paper(), out);
  EXPECT_EQ(osm_test::slurp(a.maps_yaml), osm_test::slurp(b.maps_yaml));
  EXPECT_EQ(osm_test::slurp(a.provenance_json), osm_test::slurp(b.provenance_json));
  EXPECT_EQ(osm_test::slurp(a.preview_png), osm_test::slurp(b.preview_png));
  EXPECT_EQ(osm_test::slurp(a.downsampled_yaml), osm_test::slurp(b.downsampled_yaml));
}

TEST(OsmHelsinki, EuropeanSuiteMapsAre60x60AndConnected) {
  const MapSetSummary& s = run_once();
  const std::vector<MapSpec> small = european_suite_maps(kHelsinki, paper());
  ASSERT_EQ(small.size(), s.selected.size());
  const std::vector<MapSpec> written = read_maps_yaml(s.downsampled_yaml);
  ASSERT_EQ(written.size(), small.size());
  const std::vector<MapSpec> big = read_maps_yaml(s.maps_yaml);
  // The suites layer writes them with the attribution; the file must read back the same.
  const std::string suite_yaml = osm_test::fresh_dir("suite") + "/maps.yaml";
  write_attributed_maps_yaml(small, suite_yaml);
  EXPECT_EQ(osm_test::slurp(suite_yaml), osm_test::slurp(s.downsampled_yaml));
  for (size_t i = 0; i < small.size(); ++i) {
    EXPECT_EQ(small[i].name, s.selected[i]);
    EXPECT_EQ(small[i].grid.rows(), 60);
    EXPECT_EQ(small[i].grid.cols(), 60);
    EXPECT_EQ(component_sizes(small[i].grid).size(), 1u) << small[i].name;
    EXPECT_EQ(small[i].grid.free_mask(), written[i].grid.free_mask());
    // Downsampling keeps roughly the share of free space of the largest component.
    const TileStats big_stats = measure_tile(big[i].grid);
    const double big_lcc = big_stats.lcc_share * big_stats.free_ratio;
    EXPECT_NEAR(measure_tile(small[i].grid).free_ratio, big_lcc, 0.12) << small[i].name;
  }
}

TEST(OsmHelsinki, MaxTilesPicksTheBestSpreadOut) {
  const MapSetSummary& s = run_once();
  const std::vector<size_t> two = select_tiles(s.tiles, 2, 256, 256);
  ASSERT_EQ(two.size(), std::min<size_t>(2, s.selected.size()));
  double best = -1;
  for (const auto& t : s.tiles)
    if (t.kept()) best = std::max(best, t.stats.score);
  EXPECT_TRUE(s.tiles[two[0]].stats.score == best || s.tiles[two[1]].stats.score == best);
}

TEST(OsmHelsinki, LargestComponentOnlyLeavesOnePieceAndMaxTilesCapsTheOutput) {
  GenerateOptions o = paper();
  o.largest_component_only = true;
  o.cleanup.smooth_passes = 1;
  MapSetOptions out;
  out.out_dir = osm_test::fresh_dir("helsinki_lcc");
  out.max_tiles = 3;
  const MapSetSummary s = write_map_set(kHelsinki, o, out);
  const std::vector<MapSpec> maps = read_maps_yaml(s.maps_yaml);
  ASSERT_EQ(maps.size(), 3u);
  for (const MapSpec& m : maps) EXPECT_EQ(component_sizes(m.grid).size(), 1u) << m.name;
  // Only the written tiles stay in maps/.
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(out.out_dir + "/maps")) files += entry.path().extension() == ".map";
  EXPECT_EQ(files, 3u);
}
