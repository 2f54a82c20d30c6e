// Spatial Relational Encoding inputs; see sre.hpp for the vector of each position.
#include "mapfw/tokens/sre.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "mapfw/tokens/vocab.hpp"

namespace mapfw::tokens {
namespace {

struct Polar {
  float r, s, c;
};

Polar polar(float x, float y) {
  const float theta = std::atan2(y, x);  // atan2(0, 0) = 0, so the origin is (0, 0, 1)
  return {std::sqrt(x * x + y * y), std::sin(theta), std::cos(theta)};
}

// The number an agent-block coordinate token stands for; non-numeric ids
// (history, greedy bits, pad) read as 0, so an absent agent sits at the origin.
float coord(Token t) { return is_numeric_token(t) ? static_cast<float>(token_value(t)) : 0.0f; }

// The window part never depends on the tokens: computed once.
const std::array<Polar, kWindowCells>& window_polar() {
  static const std::array<Polar, kWindowCells> table = [] {
    std::array<Polar, kWindowCells> t{};
    for (int k = 0; k < kWindowCells; ++k)
      t[k] = polar(static_cast<float>(k / kWindowSide - kWindowRadius),
                   static_cast<float>(k % kWindowSide - kWindowRadius));
    return t;
  }();
  return table;
}

void put(std::span<float> out, int position, const Polar& p) {
  out[position * kSreDims + 0] = p.r;
  out[position * kSreDims + 1] = p.s;
  out[position * kSreDims + 2] = p.c;
}

}  // namespace

void sre_features(std::span<const uint8_t> tokens, std::span<float> out, SreConvention convention) {
  if (tokens.size() != static_cast<size_t>(kSeqLen))
    throw std::invalid_argument("sre_features: expected 256 tokens, got " + std::to_string(tokens.size()));
  if (out.size() != static_cast<size_t>(kSeqLen * kSreDims))
    throw std::invalid_argument("sre_features: expected an output of 768 floats, got " + std::to_string(out.size()));
  for (int p = 0; p < kSeqLen; ++p)
    if (tokens[p] >= kVocabSize)
      throw std::invalid_argument("sre_features: token " + std::to_string(tokens[p]) + " at position " +
                                  std::to_string(p) + " is outside the 67-token vocabulary");

  const auto& window = window_polar();
  for (int k = 0; k < kWindowCells; ++k) put(out, k, window[k]);

  for (int slot = 0; slot < kMaxAgents; ++slot) {
    const int base = block_pos(slot, 0);
    const float pr = coord(tokens[base + kOffRelRow]), pc = coord(tokens[base + kOffRelCol]);
    const float gr = coord(tokens[base + kOffGoalRow]), gc = coord(tokens[base + kOffGoalCol]);
    const Polar pos = polar(pr, pc), goal = polar(gr, gc);
    const Polar disp = convention == SreConvention::Release ? pos : polar(gr - pr, gc - pc);
    put(out, base + kOffRelRow, pos);
    put(out, base + kOffRelCol, pos);
    put(out, base + kOffGoalRow, goal);
    put(out, base + kOffGoalCol, goal);
    for (int off = kOffHistory; off <= kOffGreedy; ++off) put(out, base + off, disp);
  }

  for (int p = kPadsBegin; p < kSeqLen; ++p) put(out, p, {0.0f, 0.0f, 0.0f});
}

}  // namespace mapfw::tokens
