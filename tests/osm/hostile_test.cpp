// Hostile OSM files (issue 30), real small XML files read as `mapfw osm` reads them: the
// region comes from the data (or --bbox), never from a <bounds> header alone, and a region
// too large to plan is refused with its size and the limit before anything is sized from it
// (the allocation cap turns a plan of millions of buckets into a failure).
#include <gtest/gtest.h>

#include <fstream>

#include "allocation_cap.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/osm/features.hpp"
#include "mapfw/osm/generator.hpp"
#include "osm_test_util.hpp"
#include "input_error_of.hpp"

using namespace mapfw;
using namespace mapfw::osm;

namespace {

std::string write_osm(const std::string& name, const std::string& body) {
  const std::string path = osm_test::fresh_dir("hostile-" + name) + "/" + name + ".osm";
  std::ofstream(path, std::ios::binary) << "<?xml version='1.0' encoding='UTF-8'?>\n<osm version=\"0.6\" generator=\"test\">\n"
                                        << body << "</osm>\n";
  return path;
}

// A building of about 290 x 330 m at 50 N, 10 E.
const char* kBuilding =
    " <node id=\"1\" version=\"1\" lat=\"50.0000\" lon=\"10.0000\"/>\n"
    " <node id=\"2\" version=\"1\" lat=\"50.0030\" lon=\"10.0000\"/>\n"
    " <node id=\"3\" version=\"1\" lat=\"50.0030\" lon=\"10.0040\"/>\n"
    " <node id=\"4\" version=\"1\" lat=\"50.0000\" lon=\"10.0040\"/>\n"
    " <way id=\"10\" version=\"1\"><nd ref=\"1\"/><nd ref=\"2\"/><nd ref=\"3\"/><nd ref=\"4\"/><nd ref=\"1\"/>"
    "<tag k=\"building\" v=\"yes\"/></way>\n";

TEST(HostileOsm, ATenDegreeBoundsHeaderDoesNotMakeTheRegion) {
  // 10 degrees of <bounds> around one building: the region was the header's, 18.8 million
  // tiles at 1 m per cell, and the feature index alone asked for hundreds of MB.
  const std::string path =
      write_osm("bounds", std::string(" <bounds minlat=\"45\" minlon=\"5\" maxlat=\"55\" maxlon=\"15\"/>\n") + kBuilding);
  test::AllocationCap cap(64u << 20);
  const FeatureSet set = read_features(path, {});
  EXPECT_NEAR(set.data_bounds.west, 10.0, 1e-9);
  EXPECT_NEAR(set.data_bounds.north, 50.003, 1e-9);
  const TileGenerator g(set, GenerateOptions::for_preset(Preset::Paper));
  EXPECT_EQ(g.tile_count(), 1);
}

TEST(HostileOsm, DataSpanningTenDegreesIsRefusedWithItsSizeAndTheLimit) {
  // Two nodes 10 degrees apart, joined by a footway: the data itself is that large.
  const std::string path = write_osm("wide", std::string(kBuilding) +
                                                 " <node id=\"5\" version=\"1\" lat=\"45\" lon=\"5\"/>\n"
                                                 " <node id=\"6\" version=\"1\" lat=\"55\" lon=\"15\"/>\n"
                                                 " <way id=\"11\" version=\"1\"><nd ref=\"5\"/><nd ref=\"6\"/>"
                                                 "<tag k=\"highway\" v=\"footway\"/></way>\n");
  test::AllocationCap cap(64u << 20);
  const FeatureSet set = read_features(path, {});
  const std::string e = test::input_error_of([&] { TileGenerator g(set, GenerateOptions::for_preset(Preset::Paper)); });
  EXPECT_EQ(e.rfind("--resolution-m: ", 0), 0u) << e;
  EXPECT_NE(e.find("tiles of 256 cells, more than the limit of 1000000"), std::string::npos) << e;
  // At a resolution fine enough, the grid's side itself is over its bound (and over int).
  GenerateOptions fine = GenerateOptions::for_preset(Preset::Paper);
  fine.resolution_m = 0.01;
  const std::string side = test::input_error_of([&] { TileGenerator g(set, fine); });
  EXPECT_NE(side.find("more than the 16777216 cells a side may have"), std::string::npos) << side;
  // An explicit --bbox maps a part of it.
  ReadOptions read;
  read.bbox = parse_geobox("10.0,50.0,10.004,50.003", "--bbox");
  const TileGenerator part(read_features(path, read), GenerateOptions::for_preset(Preset::Paper));
  EXPECT_EQ(part.tile_count(), 1);
}

TEST(HostileOsm, NodesOnOnePointAreRefused) {
  const std::string path = write_osm("point",
                                     " <bounds minlat=\"45\" minlon=\"5\" maxlat=\"55\" maxlon=\"15\"/>\n"
                                     " <node id=\"1\" version=\"1\" lat=\"50\" lon=\"10\"/>\n"
                                     " <way id=\"10\" version=\"1\"><nd ref=\"1\"/><nd ref=\"1\"/>"
                                     "<tag k=\"highway\" v=\"footway\"/></way>\n");
  EXPECT_NE(test::input_error_of([&] { read_features(path, {}); }).find("the nodes span no area"), std::string::npos);
}

}  // namespace
