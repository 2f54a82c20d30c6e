// Shard files built to hurt the reader: counts and offsets that a CRC does not
// protect against (a hostile writer computes valid CRCs). Each must be an
// InputError naming the file, with no allocation beyond what the file justifies.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "allocation_cap.hpp"
#include "test_files.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/crc32.hpp"
#include "mapfw/tokens/shard.hpp"

using namespace mapfw;
using namespace mapfw::tokens;
namespace fs = std::filesystem;

namespace {

constexpr size_t kFooter = 40;

// A small valid shard: two episodes, 10 rows in blocks of 4.
std::string valid_shard(const fs::path& path) {
  ShardWriter w(path.string(), 4);
  w.add_episode({"a/a2/s0", "a", 1, 0, 2, 5, 10});
  w.add_episode({"b/a2/s1", "b", 2, 1, 2, 5, 10});
  Observation o{}, x{};
  for (int r = 0; r < 10; ++r) w.add_row(o, x, 1, r % 2, 0, static_cast<uint16_t>(r));
  w.close();
  return test::read_file_bytes(path);
}

uint64_t get(const std::string& b, size_t at, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(b[at + i])) << (8 * i);
  return v;
}
void put(std::string& b, size_t at, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b[at + i] = static_cast<char>(v >> (8 * i));
}
// Recomputes the CRC stored at `crc_at` over [from, crc_at).
void fix_crc(std::string& b, size_t from, size_t crc_at) {
  put(b, crc_at, crc32(std::string_view(b).substr(from, crc_at - from)), 4);
}

size_t header_size(const std::string& b) { return get(b, 12, 4); }
size_t footer_at(const std::string& b) { return b.size() - kFooter; }
void set_header_counts(std::string& b, uint32_t blocks, uint32_t episodes) {
  put(b, 28, blocks, 4);
  put(b, 32, episodes, 4);
  fix_crc(b, 0, header_size(b) - 4);
}

// Opening must fail with an InputError naming the file, asking no more memory than `cap`.
void expect_refused(const fs::path& path, const std::string& bytes, const std::string& needle) {
  test::write_file_bytes(path, bytes);
  test::AllocationCap cap(1 << 20);  // the file is a few KB: a MB is generous
  try {
    ShardReader r(path.string());
    FAIL() << "hostile shard accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    FAIL() << "not an InputError: " << e.what() << " (largest allocation asked " << cap.largest_request() << " bytes)";
  }
  EXPECT_LE(cap.largest_request(), size_t{1} << 20);
}

TEST(ShardHostile, EpisodeCountBeyondTheTableIsRefusedBeforeAllocating) {
  test::TempDir dir;
  const fs::path path = dir.file("many-episodes.mapfw");
  std::string b = valid_shard(path);
  const uint64_t episodes_offset = get(b, footer_at(b), 8), index_offset = get(b, footer_at(b) + 8, 8);
  const uint32_t claimed = 50'000'000;  // ~5 GB of episode records from a table of ~80 bytes
  set_header_counts(b, static_cast<uint32_t>(get(b, 28, 4)), claimed);
  put(b, episodes_offset, claimed, 4);
  fix_crc(b, episodes_offset, index_offset - 4);
  expect_refused(path, b, "episode");
}

TEST(ShardHostile, IndexOffsetThatWrapsIsRefused) {
  test::TempDir dir;
  const fs::path path = dir.file("wrap.mapfw");
  std::string b = valid_shard(path);
  // 2^29 blocks make the index 4 GiB long; an index offset of (file size - 4 GiB - 44) mod 2^64
  // makes "index offset + index bytes + footer == file size" hold only by wrapping around.
  const uint32_t blocks = 1u << 29;
  set_header_counts(b, blocks, static_cast<uint32_t>(get(b, 32, 4)));
  const size_t f = footer_at(b);
  put(b, f + 8, static_cast<uint64_t>(b.size()) - (uint64_t{blocks} * 8 + 4 + kFooter), 8);
  put(b, f + 24, blocks, 4);
  fix_crc(b, f, f + 28);
  expect_refused(path, b, "offsets");
}

TEST(ShardHostile, EpisodeOffsetBeyondTheFileIsRefused) {
  test::TempDir dir;
  const fs::path path = dir.file("far.mapfw");
  std::string b = valid_shard(path);
  const size_t f = footer_at(b);
  put(b, f, uint64_t{1} << 62, 8);  // episode table "after" the index, far outside the file
  put(b, f + 8, (uint64_t{1} << 62) + 8, 8);
  fix_crc(b, f, f + 28);
  expect_refused(path, b, "offsets");
}

}  // namespace
