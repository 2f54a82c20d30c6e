// `mapfw osm` as a user runs it: a real process on real files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <sys/wait.h>

#include "osm_test_util.hpp"

namespace {
struct CliRun {
  int code;
  std::string output;
};
CliRun run_mapfw(const std::string& args) {
  const std::string log = osm_test::fresh_dir("cli_log") + "/out.txt";
  const std::string cmd = std::string(MAPFW_BINARY_DIR) + "/app/mapfw " + args + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, osm_test::slurp(log)};
}
}  // namespace

TEST(OsmCli, WritesADatasetAndASummary) {
  const std::string out = osm_test::fresh_dir("cli_run");
  const CliRun r = run_mapfw("osm --input " + osm_test::data("helsinki.osm.pbf") +
                      " --preset paper --resolution-m 1 --tile 256 --downsample 60 --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("tiles 18, kept"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("© OpenStreetMap contributors, ODbL 1.0"), std::string::npos);
  for (const char* f : {"maps.yaml", "maps_60x60.yaml", "provenance.json", "preview.png", "ATTRIBUTION.txt"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
}

TEST(OsmCli, BadInputExitsNonZeroWithAClearMessage) {
  const std::string out = osm_test::fresh_dir("cli_bad");
  CliRun r = run_mapfw("osm --input /nonexistent.osm.pbf --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("/nonexistent.osm.pbf: no such OSM file"), std::string::npos) << r.output;
  r = run_mapfw("osm --input " + osm_test::data("helsinki.osm.pbf") + " --bbox 0,0,1,1 --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--bbox"), std::string::npos) << r.output;
  r = run_mapfw("osm --input " + osm_test::data("helsinki.osm.pbf") + " --preset roads --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("smaller than one 256-cell tile"), std::string::npos) << r.output;
  r = run_mapfw("osm --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("--resolution-m"), std::string::npos);
}
