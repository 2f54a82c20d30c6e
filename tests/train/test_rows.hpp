#pragma once
// Rows for trainer tests: every field drawn inside its vocabulary range, so all
// world-model regions are supervised; a few agent slots left empty (pads).
#include <algorithm>
#include <string>
#include <vector>

#include "mapfw/core/rng.hpp"
#include "mapfw/tokens/shard.hpp"
#include "mapfw/tokens/vocab.hpp"
#include "mapfw/tokens/world_targets.hpp"
#include "mapfw/train/rows.hpp"

namespace mapfw::train::testing {

inline tokens::Observation random_observation(Rng& rng, int agents) {
  using namespace mapfw::tokens;
  Observation o;
  o.fill(kTokPad);
  for (int p = 0; p < kWindowCells; ++p) o[p] = static_cast<Token>(rng.below(kNumNumericTokens));
  for (int slot = 0; slot < agents; ++slot) {
    o[block_pos(slot, kOffRelRow)] = static_cast<Token>(rng.range(15, 25));
    o[block_pos(slot, kOffRelCol)] = static_cast<Token>(rng.range(15, 25));
    o[block_pos(slot, kOffGoalRow)] = static_cast<Token>(rng.below(41));
    o[block_pos(slot, kOffGoalCol)] = static_cast<Token>(rng.below(41));
    for (int h = 0; h < kHistoryLen; ++h) o[block_pos(slot, kOffHistory + h)] = static_cast<Token>(44 + rng.below(6));
    o[block_pos(slot, kOffGreedy)] = static_cast<Token>(kTokGreedyBase + rng.below(16));
  }
  return o;
}

// The next observation: each token kept or nudged within its field's range.
inline tokens::Observation follow(Rng& rng, const tokens::Observation& o) {
  using namespace mapfw::tokens;
  Observation n = o;
  for (int p = 0; p < kSeqLen; ++p) {
    if (o[p] == kTokPad || rng.below(3) != 0) continue;
    const auto region = layout_region(p);
    if (region == Region::Position) {
      n[p] = static_cast<Token>(std::clamp<int>(o[p] + static_cast<int>(rng.range(-1, 1)), 0, 40));
    } else if (region == Region::History) {
      n[p] = static_cast<Token>(45 + rng.below(5));
    } else if (region == Region::Greedy) {
      n[p] = static_cast<Token>(kTokGreedyBase + rng.below(16));
    } else {
      n[p] = static_cast<Token>(rng.below(kNumNumericTokens));
    }
  }
  return n;
}

inline std::vector<Row> random_rows(size_t n, uint64_t seed) {
  Rng rng(seed);
  std::vector<Row> rows(n);
  for (auto& row : rows) {
    row.obs = random_observation(rng, 1 + static_cast<int>(rng.below(13)));
    row.next = follow(rng, row.obs);
    row.action = static_cast<uint8_t>(rng.below(5));
  }
  return rows;
}

// Writes `rows` as one single-agent episode to a shard file of `block_rows` rows per block.
inline void write_shard(const std::string& path, const std::vector<Row>& rows, uint32_t block_rows = 16) {
  tokens::ShardWriter writer(path, block_rows);
  tokens::ShardEpisode episode;
  episode.instance = "test/a1/s0";
  episode.map_name = "test";
  episode.agents = 1;
  episode.steps = static_cast<uint32_t>(rows.size());
  const uint32_t e = writer.add_episode(episode);
  for (size_t i = 0; i < rows.size(); ++i) {
    writer.add_row(rows[i].obs, rows[i].next, rows[i].action, e, 0, static_cast<uint16_t>(i));
  }
  writer.close();
}

}  // namespace mapfw::train::testing
