// Bad input gets an InputError that names the file or the option.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "mapfw/core/errors.hpp"
#include "mapfw/osm/map_set.hpp"
#include "osm_test_util.hpp"

using namespace mapfw;
using namespace mapfw::osm;

namespace {
// Runs `f`, expects an InputError, returns its message.
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}
std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = osm_test::fresh_dir("errors") + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}
}  // namespace

TEST(OsmErrors, MissingEmptyAndUnreadableFiles) {
  EXPECT_NE(input_error([] { read_features("/nonexistent/x.osm.pbf", {}); }).find("/nonexistent/x.osm.pbf"),
            std::string::npos);
  const std::string empty = write_file("empty.osm", "");
  EXPECT_NE(input_error([&] { read_features(empty, {}); }).find("empty"), std::string::npos);
  const std::string garbage = write_file("garbage.osm.pbf", "this is not a protocol buffer at all");
  EXPECT_NE(input_error([&] { read_features(garbage, {}); }).find("cannot read OSM data"), std::string::npos);
  const std::string no_data = write_file("nodata.osm", "<?xml version='1.0'?>\n<osm version=\"0.6\"></osm>\n");
  EXPECT_NE(input_error([&] { read_features(no_data, {}); }).find("holds no OSM data"), std::string::npos);
}

TEST(OsmErrors, BoundingBoxOutsideTheData) {
  ReadOptions read;
  read.bbox = parse_geobox("13.3,52.4,13.5,52.6", "--bbox");  // Berlin, not Helsinki
  const std::string message = input_error([&] { read_features(osm_test::data("helsinki.osm.pbf"), read); });
  EXPECT_EQ(message.rfind("--bbox", 0), 0u) << message;
  EXPECT_NE(message.find("outside"), std::string::npos);
}

TEST(OsmErrors, BadBoundingBoxText) {
  EXPECT_NE(input_error([] { parse_geobox("1,2,3", "--bbox"); }).find("4 numbers"), std::string::npos);
  EXPECT_NE(input_error([] { parse_geobox("1,2,x,4", "--bbox"); }).find("'x'"), std::string::npos);
  EXPECT_NE(input_error([] { parse_geobox("3,2,1,4", "--bbox"); }).find("W < E"), std::string::npos);
  // A trailing or doubled comma is an error, not a dropped item (getline used to accept "1,2,3,4,").
  EXPECT_NE(input_error([] { parse_geobox("1,2,3,4,", "--bbox"); }).find("empty item"), std::string::npos);
  EXPECT_NE(input_error([] { parse_geobox("1,,2,3,4", "--bbox"); }).find("empty item"), std::string::npos);
}

TEST(OsmErrors, ResolutionThatYieldsNoTile) {
  const FeatureSet set = read_features(osm_test::data("helsinki.osm.pbf"), {});
  GenerateOptions o = GenerateOptions::for_preset(Preset::Roads);  // 12 m x 256 = 3 km tiles; the data is 1 x 1.7 km
  const std::string message = input_error([&] { TileGenerator g(set, o); });
  EXPECT_EQ(message.rfind("--resolution-m", 0), 0u) << message;
  EXPECT_NE(message.find("smaller than one 256-cell tile"), std::string::npos);
  o.resolution_m = -1;
  EXPECT_NE(input_error([&] { TileGenerator g(set, o); }).find("positive"), std::string::npos);
}

TEST(OsmErrors, BboxCropsTheRegion) {
  ReadOptions read;
  read.bbox = parse_geobox("24.936,60.165,24.946,60.172", "--bbox");
  const FeatureSet set = read_features(osm_test::data("helsinki.osm.pbf"), read);
  EXPECT_DOUBLE_EQ(set.region.west, 24.936);
  EXPECT_DOUBLE_EQ(set.region.north, 60.172);
  EXPECT_NEAR(set.region_m.width(), 0.010 * 111320 * std::cos(60.1685 * 3.14159265 / 180), 5);
  EXPECT_NEAR(set.region_m.height(), 0.007 * 111195, 5);
  const FeatureSet all = read_features(osm_test::data("helsinki.osm.pbf"), {});
  EXPECT_LT(set.features.size(), all.features.size());
}

TEST(OsmErrors, DownsampleLargerThanATile) {
  MapSetOptions out;
  out.out_dir = osm_test::fresh_dir("errors_downsample");
  out.downsample = 300;
  const std::string message = input_error(
      [&] { write_map_set(osm_test::data("helsinki.osm.pbf"), GenerateOptions::for_preset(Preset::Paper), out); });
  EXPECT_EQ(message.rfind("--downsample", 0), 0u) << message;
}
