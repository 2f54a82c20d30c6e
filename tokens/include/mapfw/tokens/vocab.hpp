#pragma once
// The MAPF-GPT observation vocabulary (67 tokens) and the layout of the
// 256-token observation (SPEC §4, reference/mapf-gpt.md §1.3-1.4). Everything
// that reads or writes observation tokens uses these names, never raw numbers.
#include <array>
#include <cstdint>

namespace mapfw::tokens {

using Token = uint8_t;

// ---- vocabulary ---------------------------------------------------------
inline constexpr int kVocabSize = 67;
inline constexpr int kValueLimit = 20;          // ids 0..40 hold the integers -20..+20
inline constexpr Token kTokValueZero = 20;      // the id of value 0
inline constexpr Token kTokBlocked = 41;        // -80: obstacle or unreachable cell
inline constexpr Token kTokBelow = 42;          // -40: relative cost-to-go below -20
inline constexpr Token kTokAbove = 43;          // +40: relative cost-to-go above +20
inline constexpr int kNumNumericTokens = 44;    // ids 0..43 carry a number
inline constexpr Token kTokNoAction = 44;       // `n`: history before t = 0
inline constexpr Token kTokActionBase = 45;     // 45..49: executed action w,u,d,l,r (= 45 + action)
inline constexpr int kNumHistoryTokens = 6;     // ids 44..49
inline constexpr Token kTokGreedyBase = 50;     // 50..65: greedy bits 0000..1111
inline constexpr int kNumGreedyTokens = 16;
inline constexpr Token kTokPad = 66;            // `!`: padding, also the readout slot

// The numeric value of ids 0..43 (-20..20, -80, -40, +40).
constexpr int token_value(Token t) {
  if (t <= 40) return static_cast<int>(t) - kValueLimit;
  if (t == kTokBlocked) return -4 * kValueLimit;
  if (t == kTokBelow) return -2 * kValueLimit;
  return 2 * kValueLimit;  // kTokAbove
}
constexpr bool is_numeric_token(Token t) { return t < kNumNumericTokens; }
constexpr bool is_value_token(Token t) { return t <= 40; }
// Value in [-20, 20] -> its id (callers clamp first).
constexpr Token value_token(int v) { return static_cast<Token>(v + kValueLimit); }
constexpr int clamp_value(int v) { return v < -kValueLimit ? -kValueLimit : (v > kValueLimit ? kValueLimit : v); }
// History token of an executed action 0..4.
constexpr Token action_token(int action) { return static_cast<Token>(kTokActionBase + action); }
constexpr bool is_action_token(Token t) { return t >= kTokActionBase && t < kTokActionBase + 5; }
// Greedy bits in the order up, down, left, right; up is the most significant bit.
constexpr Token greedy_token(bool up, bool down, bool left, bool right) {
  return static_cast<Token>(kTokGreedyBase + (up ? 8 : 0) + (down ? 4 : 0) + (left ? 2 : 0) + (right ? 1 : 0));
}
constexpr bool is_greedy_token(Token t) { return t >= kTokGreedyBase && t < kTokGreedyBase + kNumGreedyTokens; }
// Bit of move action a (1 up .. 4 right) inside a greedy token.
constexpr bool greedy_bit(Token t, int action) { return ((t - kTokGreedyBase) >> (4 - action)) & 1; }

// ---- layout of one observation -------------------------------------------
inline constexpr int kSeqLen = 256;
inline constexpr int kWindowRadius = 5;
inline constexpr int kWindowSide = 2 * kWindowRadius + 1;        // 11
inline constexpr int kWindowCells = kWindowSide * kWindowSide;    // 121, row-major, centre 60
inline constexpr int kWindowCentre = kWindowCells / 2;
inline constexpr int kAgentsBegin = kWindowCells;                 // 121
inline constexpr int kMaxAgents = 13;                             // observer first
inline constexpr int kBlockSize = 10;
inline constexpr int kHistoryLen = 5;
inline constexpr int kAgentsEnd = kAgentsBegin + kMaxAgents * kBlockSize;  // 251
inline constexpr int kPadsBegin = kAgentsEnd;                     // 251..255
inline constexpr int kReadoutPos = kSeqLen - 1;                   // 255: the fast head reads here
inline constexpr int kNeighbourRadius = 5;                        // Chebyshev radius of neighbours
// Offsets inside an agent block.
inline constexpr int kOffRelRow = 0, kOffRelCol = 1, kOffGoalRow = 2, kOffGoalCol = 3;
inline constexpr int kOffHistory = 4;  // 4..8, oldest first, newest at 8
inline constexpr int kOffGreedy = 9;
static_assert(kAgentsEnd + 5 == kSeqLen);

// Position of a window cell (dr, dc in -5..5) and of a block field.
constexpr int window_pos(int dr, int dc) { return (dr + kWindowRadius) * kWindowSide + (dc + kWindowRadius); }
constexpr int block_pos(int slot, int offset) { return kAgentsBegin + slot * kBlockSize + offset; }
// The newest history token of the observer: in o_{t+1} it is the observer's own a_t.
inline constexpr int kOwnLastActionPos = block_pos(0, kOffHistory + kHistoryLen - 1);  // 129

using Observation = std::array<Token, kSeqLen>;

}  // namespace mapfw::tokens
