// The exported Arrow datasets read by a real Arrow implementation: the
// apache-arrow npm package under node (installed by `scripts/setup.sh test`
// into .cache/node). Schema, row count and every value against the shard rows.
// And the other way: a file that package writes, read by our reader.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "arrow_test_util.hpp"
#include "mapfw/arrow/trainer_schemas.hpp"
#include "cli_runner.hpp"

using namespace mapfw;
namespace fs = std::filesystem;

namespace {

std::string node_modules() {
  if (const char* env = std::getenv("MAPFW_NODE_MODULES")) return env;
  return std::string(MAPFW_SOURCE_DIR) + "/.cache/node/node_modules";
}

// Why the check cannot run here, or "" when it can.
std::string missing_reader() {
  if (test::run_shell("command -v node").code != 0) return "node is not installed";
  if (!fs::exists(node_modules() + "/apache-arrow/package.json"))
    return "the apache-arrow npm package is not in " + node_modules() + " (scripts/setup.sh test installs it)";
  return "";
}

// The expected bytes per row, as read_arrow.cjs compares them.
void write_expected(const fs::path& path, const tokens::ShardRows& rows, bool world) {
  std::ofstream out(path, std::ios::binary);
  for (size_t r = 0; r < rows.size(); ++r) {
    out.write(reinterpret_cast<const char*>(rows.obs_row(r).data()), 256);
    if (world) out.write(reinterpret_cast<const char*>(rows.next_row(r).data()), 256);
    out.put(static_cast<char>(rows.action[r]));
  }
}

nlohmann::json read_with_node(const fs::path& dataset, const fs::path& expected, const std::string& schema) {
  const auto r = test::stdout_of("node " + std::string(MAPFW_SOURCE_DIR) + "/tests/arrow/read_arrow.cjs " + node_modules() +
                                 " " + dataset.string() + " " + expected.string() + " " + schema);
  EXPECT_EQ(r.code, 0) << r.out;
  std::cout << "apache-arrow read: " << r.out;  // the record of what the reader saw, in the test log
  return nlohmann::json::parse(r.out);
}

class NodeArrowReader : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = missing_reader(); !why.empty()) GTEST_SKIP() << "Arrow reader check skipped: " << why;
    // Two shards, 21,000 rows: more than two release files, several shard blocks.
    a_ = test::random_shard_rows(12000, 4, 11);
    b_ = test::random_shard_rows(9000, 3, 12);
    test::write_random_shard(dir_.file("a.mapfw"), a_, 4, "a", 5000);
    test::write_random_shard(dir_.file("b.mapfw"), b_, 3, "b", 5000);
    all_ = a_;
    all_.append(b_);
  }
  test::TempDir dir_;
  tokens::ShardRows a_, b_, all_;
};

}  // namespace

TEST_F(NodeArrowReader, ReadsTheMapfWorldExport) {
  const fs::path out = dir_.file("world");
  const auto ex = test::run_mapfw_split("dataset export --format arrow --schema mapf-world --out " + out.string() + " " +
                                        dir_.file("a.mapfw") + " " + dir_.file("b.mapfw"));
  ASSERT_EQ(ex.code, 0) << ex.err;
  EXPECT_EQ(nlohmann::json::parse(ex.out)["rows"], 21000);
  write_expected(dir_.file("world.bin"), all_, true);
  const nlohmann::json j = read_with_node(out, dir_.file("world.bin"), "mapf-world");
  EXPECT_EQ(j["files"], nlohmann::json({"train-00000.arrow", "train-00001.arrow", "train-00002.arrow"}));
  EXPECT_EQ(j["file_format"], nlohmann::json({true, true, true}));
  EXPECT_EQ(j["rows"], 21000);
  EXPECT_EQ(j["mismatches"], 0) << j["first_mismatch"];
  ASSERT_EQ(j["schema"].size(), 3u);
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(j["schema"][c]["name"], c == 0 ? "obs" : "next_obs");
    EXPECT_EQ(j["schema"][c]["type"], "FixedSizeList[256]<Int8>");
    EXPECT_EQ(j["schema"][c]["listSize"], 256);
    EXPECT_EQ(j["schema"][c]["childName"], "item");
  }
  EXPECT_EQ(j["schema"][2]["name"], "next_action");
  EXPECT_EQ(j["schema"][2]["type"], "Int8");
}

TEST_F(NodeArrowReader, ReadsTheMapfGptExport) {
  // Files of 16,000 rows hold batches of 65,536 at most: here one batch each, the second file shorter.
  const fs::path out = dir_.file("gpt");
  const auto ex = test::run_mapfw_split("dataset export --format arrow --schema mapf-gpt --rows-per-file 16000 --out " +
                                        out.string() + " " + dir_.path());
  ASSERT_EQ(ex.code, 0) << ex.err;
  EXPECT_NE(ex.err.find("--drop-remainder"), std::string::npos) << ex.err;  // the shorter last file is pointed out
  write_expected(dir_.file("gpt.bin"), all_, false);
  const nlohmann::json j = read_with_node(out, dir_.file("gpt.bin"), "mapf-gpt");
  EXPECT_EQ(j["files"], nlohmann::json({"chunk_0_part_00000.arrow", "chunk_0_part_00001.arrow"}));
  EXPECT_EQ(j["rows"], 21000);
  EXPECT_EQ(j["mismatches"], 0) << j["first_mismatch"];
  ASSERT_EQ(j["schema"].size(), 2u);
  EXPECT_EQ(j["schema"][0]["name"], "input_tensors");
  EXPECT_EQ(j["schema"][0]["type"], "List<Int8>");
  EXPECT_EQ(j["schema"][1]["name"], "gt_actions");
  EXPECT_EQ(j["schema"][1]["type"], "Int8");
}

TEST_F(NodeArrowReader, ReadsManyBatchesPerFile) {
  // The export splits files of more than 65,536 rows into batches; that layout, here
  // with our writer directly (three batches of up to 7,000 rows in one file).
  const fs::path out = dir_.file("multi");
  fs::create_directories(out);
  {
    arrow::FileWriter w((out / "m.arrow").string(), arrow::schema_of(arrow::TrainerSchema::MapfWorld));
    for (size_t first = 0; first < all_.size(); first += 7000) {
      const size_t n = std::min<size_t>(7000, all_.size() - first);
      w.write_batch(static_cast<int64_t>(n), {std::span<const uint8_t>(all_.obs).subspan(first * 256, n * 256),
                                              std::span<const uint8_t>(all_.next_obs).subspan(first * 256, n * 256),
                                              std::span<const uint8_t>(all_.action).subspan(first, n)});
    }
    w.close();
  }
  write_expected(dir_.file("multi.bin"), all_, true);
  const nlohmann::json j = read_with_node(out, dir_.file("multi.bin"), "mapf-world");
  EXPECT_EQ(j["batches"], nlohmann::json({3}));
  EXPECT_EQ(j["rows"], 21000);
  EXPECT_EQ(j["mismatches"], 0) << j["first_mismatch"];
}

TEST_F(NodeArrowReader, OurReaderReadsAFileTheArrowPackageWrote) {
  // The release's files come from another writer (pyarrow); apache-arrow's stands in for it.
  const fs::path dataset = dir_.file("js");
  fs::create_directories(dataset);
  write_expected(dir_.file("js.bin"), all_, true);
  const auto w = test::stdout_of("node " + std::string(MAPFW_SOURCE_DIR) + "/tests/arrow/write_arrow.cjs " + node_modules() +
                                 " " + dir_.file("js.bin") + " " + (dataset / "train-00000.arrow").string() + " 10000");
  ASSERT_EQ(w.code, 0) << w.out;
  std::ofstream(dataset / "train.json") << R"({"split": "train", "files": ["train-00000.arrow"], "rows": 21000})";
  const auto files = arrow::world_arrow_files(dataset.string());
  ASSERT_EQ(files.size(), 1u);
  const arrow::WorldArrowFile file(files[0]);
  ASSERT_EQ(file.batches(), 3u);  // 10,000 + 10,000 + 1,000
  tokens::ShardRows got;
  for (size_t b = 0; b < file.batches(); ++b) got.append(file.read_batch(b));
  ASSERT_EQ(got.size(), all_.size());
  EXPECT_TRUE(got.obs == all_.obs);
  EXPECT_TRUE(got.next_obs == all_.next_obs);
  EXPECT_TRUE(got.action == all_.action);
}
