#pragma once
// Turns 256 observation tokens back into a readable view (SPEC §4): for
// debugging, the `mapfw tokens` command and the round-trip tests. decode()
// checks that every position holds a token its field may hold.
#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mapfw/tokens/vocab.hpp"

namespace mapfw::tokens {

// A cost-to-go cell: a relative value in -20..20, or one of the clipped/blocked markers.
struct CostCell {
  enum class Kind { Value, Blocked, Below, Above } kind = Kind::Blocked;
  int value = 0;  // for Kind::Value
  friend bool operator==(const CostCell&, const CostCell&) = default;
};

struct DecodedAgent {
  int rel_row = 0, rel_col = 0;    // position relative to the observer, -5..5
  int goal_row = 0, goal_col = 0;  // goal relative to the observer, clamped to -20..20
  std::array<int, kHistoryLen> history{};  // oldest first; -1 = none (before t = 0), else action 0..4
  std::array<bool, 4> greedy{};    // up, down, left, right
  friend bool operator==(const DecodedAgent&, const DecodedAgent&) = default;
};

struct DecodedObservation {
  std::array<CostCell, kWindowCells> cost;  // row-major 11x11, centre at index 60
  std::vector<DecodedAgent> agents;         // slot order, observer first, at most 13
  friend bool operator==(const DecodedObservation&, const DecodedObservation&) = default;
  const CostCell& at(int dr, int dc) const { return cost[window_pos(dr, dc)]; }
};

// Throws std::invalid_argument naming the position and field of the first token
// that does not fit the layout (e.g. a history id in a cost-to-go cell, an
// agent block after an empty one, a non-pad trailing token).
DecodedObservation decode(std::span<const uint8_t> tokens);
// The inverse of decode: decode(encode_tokens(d)) == d for every decodable d.
Observation encode_tokens(const DecodedObservation& obs);

// Multi-line text: the window (numbers, `#` blocked, `<<`/`>>` clipped, agents
// marked by their slot letter) and one line per agent block.
std::string render(const DecodedObservation& obs);

}  // namespace mapfw::tokens
