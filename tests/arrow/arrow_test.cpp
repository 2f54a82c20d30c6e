// Arrow IPC files and datasets: our writer read back by our reader, the
// exported datasets equal to their shards, and damaged or foreign files refused
// with errors that name the file. (tests/arrow/node_reader_test.cpp checks the
// same files with a real Arrow implementation.)
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "arrow_test_util.hpp"
#include "mapfw/arrow/trainer_schemas.hpp"
#include "mapfw/arrow/flatbuffer.hpp"
#include "mapfw/arrow/ipc.hpp"
#include "mapfw/core/errors.hpp"
#include "test_files.hpp"
#include "input_error_of.hpp"

using namespace mapfw;
using namespace mapfw::arrow;
namespace fs = std::filesystem;

namespace {

bool same_rows(const tokens::ShardRows& a, const tokens::ShardRows& b) {
  return a.obs == b.obs && a.next_obs == b.next_obs && a.action == b.action;
}

// All rows of a MAPF-World dataset, batch by batch, in file order.
tokens::ShardRows read_world(const std::string& dataset) {
  tokens::ShardRows all;
  for (const auto& f : world_arrow_files(dataset)) {
    const WorldArrowFile file(f);
    for (size_t b = 0; b < file.batches(); ++b) all.append(file.read_batch(b));
  }
  return all;
}

}  // namespace

TEST(FlatBuffer, WrittenTablesReadBack) {
  using fb::Builder;
  const auto bytes = Builder::finish([](Builder& b) {
    return b.table({Builder::i64(0, -5), Builder::u8(1, 7), Builder::i16(3, -2),
                    Builder::offset(4, [](Builder& c) { return c.string("obs"); }),
                    Builder::offset(5, [](Builder& c) {
                      return c.tables({[](Builder& d) { return d.table({Builder::i32(0, 256)}); },
                                       [](Builder& d) { return d.table({}); }});
                    })});
  });
  EXPECT_EQ(bytes.size() % 8, 0u);
  const fb::Buffer buf{bytes, "mem", "test"};
  const fb::Table t = fb::Table::root(buf);
  EXPECT_EQ(t.i64(0), -5);
  EXPECT_EQ(t.u8(1), 7);
  EXPECT_FALSE(t.has(2));
  EXPECT_EQ(t.i32(2, 99), 99);  // absent: the default
  EXPECT_EQ(t.i16(3), -2);
  EXPECT_EQ(t.string(4).value(), "obs");
  const fb::Vector v = t.vector(5);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v.table(0).i32(0), 256);
  EXPECT_FALSE(v.table(1).has(0));
  EXPECT_FALSE(t.has(9));  // beyond the vtable: absent
}

TEST(ArrowIpc, WriterAndReaderAgreeOnBothSchemas) {
  test::TempDir dir;
  const tokens::ShardRows rows = test::random_shard_rows(300, 3, 1);
  for (const auto schema : {TrainerSchema::MapfWorld, TrainerSchema::MapfGpt}) {
    const std::string path = dir.file(std::string(schema_name(schema)) + ".arrow");
    {
      FileWriter w(path, schema_of(schema));
      // Two batches: 200 and 100 rows.
      for (const auto [first, n] : {std::pair<size_t, size_t>{0, 200}, {200, 100}}) {
        const std::span<const uint8_t> obs(rows.obs.data() + first * 256, n * 256), next(rows.next_obs.data() + first * 256, n * 256),
            act(rows.action.data() + first, n);
        if (schema == TrainerSchema::MapfWorld) w.write_batch(static_cast<int64_t>(n), {obs, next, act});
        else w.write_batch(static_cast<int64_t>(n), {obs, act}, {256, 0});
      }
      EXPECT_FALSE(fs::exists(path));  // only the temporary file until close()
      w.close();
    }
    EXPECT_EQ((fs::file_size(path) - 10) % 8, 0u);  // everything before the footer size and end magic is 8-aligned
    const FileReader r(path);
    EXPECT_EQ(r.schema(), schema_of(schema)) << describe(r.schema());
    ASSERT_EQ(r.batches(), 2u);
    EXPECT_EQ(r.rows(), 300);
    const Batch b = r.read_batch(1);
    ASSERT_EQ(b.rows, 100);
    const auto& obs = b.columns[0];
    EXPECT_TRUE(std::equal(obs.values.begin(), obs.values.end(), rows.obs.begin() + 200 * 256));
    EXPECT_EQ(obs.values.size(), 100u * 256);
    const auto& act = b.columns.back();
    EXPECT_TRUE(std::equal(act.values.begin(), act.values.end(), rows.action.begin() + 200));
    if (schema == TrainerSchema::MapfGpt) {
      ASSERT_EQ(obs.offsets.size(), 101u);
      EXPECT_EQ(obs.offsets[100], 100 * 256);
    } else {
      const auto& next = b.columns[1];
      EXPECT_TRUE(std::equal(next.values.begin(), next.values.end(), rows.next_obs.begin() + 200 * 256));
    }
  }
  EXPECT_EQ(describe(schema_of(TrainerSchema::MapfWorld)),
            "obs: fixed_size_list<item: int8>[256], next_obs: fixed_size_list<item: int8>[256], next_action: int8");
}

TEST(ArrowIpc, WriterDestroyedWithoutCloseLeavesNothing) {
  test::TempDir dir;
  { FileWriter w(dir.file("x.arrow"), schema_of(TrainerSchema::MapfWorld)); }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(ArrowIpc, TruncatedAndCorruptFilesAreRefusedNamingTheFile) {
  test::TempDir dir;
  const tokens::ShardRows rows = test::random_shard_rows(2, 1, 2);
  const std::string path = dir.file("a.arrow");
  {
    FileWriter w(path, schema_of(TrainerSchema::MapfWorld));
    w.write_batch(2, {rows.obs, rows.next_obs, rows.action});
    w.close();
  }
  const std::string good = test::read_file_bytes(path);
  const std::string bad = dir.file("bad.arrow");
  // Removed before each rewrite: truncating a file in place makes ext4 flush it to disk
  // first (auto_da_alloc), which costs seconds over hundreds of rewrites.
  const auto rewrite = [&](const std::string& bytes) {
    fs::remove(bad);
    test::write_file_bytes(bad, bytes);
  };
  // Every truncation: an InputError naming the file, never a crash or a silent read.
  for (size_t len = 0; len < good.size(); len += 5) {
    rewrite(good.substr(0, len));
    const std::string e = test::input_error_of([&] {
      const WorldArrowFile f(bad);
      for (size_t b = 0; b < f.batches(); ++b) f.read_batch(b);
    });
    ASSERT_NE(e.find(bad), std::string::npos) << "length " << len << ": " << e;
  }
  // A flipped byte anywhere: refused (naming the file) or, inside the token data, read; never a crash.
  int refused = 0;
  for (size_t at = 0; at < good.size(); at += 7) {
    std::string damaged = good;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x5A);
    rewrite(damaged);
    const std::string e = test::input_error_of([&] {
      const WorldArrowFile f(bad);
      for (size_t b = 0; b < f.batches(); ++b) f.read_batch(b);
    });
    if (!e.empty()) {
      ++refused;
      EXPECT_NE(e.find(bad), std::string::npos) << e;
    }
  }
  EXPECT_GT(refused, 0);
  rewrite("PAR1 not arrow at all, just text");
  EXPECT_NE(test::input_error_of([&] { FileReader r(bad); }).find("not an Arrow IPC file"), std::string::npos);
}

TEST(ArrowIpc, OutOfRangeTokensAndForeignSchemasAreRefused) {
  test::TempDir dir;
  tokens::ShardRows rows = test::random_shard_rows(5, 1, 3);
  rows.obs[3 * 256 + 17] = 0xFF;  // -1 as int8
  {
    FileWriter w(dir.file("neg.arrow"), schema_of(TrainerSchema::MapfWorld));
    w.write_batch(5, {rows.obs, rows.next_obs, rows.action});
    w.close();
  }
  EXPECT_NE(test::input_error_of([&] { WorldArrowFile(dir.file("neg.arrow")).read_batch(0); }).find("row 3: obs token -1 outside 0..66"),
            std::string::npos);
  {
    FileWriter w(dir.file("gpt.arrow"), schema_of(TrainerSchema::MapfGpt));
    w.write_batch(5, {rows.obs, rows.action}, {256, 0});
    w.close();
  }
  const std::string e = test::input_error_of([&] { WorldArrowFile f(dir.file("gpt.arrow")); });
  EXPECT_NE(e.find("MAPF-GPT dataset"), std::string::npos) << e;
  EXPECT_NE(e.find("gpt.arrow"), std::string::npos) << e;
}

TEST(ArrowIpc, SchemasOfThousandsOfFieldsAreRefused) {
  test::TempDir dir;
  Schema wide;
  for (int i = 0; i < 5000; ++i) wide.push_back(int8_field("c" + std::to_string(i)));
  {
    FileWriter w(dir.file("wide.arrow"), wide);
    w.close();
  }
  const std::string e = test::input_error_of([&] { FileReader r(dir.file("wide.arrow")); });
  EXPECT_NE(e.find("wide.arrow: footer: schema of more than 4096 fields"), std::string::npos) << e;
  wide.resize(4000);
  {
    FileWriter w(dir.file("ok.arrow"), wide);
    w.close();
  }
  EXPECT_EQ(FileReader(dir.file("ok.arrow")).schema().size(), 4000u);
}

TEST(ArrowExport, MapfWorldLayoutHoldsTheShardRows) {
  test::TempDir dir;
  const tokens::ShardRows a = test::random_shard_rows(1234, 3, 4), b = test::random_shard_rows(777, 2, 5);
  test::write_random_shard(dir.file("a.mapfw"), a, 3, "a", 500);
  test::write_random_shard(dir.file("b.mapfw"), b, 2, "b", 500);
  ArrowExportOptions o;
  o.out_dir = dir.file("world");
  o.rows_per_file = 600;  // 1234 + 777 = 2011 rows: files of 600, 600, 600, 211
  uint64_t last_progress = 0;
  o.progress = [&](uint64_t done, uint64_t total) {
    EXPECT_EQ(total, 2011u);
    EXPECT_GE(done, last_progress);
    last_progress = done;
  };
  const ArrowExportSummary s = export_arrow({dir.file("a.mapfw"), dir.file("b.mapfw")}, o);
  EXPECT_EQ(s.rows, 2011u);
  EXPECT_EQ(last_progress, 2011u);
  EXPECT_EQ(s.episodes, 5u);
  ASSERT_EQ(s.files.size(), 4u);
  EXPECT_EQ(fs::path(s.files[0]).filename(), "train-00000.arrow");
  EXPECT_EQ(fs::path(s.files[3]).filename(), "train-00003.arrow");
  EXPECT_EQ(FileReader(s.files[3]).rows(), 211);
  EXPECT_EQ(FileReader(s.files[0]).batches(), 1u);  // one record batch per file, as the release writes them
  tokens::ShardRows want = a;
  want.append(b);
  EXPECT_TRUE(same_rows(read_world(o.out_dir), want));
  const Manifest m = read_manifest(o.out_dir + "/train.json");
  EXPECT_EQ(m.split, "train");
  EXPECT_EQ(m.files, s.files);
  EXPECT_EQ(m.rows, 2011u);
  const std::string ledger = test::read_file_bytes(o.out_dir + "/episodes.jsonl");
  EXPECT_EQ(std::count(ledger.begin(), ledger.end(), '\n'), 5);
  EXPECT_NE(test::read_file_bytes(o.out_dir + "/run.json").find("\"status\": \"completed\""), std::string::npos);
  // A second export into the same folder would mix datasets: refused.
  EXPECT_NE(test::input_error_of([&] { export_arrow({dir.file("a.mapfw")}, o); }).find("already holds a dataset"), std::string::npos);
}

TEST(ArrowExport, MapfGptFilesAndDropRemainder) {
  test::TempDir dir;
  const tokens::ShardRows a = test::random_shard_rows(1000, 2, 6);
  test::write_random_shard(dir.file("a.mapfw"), a, 2, "a", 300);
  ArrowExportOptions o;
  o.schema = TrainerSchema::MapfGpt;
  o.out_dir = dir.file("gpt");
  o.rows_per_file = 300;
  o.drop_remainder = true;
  const ArrowExportSummary s = export_arrow({dir.file("a.mapfw")}, o);
  EXPECT_EQ(s.rows, 900u);
  EXPECT_EQ(s.rows_dropped, 100u);
  ASSERT_EQ(s.files.size(), 3u);
  EXPECT_EQ(fs::path(s.files[2]).filename(), "chunk_0_part_00002.arrow");
  EXPECT_FALSE(fs::exists(o.out_dir + "/train.json"));
  for (size_t f = 0; f < 3; ++f) {
    const FileReader r(s.files[f]);
    EXPECT_EQ(r.rows(), 300);
    const Batch batch = r.read_batch(0);
    EXPECT_TRUE(std::equal(batch.columns[0].values.begin(), batch.columns[0].values.end(), a.obs.begin() + f * 300 * 256));
    EXPECT_TRUE(std::equal(batch.columns[1].values.begin(), batch.columns[1].values.end(), a.action.begin() + f * 300));
  }
}

TEST(ArrowExport, ADamagedShardFailsNamingItAndLeavesNoHalfDataset) {
  test::TempDir dir;
  const tokens::ShardRows a = test::random_shard_rows(900, 1, 7);
  test::write_random_shard(dir.file("a.mapfw"), a, 1, "a", 300);
  test::write_random_shard(dir.file("b.mapfw"), a, 1, "b", 300);
  std::string bytes = test::read_file_bytes(dir.file("b.mapfw"));
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 1);  // inside a block: CRC mismatch on read
  test::write_file_bytes(dir.file("b.mapfw"), bytes);
  ArrowExportOptions o;
  o.out_dir = dir.file("out");
  o.rows_per_file = 500;
  const std::string e = test::input_error_of([&] { export_arrow({dir.file("a.mapfw"), dir.file("b.mapfw")}, o); });
  EXPECT_NE(e.find("b.mapfw"), std::string::npos) << e;
  size_t arrow_files = 0;
  for (const auto& entry : fs::directory_iterator(o.out_dir)) arrow_files += entry.path().extension() == ".arrow";
  EXPECT_EQ(arrow_files, 0u);
  EXPECT_NE(test::read_file_bytes(o.out_dir + "/run.json").find("\"status\": \"failed\""), std::string::npos);
}

TEST(ArrowTrainerSchemas, ManifestsAreCheckedNamingTheField) {
  test::TempDir dir;
  const tokens::ShardRows a = test::random_shard_rows(10, 1, 8);
  {
    FileWriter w(dir.file("train-00000.arrow"), schema_of(TrainerSchema::MapfWorld));
    w.write_batch(10, {a.obs, a.next_obs, a.action});
    w.close();
  }
  // Without a manifest, a folder means its .arrow files.
  EXPECT_EQ(world_arrow_files(dir.path()).size(), 1u);
  const auto manifest_error = [&](const std::string& text) {
    dir.write("train.json", text);
    return test::input_error_of([&] { world_arrow_files(dir.path()); });
  };
  EXPECT_EQ(manifest_error(R"({"split": "train", "files": ["train-00000.arrow"], "rows": 10})"), "");
  EXPECT_NE(manifest_error(R"({"split": "train", "files": ["train-00000.arrow"], "rows": 11})").find("'rows' says 11"),
            std::string::npos);
  EXPECT_NE(manifest_error(R"({"split": "train", "files": []})").find("field 'files'"), std::string::npos);
  EXPECT_NE(manifest_error(R"({"split": "train", "files": ["missing.arrow"]})").find("does not exist"), std::string::npos);
  EXPECT_NE(manifest_error(R"({"split": "train", "files": ["train-00000.arrow", "./train-00000.arrow"]})").find("listed twice"),
            std::string::npos);
  EXPECT_NE(manifest_error(R"({"files": ["train-00000.arrow"]})").find("field 'split'"), std::string::npos);
  const std::string syntax = manifest_error("{\n\"split\": \"train\",\n \"files\": [\"a.arrow\" \"b\"]}");
  EXPECT_NE(syntax.find("train.json:3:"), std::string::npos) << syntax;
  EXPECT_NE(test::input_error_of([&] { world_arrow_files(dir.file("nope")); }).find("no such Arrow dataset"), std::string::npos);
}
