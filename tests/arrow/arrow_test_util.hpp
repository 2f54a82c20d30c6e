#pragma once
// Shards of random valid rows for the Arrow tests (written with the real ShardWriter).
#include <filesystem>
#include <string>

#include "mapfw/core/rng.hpp"
#include "mapfw/tokens/shard.hpp"

namespace mapfw::test {

inline tokens::ShardRows random_shard_rows(size_t n, uint32_t episodes, uint64_t seed) {
  Rng rng(seed);
  tokens::ShardRows rows;
  tokens::Observation o, x;
  for (size_t r = 0; r < n; ++r) {
    for (auto& t : o) t = static_cast<uint8_t>(rng.below(tokens::kVocabSize));
    for (auto& t : x) t = static_cast<uint8_t>(rng.below(tokens::kVocabSize));
    rows.add(o, x, static_cast<uint8_t>(rng.below(5)), static_cast<uint32_t>(rng.below(episodes)),
             static_cast<uint16_t>(rng.below(32)), static_cast<uint16_t>(rng.below(128)));
  }
  return rows;
}

// A shard of `rows` with `episodes` made-up episodes (map names carry `tag`).
inline void write_random_shard(const std::filesystem::path& path, const tokens::ShardRows& rows, uint32_t episodes,
                               const std::string& tag, uint32_t block_rows = tokens::kDefaultBlockRows) {
  tokens::ShardWriter w(path.string(), block_rows);
  for (uint32_t e = 0; e < episodes; ++e) {
    const std::string map = tag + "-seed-" + std::to_string(e);
    w.add_episode({map + "/a16/s0", map, 1000 + e, e, 16, 40 + e, 500 + e});
  }
  w.add_rows(rows);
  w.close();
}

}  // namespace mapfw::test
