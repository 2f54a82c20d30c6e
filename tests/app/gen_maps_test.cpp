// `mapfw gen-maps --movingai-warehouse C,R,L,H,W` and `--warehouse-layout R,B,L,F` as a user runs them:
// the MovingAI file is the shipped map byte for byte, the benchmark's own numbers give the benchmark's
// warehouse, other numbers give other sizes; bad numbers and mixed options are refused naming the option.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "cli_runner.hpp"

namespace mapfw::test {
namespace {

TEST(GenMaps, MovingAIWarehouseWritesTheShippedMapByteForByte) {
  TempDir dir;
  const auto r = run_mapfw("gen-maps --movingai-warehouse 10,20,10,2,1 --out " + dir.path());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("warehouse-10-20-10-2-1.map (63 x 161"), std::string::npos) << r.out;
  const std::string written = read_file_bytes(dir.file("warehouse-10-20-10-2-1.map"));
  const std::string shipped =
      read_file_bytes(std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai/warehouse-10-20-10-2-1.map");
  ASSERT_FALSE(shipped.empty());
  EXPECT_TRUE(written == shipped) << written.size() << " vs " << shipped.size() << " bytes";
}

TEST(GenMaps, BadMovingAIWarehouseOptionsNameTheOption) {
  TempDir dir;
  for (const std::string numbers : {"10,20,10,2", "10,20,10,2,1,1", "10,20,x,2,1", "10,0,10,2,1"}) {
    const auto r = run_mapfw("gen-maps --movingai-warehouse " + numbers + " --out " + dir.path());
    EXPECT_EQ(r.code, 2) << numbers << ": " << r.out;
    EXPECT_NE(r.out.find("--movingai-warehouse"), std::string::npos) << r.out;
  }
  const auto both = run_mapfw("gen-maps --family random --movingai-warehouse 10,20,10,2,1 --out " + dir.path());
  EXPECT_NE(both.code, 0) << both.out;
  EXPECT_NE(both.out.find("excludes"), std::string::npos) << both.out;
  const auto neither = run_mapfw("gen-maps --out " + dir.path());
  EXPECT_EQ(neither.code, 2) << neither.out;
  EXPECT_NE(neither.out.find("--family NAME or --movingai-warehouse C,R,L,H,W or --warehouse-layout"), std::string::npos) << neither.out;
}

// The map lines of every map in a maps.yaml, names left out (the two writers name the map differently).
std::string grid_lines(const std::string& yaml) {
  std::string lines, line;
  for (char c : yaml) {
    if (c != '\n') {
      line += c;
      continue;
    }
    if (line.rfind("  ", 0) == 0) lines += line + "\n";
    line.clear();
  }
  return lines;
}

TEST(GenMaps, WarehouseLayoutWithTheBenchmarkNumbersIsTheBenchmarkWarehouse) {
  TempDir family, layout;
  ASSERT_EQ(run_mapfw("gen-maps --family warehouse --count 1 --out " + family.path()).code, 0);
  const auto r = run_mapfw("gen-maps --warehouse-layout 8,3,10,7 --out " + layout.path());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("warehouse-8-3-10-7 (33 x 46)"), std::string::npos) << r.out;
  const std::string benchmark = grid_lines(read_file_bytes(family.file("maps.yaml")));
  ASSERT_EQ(std::count(benchmark.begin(), benchmark.end(), '\n'), 33);
  EXPECT_EQ(grid_lines(read_file_bytes(layout.file("maps.yaml"))), benchmark);
}

TEST(GenMaps, WarehouseLayoutsWriteOneMapEachInOneYaml) {
  TempDir dir;
  const auto r = run_mapfw("gen-maps --warehouse-layout 4,2,6,4 --warehouse-layout 5,3,8,7 --out " + dir.path());
  ASSERT_EQ(r.code, 0) << r.out;
  // 4R+1 rows; 2F + B*L + (B-1) columns.
  EXPECT_NE(r.out.find("warehouse-4-2-6-4 (17 x 21) warehouse-5-3-8-7 (21 x 40)"), std::string::npos) << r.out;
  const std::string yaml = read_file_bytes(dir.file("maps.yaml"));
  EXPECT_NE(yaml.find("warehouse-4-2-6-4:"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("warehouse-5-3-8-7:"), std::string::npos) << yaml;
  EXPECT_EQ(std::count(yaml.begin(), yaml.end(), '\n'), 2 + 17 + 21) << yaml;
  EXPECT_FALSE(read_file_bytes(dir.file("warehouse-4-2-6-4.map")).empty());
}

TEST(GenMaps, BadWarehouseLayoutsNameTheOption) {
  TempDir dir;
  for (const std::string numbers : {"8,3,10", "8,3,10,5", "8,0,10,7", "8,3,x,7", "4,2,6,4 --warehouse-layout 4,2,6,4"}) {
    const auto r = run_mapfw("gen-maps --warehouse-layout " + numbers + " --out " + dir.path());
    EXPECT_EQ(r.code, 2) << numbers << ": " << r.out;
    EXPECT_NE(r.out.find("--warehouse-layout"), std::string::npos) << r.out;
  }
  const auto both = run_mapfw("gen-maps --family warehouse --warehouse-layout 8,3,10,7 --out " + dir.path());
  EXPECT_NE(both.code, 0) << both.out;
  EXPECT_NE(both.out.find("excludes"), std::string::npos) << both.out;
}

}  // namespace
}  // namespace mapfw::test
