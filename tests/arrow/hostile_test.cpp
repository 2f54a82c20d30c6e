// Hostile Arrow files and manifests (issue 30): small crafted inputs refused with a short
// message naming the file and the part, in memory bounded by their size.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "arrow_test_util.hpp"
#include "mapfw/arrow/ipc.hpp"
#include "mapfw/arrow/trainer_schemas.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/json_string.hpp"
#include "test_files.hpp"
#include "input_error_of.hpp"

using namespace mapfw;
using namespace mapfw::arrow;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

uint32_t u32_at(const std::string& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

// Where the footer of an Arrow file starts (its size sits before the closing magic).
size_t footer_start(const std::string& file) { return file.size() - 10 - u32_at(file, file.size() - 10); }

// The position of the FlatBuffers offset (u32, relative to itself) that points at `target`,
// searched backwards from it.
size_t offset_pointing_at(const std::string& b, size_t from, size_t target) {
  for (size_t p = target - 4; p >= from && p + 4 <= target; p -= 4)
    if (p + u32_at(b, p) == target) return p;
  return std::string::npos;
}

TEST(HostileArrow, FieldsSharingOneLongNameAreRefusedBeforeTheirNamesAreCopied) {
  // A footer whose fields all point at one 20 KB name: 3,000 copies (60 MB of names, and a
  // message of that size) from a file of a few hundred KB.
  test::TempDir dir;
  Schema schema;
  for (int i = 0; i < 2999; ++i) schema.push_back(int8_field("f" + std::to_string(10000 + i)));
  schema.push_back(int8_field(std::string(20000, 'z')));
  {
    FileWriter w(dir.file("names.arrow"), schema);
    w.close();
  }
  std::string bytes = slurp(dir.file("names.arrow"));
  const size_t footer = footer_start(bytes);
  const size_t long_name = bytes.find(std::string(20000, 'z'), footer) - 4;  // its length prefix
  for (int i = 0; i < 2999; ++i) {
    const std::string name = "f" + std::to_string(10000 + i);
    const size_t at = bytes.find(std::string("\x06\0\0\0", 4) + name, footer);
    ASSERT_NE(at, std::string::npos) << name;
    const size_t p = offset_pointing_at(bytes, footer, at);
    ASSERT_NE(p, std::string::npos) << name;
    const uint32_t to_long = static_cast<uint32_t>(long_name - p);
    std::memcpy(bytes.data() + p, &to_long, 4);
  }
  spit(dir.file("shared.arrow"), bytes);
  const std::string e = test::input_error_of([&] { FileReader r(dir.file("shared.arrow")); });
  EXPECT_NE(e.find("footer: field names of more bytes than"), std::string::npos) << e.substr(0, 300);
  EXPECT_LT(e.size(), 400u);
}

TEST(HostileArrow, ASchemaMismatchMessageIsShort) {
  // 4,000 fields of 60-byte names: the message once listed them all (280 KB).
  test::TempDir dir;
  Schema schema;
  for (int i = 0; i < 4000; ++i) schema.push_back(int8_field(std::to_string(i) + std::string(56, 'n')));
  {
    FileWriter w(dir.file("wide.arrow"), schema);
    w.close();
  }
  const std::string e = test::input_error_of([&] { WorldArrowFile f(dir.file("wide.arrow")); });
  EXPECT_NE(e.find("schema is {"), std::string::npos) << e.substr(0, 300);
  EXPECT_NE(e.find("(4000 fields)"), std::string::npos) << e.substr(0, 300);
  EXPECT_LT(e.size(), 800u);
  // A name of control bytes is shown escaped.
  {
    FileWriter w(dir.file("odd.arrow"), {int8_field("a\x1b[2Jb")});
    w.close();
  }
  const std::string odd = test::input_error_of([&] { WorldArrowFile f(dir.file("odd.arrow")); });
  EXPECT_EQ(odd.find('\x1b'), std::string::npos);
  EXPECT_NE(odd.find("'a\\x1b[2Jb'"), std::string::npos) << odd;
}

// A mapf-world file of two identical batches of 100 rows, and where its footer's block
// structs start (offset u64, metadata length i32, padding, body length i64: 24 bytes each).
struct TwoBatches {
  std::string bytes;
  size_t blocks = 0;
};
TwoBatches two_batches(const std::string& path) {
  const tokens::ShardRows a = test::random_shard_rows(100, 1, 3);
  {
    FileWriter w(path, schema_of(TrainerSchema::MapfWorld));
    w.write_batch(100, {a.obs, a.next_obs, a.action});
    w.write_batch(100, {a.obs, a.next_obs, a.action});
    w.close();
  }
  TwoBatches t{slurp(path), 0};
  // The first batch follows the 8-byte magic and the schema message (8-byte prefix + metadata).
  const uint64_t first = 8 + 8 + u32_at(t.bytes, 12);
  std::string key(8, '\0');
  std::memcpy(key.data(), &first, 8);
  t.blocks = t.bytes.find(key, footer_start(t.bytes));
  return t;
}

TEST(HostileArrow, AFooterNamingOneBatchTwiceIsRefused) {
  // Once, 2,000 footer entries naming one batch made its 412 rows train as 824,000.
  test::TempDir dir;
  TwoBatches t = two_batches(dir.file("two.arrow"));
  ASSERT_NE(t.blocks, std::string::npos);
  EXPECT_EQ(FileReader(dir.file("two.arrow")).rows(), 200);
  std::memcpy(t.bytes.data() + t.blocks + 24, t.bytes.data() + t.blocks, 8);  // block 1 := block 0
  spit(dir.file("repeat.arrow"), t.bytes);
  const std::string e = test::input_error_of([&] { FileReader r(dir.file("repeat.arrow")); });
  EXPECT_NE(e.find("record batches 0 and 1 are the same bytes"), std::string::npos) << e;
}

TEST(HostileArrow, BatchMetadataIsBoundedByTheSchema) {
  test::TempDir dir;
  TwoBatches t = two_batches(dir.file("two.arrow"));
  ASSERT_NE(t.blocks, std::string::npos);
  const int32_t meta = 6000;  // inside the file, more than 3 fields' metadata can take
  std::memcpy(t.bytes.data() + t.blocks + 8, &meta, 4);
  spit(dir.file("meta.arrow"), t.bytes);
  const std::string e = test::input_error_of([&] { FileReader r(dir.file("meta.arrow")); });
  EXPECT_NE(e.find("record batch 0: 6000 bytes of metadata"), std::string::npos) << e;
}

// ---- manifests -----------------------------------------------------------------

class HostileManifest : public ::testing::Test {
 protected:
  void SetUp() override {
    const tokens::ShardRows a = test::random_shard_rows(10, 1, 8);
    FileWriter w(dir.file("train-00000.arrow"), schema_of(TrainerSchema::MapfWorld));
    w.write_batch(10, {a.obs, a.next_obs, a.action});
    w.close();
  }
  std::string error(const std::string& text) {
    dir.write("train.json", text);
    return test::input_error_of([&] { world_arrow_files(dir.path()); });
  }
  test::TempDir dir;
};

TEST_F(HostileManifest, RowCountsAreWholeNumbersWithinUint64) {
  const std::string files = R"("split": "train", "files": ["train-00000.arrow"])";
  EXPECT_EQ(error("{" + files + R"(, "rows": 10})"), "");
  for (const std::string rows : {"1e400", "18446744073709551616", "1e1", "10.0", "-10", "1.5"}) {
    const std::string e = error("{" + files + R"(, "rows": )" + rows + "}");
    EXPECT_TRUE(e.find("field 'rows'") != std::string::npos || e.find("malformed number") != std::string::npos)
        << rows << ": " << e;
  }
  // 2^64 - 1 is a row count (the files do not hold it).
  EXPECT_NE(error("{" + files + R"(, "rows": 18446744073709551615})").find("'rows' says 18446744073709551615"),
            std::string::npos);
}

TEST_F(HostileManifest, TheJsonIsStrict) {
  const std::string files = R"("split": "train", "files": ["train-00000.arrow"])";
  EXPECT_NE(error("{" + files + R"(, "rows": 010})").find("a leading zero"), std::string::npos);
  EXPECT_NE(error("{" + files + R"(, "rows": 1.})").find("no digits after '.'"), std::string::npos);
  EXPECT_NE(error(R"({"split": "tr\ud800ain", "files": ["train-00000.arrow"]})").find("lone high surrogate"),
            std::string::npos);
  EXPECT_NE(error(R"({"split": "tr\udc00ain", "files": ["train-00000.arrow"]})").find("lone low surrogate"),
            std::string::npos);
  EXPECT_NE(error("{\"split\": \"tr\xff" "ain\", \"files\": [\"train-00000.arrow\"]}").find("not UTF-8"),
            std::string::npos);
  EXPECT_NE(error("{" + files + R"(, "rows": 10, "rows": 11})").find("key 'rows' appears twice"), std::string::npos);
  // A pair of surrogates is one character.
  EXPECT_NE(error(R"({"split": "\ud83d\ude00", "files": ["train-00000.arrow"]})").find("split"), std::string::npos);
}

TEST_F(HostileManifest, TheDeclaredSplitIsTheSplitItIsReadAs) {
  const std::string files = R"("files": ["train-00000.arrow"], "rows": 10})";
  EXPECT_NE(error(R"({"split": "val", )" + files).find("field 'split': the manifest declares 'val' and is read as 'train'"),
            std::string::npos);
  dir.write("train.json", R"({"split": "train", )" + files);
  EXPECT_NE(test::input_error_of([&] { world_arrow_files(dir.file("train.json"), Split::Val); }).find("declares 'train' and is read as 'val'"),
            std::string::npos);
  // A folder is read through the manifest of its split: val.json for held-out rows.
  std::filesystem::remove(dir.file("train.json"));
  dir.write("val.json", R"({"split": "val", )" + files);
  EXPECT_EQ(world_arrow_files(dir.path(), Split::Val).size(), 1u);
  const std::string e = test::input_error_of([&] { world_arrow_files(dir.path(), Split::Train); });
  EXPECT_NE(e.find("the folder's manifest is val.json, the 'val' split; it is read as 'train'"), std::string::npos) << e;
}

TEST_F(HostileManifest, FilesStayInsideTheManifestsFolder) {
  // A real .arrow file in a sibling folder: reachable by '..' or its absolute path.
  test::TempDir other;
  std::filesystem::copy_file(dir.file("train-00000.arrow"), other.file("outside.arrow"));
  const std::string sibling = std::filesystem::path(other.path()).filename().string();
  EXPECT_NE(error(R"({"split": "train", "files": ["../)" + sibling + R"(/outside.arrow"]})").find("leaves the manifest's folder"),
            std::string::npos);
  EXPECT_NE(error(R"({"split": "train", "files": ["sub/../../)" + sibling + R"(/outside.arrow"]})")
                .find("leaves the manifest's folder"),
            std::string::npos);
  EXPECT_NE(error(R"({"split": "train", "files": [)" + json_string(other.file("outside.arrow")) + "]}").find("is an absolute path"),
            std::string::npos);
}

}  // namespace
