#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mapfw/core/generators.hpp"
#include "mapfw/eval/suite.hpp"
#include "test_files.hpp"

namespace mapfw::eval {
namespace {

const std::string kShared = MAPFW_SHARED_DIR;

TEST(SuiteFile, ReadsFamiliesWithGeneratorsRangesAndDefaults) {
  const Suite s = parse_suite(R"(
suite: mine
solvers: [greedy]
horizon: 64
families:
  - name: small-random
    maps: {generator: random, count: 3, seed: 5, params: {min_side: 9, max_side: 9, min_density: 0.2, max_density: 0.2}}
    agents: [4, 8]
    seeds: {from: 2, to: 4}
  - name: wh
    maps: {generator: warehouse}
    agents: 16
    horizon: 100
    on_target: finish
)", "t.yaml", "");
  EXPECT_EQ(s.name, "mine");
  ASSERT_EQ(s.solvers, std::vector<std::string>{"greedy"});
  ASSERT_EQ(s.families.size(), 2u);
  const SuiteFamily& r = s.families[0];
  EXPECT_EQ(r.name, "small-random");
  ASSERT_EQ(r.maps.size(), 3u);
  RandomMapParams p;
  p.min_side = p.max_side = 9;
  p.min_density = p.max_density = 0.2;
  EXPECT_EQ(r.maps[1].grid.hash(), generate_random_map(p, 6).grid.hash());
  EXPECT_EQ(r.maps[1].grid.rows(), 9);
  EXPECT_EQ(r.agents, (std::vector<int>{4, 8}));
  EXPECT_EQ(r.seeds, (std::vector<uint64_t>{2, 3, 4}));
  EXPECT_EQ(r.sim.max_steps, 64);
  EXPECT_EQ(r.episodes(), 3u * 2u * 3u);
  const SuiteFamily& w = s.families[1];
  EXPECT_EQ(w.maps.at(0).grid.rows(), 33);
  EXPECT_EQ(w.maps.at(0).grid.cols(), 46);
  EXPECT_TRUE(w.maps.at(0).has_pools);
  EXPECT_EQ(w.agents, std::vector<int>{16});
  EXPECT_EQ(w.seeds, std::vector<uint64_t>{0});
  EXPECT_EQ(w.sim.max_steps, 100);
  EXPECT_EQ(w.sim.on_target, OnTarget::Finish);
}

TEST(SuiteFile, ReadsFilesFoldersCropsNamesAndPicksRelativeToTheSuite) {
  test::TempDir dir;
  const std::string path = dir.write("s.yaml", "families:\n"
      "  - name: city\n"
      "    maps: {folder: " + kShared + "/data/maps/movingai_street, pattern: \"(Berlin|Paris).*\", crop: 64, names: \".*_0[0-3]\"}\n"
      "    agents: [8]\n"
      "  - name: puzzles\n"
      "    maps: [{file: ../p/maps.yaml, pick: 2}, {file: ../p/maps.yaml, names: puzzle-15}]\n"
      "    agents: [2]\n");
  std::filesystem::create_directories(dir.file("p"));
  std::filesystem::copy_file(kShared + "/data/maps/puzzles/maps.yaml", dir.file("p/maps.yaml"));
  std::filesystem::create_directories(dir.file("sub"));
  std::filesystem::rename(path, dir.file("sub/s.yaml"));
  const Suite s = load_suite(dir.file("sub/s.yaml"));
  EXPECT_EQ(s.name, "s");  // the file stem when the file names none
  ASSERT_EQ(s.families.size(), 2u);
  const auto& city = s.families[0].maps;
  ASSERT_EQ(city.size(), 8u);
  EXPECT_EQ(city[0].name, "Berlin_1_256_00");
  EXPECT_EQ(city[7].name, "Paris_1_256_03");
  EXPECT_EQ(city[0].grid.rows(), 64);
  const auto& puzzles = s.families[1].maps;
  ASSERT_EQ(puzzles.size(), 3u);
  EXPECT_EQ(puzzles[0].name, "puzzle-00");
  EXPECT_EQ(puzzles[1].name, "puzzle-08");
  EXPECT_EQ(puzzles[2].name, "puzzle-15");
}

TEST(SuiteFile, ErrorsNameTheFileLineAndField) {
  try {
    parse_suite("families:\n  - name: a\n    maps: {generator: random}\n    agents: [8]\n    sedes: [1]\n", "bad.yaml", "");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "bad.yaml");
    EXPECT_EQ(e.line(), 5);
    EXPECT_NE(std::string(e.what()).find("unknown key 'sedes'"), std::string::npos) << e.what();
  }
  try {
    parse_suite("families:\n  - name: a\n    maps: {generator: rnd}\n    agents: [8]\n", "bad.yaml", "");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("unknown generator 'rnd'"), std::string::npos) << e.what();
  }
  try {
    parse_suite("families:\n  - name: a\n    maps: {generator: random}\n    agents: [8, x]\n", "bad.yaml", "");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(std::string(e.what()).find("agents[1]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_suite("families: [\n", "bad.yaml", ""), InputError);
  EXPECT_THROW(parse_suite("something: else\n", "bad.yaml", ""), InputError);
  EXPECT_THROW(load_suite("no-such-suite-or-file"), InputError);
}

TEST(SuiteFile, MissingInputsFailOrSkipOptionalFamilies) {
  const std::string text = "families:\n"
                           "  - name: city\n"
                           "    optional: OPT\n"
                           "    maps: {folder: \"${maps_dir}\", crop: 64}\n"
                           "    agents: [8]\n"
                           "  - name: p\n"
                           "    maps: {generator: puzzles}\n"
                           "    agents: [2]\n";
  auto with = [&](const std::string& opt) { return std::string(text).replace(text.find("OPT"), 3, opt); };
  try {
    parse_suite(with("false"), "s.yaml", "");
    FAIL() << "expected MissingInput";
  } catch (const MissingInput& e) {
    EXPECT_NE(std::string(e.what()).find("--maps-dir"), std::string::npos) << e.what();
  }
  const Suite skipped = parse_suite(with("true"), "s.yaml", "");
  ASSERT_EQ(skipped.families.size(), 1u);
  EXPECT_EQ(skipped.families[0].name, "p");
  ASSERT_EQ(skipped.notes.size(), 1u);
  SuiteOptions opts;
  opts.vars["maps_dir"] = kShared + "/data/maps/movingai_street";
  const Suite full = parse_suite(with("true"), "s.yaml", "", opts);
  ASSERT_EQ(full.families.size(), 2u);
  EXPECT_EQ(full.families[0].maps.size(), 48u);  // 3 city maps x 16 tiles
}

TEST(BuiltinSuites, EveryFamilyHasTheShapeOfTheSpecTable) {
  SuiteOptions opts;
  opts.vars["maps_dir"] = kShared + "/data/maps/movingai_street";
  struct Expect { const char* name; size_t maps; std::vector<int> agents; size_t seeds; int horizon; };
  const std::vector<Expect> table = {
      {"random", 128, {8, 16, 24, 32, 48, 64, 72, 96}, 1, 128},
      {"mazes", 128, {8, 16, 24, 32, 48, 64, 72}, 1, 128},
      {"warehouse", 1, {32, 64, 96, 128, 160, 192}, 128, 128},
      {"movingai", 48, {128, 192, 256}, 1, 256},
      {"puzzles", 16, {2, 3, 4}, 10, 128},
  };
  for (const auto& e : table) {
    const Suite s = load_suite(e.name, opts);
    ASSERT_EQ(s.families.size(), 1u) << e.name;
    const SuiteFamily& f = s.families[0];
    EXPECT_EQ(f.name, e.name);
    EXPECT_EQ(f.maps.size(), e.maps) << e.name;
    EXPECT_EQ(f.agents, e.agents) << e.name;
    EXPECT_EQ(f.seeds.size(), e.seeds) << e.name;
    EXPECT_EQ(f.sim.max_steps, e.horizon) << e.name;
    const Suite q = load_suite(std::string(e.name) + "-quick", opts);
    EXPECT_LT(q.families.at(0).episodes(), f.episodes()) << e.name;
  }
  const Suite random = load_suite("random");  // named: a temporary's member in a range-for would dangle
  for (const auto& m : random.families[0].maps) {
    EXPECT_GE(m.grid.rows(), 17);
    EXPECT_LE(m.grid.rows(), 21);
  }
}

TEST(BuiltinSuites, CombinedQuickSkipsFamiliesWhoseMapsAreNotGiven) {
  const Suite q = load_suite("quick");
  std::vector<std::string> names;
  for (const auto& f : q.families) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"random", "mazes", "warehouse", "puzzles"}));
  EXPECT_EQ(q.notes.size(), 2u);  // movingai (--maps-dir) and europe (--osm)
  EXPECT_THROW(load_suite("movingai-quick"), MissingInput);
  for (const auto& b : builtin_suites()) EXPECT_FALSE(builtin_suite_text(b.name).empty());
}

TEST(SuiteRun, RecordsCarrySuiteAndFamilyAndCoverTheGrid) {
  const Suite s = parse_suite("suite: tiny\nfamilies:\n"
                              "  - name: p\n    maps: {generator: puzzles, count: 3}\n    agents: [2, 3]\n    seeds: [0, 1]\n",
                              "t.yaml", "");
  EvalConfig base;
  base.solver = "greedy";
  const auto records = run_suite_family(s, s.families[0], base);
  ASSERT_EQ(records.size(), 12u);
  for (const auto& r : records) {
    const auto j = nlohmann::json::parse(suite_record_json(r));
    EXPECT_EQ(j.at("suite"), "tiny");
    EXPECT_EQ(j.at("family"), "p");
    EXPECT_EQ(j.at("solver"), "greedy");
    EXPECT_EQ(j.at("agents").get<int>(), r.episode.agents);
    EXPECT_EQ(j.at("max_steps").get<int>(), 128);
    EXPECT_DOUBLE_EQ(j.at("csr").get<double>(), r.episode.metrics.csr);
  }
}

}  // namespace
}  // namespace mapfw::eval

namespace mapfw::eval {
namespace {

TEST(BuiltinSuites, EuropeMapsComeFromTheOsmExtract) {
  SuiteOptions opts;
  opts.vars["osm"] = std::string(MAPFW_SHARED_DIR) + "/data/osm/helsinki.osm.pbf";
  const Suite s = load_suite("europe-quick", opts);
  const SuiteFamily& f = s.families.at(0);
  EXPECT_EQ(f.name, "europe");
  ASSERT_GE(f.maps.size(), 1u);
  EXPECT_LE(f.maps.size(), 4u);
  for (const auto& m : f.maps) {
    EXPECT_EQ(m.grid.rows(), 60);
    EXPECT_EQ(m.grid.cols(), 60);
    EXPECT_EQ(m.name.rfind("helsinki-tile_", 0), 0u) << m.name;
  }
  EXPECT_EQ(f.agents, (std::vector<int>{64, 96}));
}

}  // namespace
}  // namespace mapfw::eval
