#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/scen_io.hpp"

namespace mapfw {
namespace {

namespace fs = std::filesystem;

void expect_error_at(const std::function<void()>& f, int line, const std::string& needle) {
  try {
    f();
    FAIL() << "expected an InputError containing '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("input.txt"), std::string::npos) << "error must name the file: " << e.what();
  }
}

TEST(MovingAi, ReadsAllCharactersAndRoundTrips) {
  std::istringstream in("type octile\nheight 2\nwidth 4\nmap\n.GS@\nOTW.\n");
  const Grid g = parse_movingai_map(in, "input.txt");
  EXPECT_EQ(g.rows(), 2);
  EXPECT_EQ(g.cols(), 4);
  EXPECT_EQ(g.free_count(), 4);
  EXPECT_TRUE(g.is_free(0, 2));
  EXPECT_FALSE(g.is_free(1, 2));
  std::ostringstream out;
  write_movingai_map(g, out);
  std::istringstream again(out.str());
  const Grid h = parse_movingai_map(again, "input.txt");
  EXPECT_EQ(h.hash(), g.hash());
}

TEST(MovingAi, MalformedInputsNameFileAndLine) {
  auto parse = [](const std::string& text) {
    return [text] {
      std::istringstream in(text);
      parse_movingai_map(in, "input.txt");
    };
  };
  expect_error_at(parse("type octile\nheight 2\n"), 3, "truncated header");
  expect_error_at(parse("type octile\nheight x\nwidth 2\nmap\n"), 2, "height");
  expect_error_at(parse("type octile\nheight 2\nwidth 3\nmap\n...\n..\n"), 6, "width 3");
  expect_error_at(parse("type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n"), 6, "unknown map character 'x'");
  expect_error_at(parse("type octile\nheight 3\nwidth 3\nmap\n...\n"), 6, "truncated map");
}

TEST(Pogema, AsciiAndYamlRoundTrip) {
  const std::string yaml = "\"first\": |-\n  ..#\n  @$!\n# a comment\nsecond: |-\n  a.A\n";
  std::istringstream in(yaml);
  const auto maps = parse_maps_yaml(in, "input.txt");
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_EQ(maps[0].name, "first");
  EXPECT_TRUE(maps[0].has_pools);
  EXPECT_EQ(maps[1].fixed_starts.size(), 1u);
  std::ostringstream out;
  write_maps_yaml(maps, out);
  std::istringstream again(out.str());
  const auto back = parse_maps_yaml(again, "input.txt");
  ASSERT_EQ(back.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].name, maps[i].name);
    EXPECT_EQ(back[i].grid.hash(), maps[i].grid.hash());
    EXPECT_EQ(back[i].start_pool, maps[i].start_pool);
    EXPECT_EQ(back[i].target_pool, maps[i].target_pool);
    EXPECT_EQ(back[i].fixed_starts, maps[i].fixed_starts);
  }
}

TEST(Pogema, MalformedYamlNamesFileAndLine) {
  auto parse = [](const std::string& text) {
    return [text] {
      std::istringstream in(text);
      parse_maps_yaml(in, "input.txt");
    };
  };
  expect_error_at(parse("m: |-\n  ...\n  ..\n"), 3, "row has 2 cells");
  expect_error_at(parse("m: |-\n  ..?\n"), 2, "unknown character '?'");
  expect_error_at(parse("m: some scalar\n"), 1, "literal block");
  expect_error_at(parse("m: |-\n  a.@\n"), 2, "mixes agent letters");
}

TEST(Scen, RoundTripAndErrors) {
  const MapSpec map = generate_random_map({}, 3);
  const Instance inst = sample_instance(map.grid, 10, 3);
  std::ostringstream out;
  write_scen(instance_to_scen(map.grid, inst, "r.map"), out);
  std::istringstream in(out.str());
  const auto scen = parse_scen(in, "input.txt");
  const Instance back = instance_from_scen(map.grid, scen, 10, "input.txt");
  EXPECT_EQ(back.starts, inst.starts);
  EXPECT_EQ(back.goals, inst.goals);
  auto parse = [](const std::string& text) {
    return [text] {
      std::istringstream s(text);
      parse_scen(s, "input.txt");
    };
  };
  expect_error_at(parse("version 1\n0\tm.map\t3\t3\t0\t0\t1\n"), 2, "expected 9 fields");
  expect_error_at(parse("version 1\n0\tm.map\t3\t3\tx\t0\t1\t1\t2\n"), 2, "start x");
  expect_error_at(parse("nonsense\n"), 1, "version");
}

TEST(SharedData, EveryPublicMapLoads) {
  const fs::path root = fs::path(MAPFW_SHARED_DIR) / "data" / "maps";
  if (!fs::exists(root)) GTEST_SKIP() << "no ../shared/data/maps here: " << root;
  int files = 0, maps = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const auto ext = entry.path().extension();
    if (ext != ".map" && ext != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const auto loaded = load_maps(entry.path().string());
    ++files;
    maps += static_cast<int>(loaded.size());
    for (const auto& m : loaded) EXPECT_GT(m.grid.free_count(), 0) << m.name;
  }
  EXPECT_GT(files, 10);
  EXPECT_GT(maps, 250);
  const auto warehouse = read_maps_yaml((root / "warehouse" / "maps.yaml").string());
  ASSERT_EQ(warehouse.size(), 1u);
  EXPECT_EQ(warehouse[0].grid.rows(), 33);
  EXPECT_EQ(warehouse[0].grid.cols(), 46);
  EXPECT_EQ(warehouse[0].start_pool.size(), 192u);
  EXPECT_EQ(warehouse[0].target_pool.size(), 480u);
  const auto scen_path = root / "movingai" / "random-32-32-10-random-1.scen";
  const Grid g = read_movingai_map((root / "movingai" / "random-32-32-10.map").string());
  const auto scen = read_scen(scen_path.string());
  EXPECT_NO_THROW(instance_from_scen(g, scen, 100, scen_path.string()));
}

}  // namespace
}  // namespace mapfw
