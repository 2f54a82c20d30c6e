// Shard files: round trip, atomic write, corruption and truncation detected,
// and the .npy export read back byte by byte.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "test_files.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/tokens/npy_export.hpp"
#include "mapfw/tokens/shard.hpp"

using namespace mapfw;
using namespace mapfw::tokens;
namespace fs = std::filesystem;

namespace {

ShardRows random_rows(size_t n, uint32_t episodes, uint64_t seed) {
  Rng rng(seed);
  ShardRows rows;
  Observation o, x;
  for (size_t r = 0; r < n; ++r) {
    for (auto& t : o) t = static_cast<uint8_t>(rng.below(kVocabSize));
    for (auto& t : x) t = static_cast<uint8_t>(rng.below(kVocabSize));
    rows.add(o, x, static_cast<uint8_t>(rng.below(5)), static_cast<uint32_t>(rng.below(episodes)),
             static_cast<uint16_t>(rng.below(32)), static_cast<uint16_t>(rng.below(128)));
  }
  return rows;
}

std::vector<ShardEpisode> some_episodes() {
  return {{"random-seed-0001/a16/s0", "random-seed-0001", 0x1234567890abcdefull, 0, 16, 40, 512},
          {"mazes-seed-0002/a32/s4", "mazes-seed-0002", 42, 4, 32, 77, 1999}};
}

void write_shard(const fs::path& path, const ShardRows& rows, uint32_t block_rows = 7) {
  ShardWriter w(path.string(), block_rows);
  for (const auto& e : some_episodes()) w.add_episode(e);
  w.add_rows(rows);
  w.close();
}

bool same(const ShardRows& a, const ShardRows& b) {
  return a.obs == b.obs && a.next_obs == b.next_obs && a.action == b.action && a.episode == b.episode &&
         a.agent == b.agent && a.step == b.step;
}

}  // namespace

TEST(Shard, RoundTripOverSeveralBlocks) {
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-shard_roundtrip");
  const ShardRows rows = random_rows(30, 2, 1);
  write_shard(dir / "a.shard", rows);
  ShardReader r((dir / "a.shard").string());
  EXPECT_EQ(r.rows(), 30u);
  EXPECT_EQ(r.blocks(), 5u);  // 7+7+7+7+2
  EXPECT_EQ(r.episodes(), some_episodes());
  EXPECT_TRUE(same(r.read_all(), rows));
  EXPECT_EQ(r.read_block(4).size(), 2u);
  r.verify();
}

TEST(Shard, EmptyShardIsValid) {
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-shard_empty");
  write_shard(dir / "e.shard", ShardRows{});
  ShardReader r((dir / "e.shard").string());
  EXPECT_EQ(r.rows(), 0u);
  EXPECT_EQ(r.blocks(), 0u);
  EXPECT_EQ(r.episodes().size(), 2u);
}

TEST(Shard, WriteIsAtomic) {
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-shard_atomic");
  const fs::path path = dir / "b.shard";
  {
    ShardWriter w(path.string(), 4);
    w.add_episode(some_episodes()[0]);
    w.add_rows(random_rows(9, 1, 2));
    EXPECT_FALSE(fs::exists(path));  // nothing visible before close()
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // the temporary file
  }  // destroyed without close(): abandoned
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0);  // and it is gone
  ShardWriter w(path.string());
  EXPECT_THROW(w.add_row(Observation{}, Observation{}, 0, 0, 0, 0), std::invalid_argument);  // no episode 0 yet
}

TEST(Shard, CorruptBlockIsRejected) {
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-shard_corrupt");
  const fs::path path = dir / "c.shard";
  write_shard(path, random_rows(30, 2, 3));
  const std::string good = test::read_file_bytes(path);
  // Flip one token byte in the middle of the blocks.
  std::string bad = good;
  bad[static_cast<size_t>(good.size() / 2)] ^= 0x5A;
  test::write_file_bytes(path, bad);
  bool detected = false;
  try {
    ShardReader r(path.string());
    r.verify();
  } catch (const InputError& e) {
    detected = true;
    EXPECT_NE(std::string(e.what()).find("c.shard"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(detected);
  // A flipped header byte (the row count) is caught when opening.
  bad = good;
  bad[16] ^= 0x01;
  test::write_file_bytes(path, bad);
  EXPECT_THROW(ShardReader{path.string()}, InputError);
  // A wrong magic.
  bad = good;
  bad[0] = 'X';
  test::write_file_bytes(path, bad);
  try {
    ShardReader r(path.string());
    FAIL() << "bad magic accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a mapfw shard"), std::string::npos) << e.what();
  }
}

TEST(Shard, TruncationIsRejectedAtEveryLength) {
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-shard_truncated");
  const fs::path path = dir / "t.shard";
  write_shard(path, random_rows(12, 2, 4), 5);
  const std::string good = test::read_file_bytes(path);
  // Every proper prefix must be rejected when opening (a few hundred lengths, stepping through the file).
  for (size_t len = 0; len < good.size(); len += 1 + len / 40) {
    test::write_file_bytes(path, good.substr(0, len));
    EXPECT_THROW(ShardReader{path.string()}, InputError) << "prefix of " << len << " bytes accepted";
  }
  test::write_file_bytes(path, good.substr(0, good.size() - 1));
  try {
    ShardReader r(path.string());
    FAIL() << "truncated shard accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ShardReader{(dir / "missing.shard").string()}, InputError);
}

TEST(Shard, NpyExportConcatenatesShards) {
  const fs::path dir = test::fresh_temp_dir("mapfw-tokens-shard_npy");
  const ShardRows a = random_rows(10, 2, 5), b = random_rows(6, 2, 6);
  write_shard(dir / "a.shard", a, 4);
  write_shard(dir / "b.shard", b, 4);
  const NpyExportSummary s = export_npy({(dir / "a.shard").string(), (dir / "b.shard").string()}, (dir / "npy").string());
  EXPECT_EQ(s.rows, 16u);
  EXPECT_EQ(s.episodes, 4u);
  const std::string obs = test::read_file_bytes(dir / "npy" / "obs.npy");
  const std::string h = npy_header("|u1", {16, 256});
  EXPECT_EQ(h.size() % 64, 0u);
  ASSERT_EQ(obs.size(), h.size() + 16 * 256);
  EXPECT_EQ(obs.substr(0, h.size()), h);
  EXPECT_NE(h.find("'shape': (16, 256)"), std::string::npos);
  EXPECT_NE(npy_header("<u4", {16}).find("'shape': (16,)"), std::string::npos);
  EXPECT_TRUE(std::equal(a.obs.begin(), a.obs.end(), obs.begin() + h.size()));
  EXPECT_TRUE(std::equal(b.obs.begin(), b.obs.end(), obs.begin() + h.size() + a.obs.size()));
  // Episode indices of the second shard are offset by the first shard's 2 episodes.
  const std::string ep = test::read_file_bytes(dir / "npy" / "episode.npy");
  const size_t eh = npy_header("<u4", {16}).size();
  const auto at = [&](size_t r) {
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<uint32_t>(static_cast<uint8_t>(ep[eh + r * 4 + k])) << (8 * k);
    return v;
  };
  EXPECT_EQ(at(0), a.episode[0]);
  EXPECT_EQ(at(10), b.episode[0] + 2);
  EXPECT_TRUE(fs::exists(dir / "npy" / "episodes.json"));
}
