#include <gtest/gtest.h>

#include <map>
#include <string>

#include "mapfw/core/errors.hpp"
#include "mapfw/osm/tag_rules.hpp"

using namespace mapfw::osm;

namespace {
class Tags final : public TagView {
 public:
  Tags(std::initializer_list<std::pair<const std::string, std::string>> kv) : map_(kv) {}
  const char* get(const char* key) const override {
    auto it = map_.find(key);
    return it == map_.end() ? nullptr : it->second.c_str();
  }

 private:
  std::map<std::string, std::string> map_;
};
}  // namespace

TEST(OsmTagRules, PaperPresetAreas) {
  EXPECT_EQ(classify_area(Tags{{"building", "yes"}}, Preset::Paper), Layer::BlockedArea);
  EXPECT_EQ(classify_area(Tags{{"building", "roof"}}, Preset::Paper), std::nullopt);
  EXPECT_EQ(classify_area(Tags{{"natural", "water"}}, Preset::Paper), Layer::BlockedArea);
  EXPECT_EQ(classify_area(Tags{{"natural", "wood"}}, Preset::Paper), Layer::BlockedArea);
  EXPECT_EQ(classify_area(Tags{{"landuse", "industrial"}}, Preset::Paper), Layer::BlockedArea);
  EXPECT_EQ(classify_area(Tags{{"landuse", "residential"}}, Preset::Paper), std::nullopt);
  EXPECT_EQ(classify_area(Tags{{"highway", "pedestrian"}, {"area", "yes"}}, Preset::Paper), Layer::WalkableArea);
  // A closed pedestrian way without area=yes is a loop of street, not a square.
  EXPECT_EQ(classify_area(Tags{{"highway", "pedestrian"}}, Preset::Paper), std::nullopt);
  EXPECT_EQ(classify_area(Tags{{"place", "square"}}, Preset::Paper), Layer::WalkableArea);
  EXPECT_EQ(classify_area(Tags{{"leisure", "park"}}, Preset::Paper), Layer::WalkableArea);
}

TEST(OsmTagRules, PaperPresetWays) {
  auto footway = classify_way(Tags{{"highway", "footway"}}, Preset::Paper);
  ASSERT_TRUE(footway);
  EXPECT_EQ(footway->layer, Layer::WalkableLine);
  EXPECT_DOUBLE_EQ(footway->width_m, 2.5);
  EXPECT_EQ(classify_way(Tags{{"highway", "footway"}, {"tunnel", "yes"}}, Preset::Paper), std::nullopt);
  EXPECT_TRUE(classify_way(Tags{{"highway", "footway"}, {"tunnel", "building_passage"}}, Preset::Paper));
  EXPECT_EQ(classify_way(Tags{{"highway", "motorway"}}, Preset::Paper), std::nullopt);
  EXPECT_EQ(classify_way(Tags{{"highway", "proposed"}}, Preset::Paper), std::nullopt);
  auto wall = classify_way(Tags{{"barrier", "wall"}}, Preset::Paper);
  ASSERT_TRUE(wall);
  EXPECT_EQ(wall->layer, Layer::BlockedLine);
  auto rail = classify_way(Tags{{"railway", "rail"}}, Preset::Paper);
  ASSERT_TRUE(rail);
  EXPECT_EQ(rail->layer, Layer::BlockedLine);
  EXPECT_EQ(classify_way(Tags{{"railway", "rail"}, {"bridge", "yes"}}, Preset::Paper), std::nullopt);
  EXPECT_EQ(classify_way(Tags{{"railway", "tram"}}, Preset::Paper), std::nullopt);
  EXPECT_EQ(classify_way(Tags{{"waterway", "river"}}, Preset::Paper)->layer, Layer::BlockedLine);
}

TEST(OsmTagRules, RoadsPresetDrawsOnlyHighways) {
  EXPECT_EQ(classify_area(Tags{{"building", "yes"}}, Preset::Roads), std::nullopt);
  EXPECT_EQ(classify_way(Tags{{"barrier", "wall"}}, Preset::Roads), std::nullopt);
  EXPECT_EQ(classify_way(Tags{{"highway", "footway"}, {"area", "yes"}}, Preset::Roads), std::nullopt);
  EXPECT_EQ(classify_way(Tags{{"highway", "raceway"}}, Preset::Roads), std::nullopt);
  EXPECT_DOUBLE_EQ(classify_way(Tags{{"highway", "motorway"}}, Preset::Roads)->width_m, 12.0);
  EXPECT_DOUBLE_EQ(classify_way(Tags{{"highway", "primary_link"}}, Preset::Roads)->width_m, 9.0);
  EXPECT_DOUBLE_EQ(classify_way(Tags{{"highway", "residential"}}, Preset::Roads, 2.0)->width_m, 12.0);
}

TEST(OsmTagRules, Widths) {
  EXPECT_DOUBLE_EQ(*parse_width_m("3.5"), 3.5);
  EXPECT_DOUBLE_EQ(*parse_width_m("4 m"), 4.0);
  EXPECT_NEAR(*parse_width_m("10 ft"), 3.048, 1e-9);
  EXPECT_NEAR(*parse_width_m("10'"), 3.048, 1e-9);
  EXPECT_EQ(parse_width_m("wide"), std::nullopt);
  EXPECT_EQ(parse_width_m("0.1"), std::nullopt);  // outside 0.5..60 m
  EXPECT_EQ(parse_width_m("200"), std::nullopt);
  EXPECT_DOUBLE_EQ(highway_width_m(Tags{{"highway", "residential"}, {"width", "4"}}), 4.0);
  EXPECT_DOUBLE_EQ(highway_width_m(Tags{{"highway", "residential"}, {"lanes", "4"}}), 12.8);
  EXPECT_DOUBLE_EQ(highway_width_m(Tags{{"highway", "unknown_class"}}), 3.0);
}

TEST(OsmTagRules, PresetNames) {
  EXPECT_EQ(parse_preset("paper"), Preset::Paper);
  EXPECT_EQ(parse_preset("roads"), Preset::Roads);
  EXPECT_THROW(parse_preset("city"), mapfw::InputError);
}
