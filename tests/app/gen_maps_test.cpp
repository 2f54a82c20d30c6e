// `mapfw gen-maps --movingai-warehouse C,R,L,H,W` as a user runs it: the file it writes is the shipped
// MovingAI map byte for byte; bad numbers and mixed options are refused naming the option.
#include <gtest/gtest.h>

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
  EXPECT_NE(neither.out.find("--family NAME or --movingai-warehouse"), std::string::npos) << neither.out;
}

}  // namespace
}  // namespace mapfw::test
