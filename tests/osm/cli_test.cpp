// `mapfw osm` as a user runs it: a real process on real files.
#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "osm_test_util.hpp"

namespace {
using mapfw::test::CommandResult;
using mapfw::test::run_mapfw;
}  // namespace

TEST(OsmCli, WritesAMapSetAndASummary) {
  const std::string out = osm_test::fresh_dir("cli_run");
  const CommandResult r = run_mapfw("osm --input " + osm_test::data("helsinki.osm.pbf") +
                      " --preset paper --resolution-m 1 --tile 256 --downsample 60 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("tiles 18, kept"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("© OpenStreetMap contributors, ODbL 1.0"), std::string::npos);
  for (const char* f : {"maps.yaml", "maps_60x60.yaml", "provenance.json", "preview.png", "ATTRIBUTION.txt"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
}

TEST(OsmCli, BadInputExitsNonZeroWithAClearMessage) {
  const std::string out = osm_test::fresh_dir("cli_bad");
  CommandResult r = run_mapfw("osm --input /nonexistent.osm.pbf --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("/nonexistent.osm.pbf: no such OSM file"), std::string::npos) << r.out;
  r = run_mapfw("osm --input " + osm_test::data("helsinki.osm.pbf") + " --bbox 0,0,1,1 --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--bbox"), std::string::npos) << r.out;
  r = run_mapfw("osm --input " + osm_test::data("helsinki.osm.pbf") + " --preset roads --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("smaller than one 256-cell tile"), std::string::npos) << r.out;
  r = run_mapfw("osm --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--resolution-m"), std::string::npos);
}
