// The two small XML extracts (data/osm/*.osm): the .osm reader path, tags to cells, .osm.bz2.
#include <gtest/gtest.h>

#include <bzlib.h>

#include "mapfw/osm/features.hpp"
#include "mapfw/osm/generator.hpp"
#include "osm_test_util.hpp"

using namespace mapfw::osm;

namespace {
GenerateOptions small_tiles(Background background) {
  GenerateOptions o = GenerateOptions::for_preset(Preset::Paper);
  o.tile = 32;
  o.stride = 32;
  o.background = background;
  return o;
}
}  // namespace

TEST(OsmSmallFiles, SouthTyrolChurchIsBlockedAndDrivewayFree) {
  const FeatureSet set = read_features(osm_test::data("south-tyrol-tiny.osm"), {});
  EXPECT_GT(set.features.size(), 5u);
  EXPECT_GT(set.per_layer[static_cast<int>(Layer::BlockedArea)], 0u);
  // The file has no <bounds>: the region comes from the nodes.
  EXPECT_NEAR(set.data_bounds.west, 11.2568, 0.002);
  const TileGenerator g(set, small_tiles(Background::Blocked));
  EXPECT_EQ(osm_test::drawn_value(g, 11.2574107, 46.4551941), 0);  // Pfarrkirche Sankt Michael
  EXPECT_EQ(osm_test::drawn_value(g, 11.2573156, 46.4554785), 1);  // highway=service driveway
}

TEST(OsmSmallFiles, SmallTownBuildingBlockedStreetFree) {
  const FeatureSet set = read_features(osm_test::data("small-town.osm"), {});
  // Header <bounds minlat="48.135" minlon="10.068" maxlat="48.137" maxlon="10.071"/>; its nodes lie
  // inside, and the region is theirs (the data's), not the header's 223 x 222 m.
  EXPECT_NEAR(set.data_bounds.west, 10.0682089, 1e-7);
  EXPECT_NEAR(set.data_bounds.north, 48.1363985, 1e-7);
  // About 207 x 154 m on the ground.
  EXPECT_NEAR(set.region_m.width(), 207, 3);
  EXPECT_NEAR(set.region_m.height(), 154, 3);
  for (Background background : {Background::Free, Background::Blocked}) {
    const TileGenerator g(set, small_tiles(background));
    EXPECT_EQ(osm_test::drawn_value(g, 10.0701382, 48.1360021), 0);  // building, way 275490755
    EXPECT_EQ(osm_test::drawn_value(g, 10.0697331, 48.1357638), 1);  // Haydnstraße, residential
    EXPECT_EQ(osm_test::tile_value(g, 32, 10.0701382, 48.1360021), 0);
  }
}

TEST(OsmSmallFiles, RoadsPresetIgnoresBuildings) {
  ReadOptions read;
  read.preset = Preset::Roads;
  const FeatureSet set = read_features(osm_test::data("small-town.osm"), read);
  EXPECT_EQ(set.per_layer[static_cast<int>(Layer::BlockedArea)], 0u);
  GenerateOptions o = GenerateOptions::for_preset(Preset::Roads);
  o.resolution_m = 2;
  o.tile = 32;
  o.stride = 16;
  const TileGenerator g(set, o);
  EXPECT_EQ(osm_test::drawn_value(g, 10.0697331, 48.1357638), 1);  // the street
  EXPECT_EQ(osm_test::drawn_value(g, 10.0701382, 48.1360021), 0);  // the building: background, blocked
}

TEST(OsmSmallFiles, Bzip2CompressedXmlReadsTheSame) {
  const std::string xml = osm_test::slurp(osm_test::data("small-town.osm"));
  std::vector<char> packed(xml.size() + xml.size() / 100 + 600);
  unsigned int packed_size = static_cast<unsigned int>(packed.size());
  ASSERT_EQ(BZ2_bzBuffToBuffCompress(packed.data(), &packed_size, const_cast<char*>(xml.data()),
                                     static_cast<unsigned int>(xml.size()), 9, 0, 0),
            BZ_OK);
  const std::string path = osm_test::fresh_dir("bz2") + "/small-town.osm.bz2";
  std::ofstream(path, std::ios::binary).write(packed.data(), packed_size);
  const FeatureSet plain = read_features(osm_test::data("small-town.osm"), {});
  const FeatureSet bz2 = read_features(path, {});
  ASSERT_EQ(bz2.features.size(), plain.features.size());
  EXPECT_EQ(bz2.nodes, plain.nodes);
  for (size_t i = 0; i < plain.features.size(); ++i) EXPECT_EQ(bz2.features[i].points.size(), plain.features[i].points.size());
}
