// Observation decoder and text view; see decoder.hpp.
#include "mapfw/tokens/decoder.hpp"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace mapfw::tokens {
namespace {

[[noreturn]] void bad(int position, const std::string& field, Token t) {
  throw std::invalid_argument("observation token " + std::to_string(t) + " at position " + std::to_string(position) +
                              " is not a valid " + field);
}

int rel_value(std::span<const uint8_t> tokens, int p, const char* field, int limit) {
  const Token t = tokens[p];
  if (!is_value_token(t) || std::abs(token_value(t)) > limit) bad(p, field, t);
  return token_value(t);
}

const char kActionLetters[] = "wudlr";

}  // namespace

DecodedObservation decode(std::span<const uint8_t> tokens) {
  if (tokens.size() != static_cast<size_t>(kSeqLen))
    throw std::invalid_argument("observation has " + std::to_string(tokens.size()) + " tokens, expected 256");
  DecodedObservation d;
  for (int k = 0; k < kWindowCells; ++k) {
    const Token t = tokens[k];
    CostCell& c = d.cost[k];
    if (is_value_token(t)) c = {CostCell::Kind::Value, token_value(t)};
    else if (t == kTokBlocked) c = {CostCell::Kind::Blocked, 0};
    else if (t == kTokBelow) c = {CostCell::Kind::Below, 0};
    else if (t == kTokAbove) c = {CostCell::Kind::Above, 0};
    else bad(k, "cost-to-go token", t);
  }
  bool ended = false;
  for (int slot = 0; slot < kMaxAgents; ++slot) {
    const int b = block_pos(slot, 0);
    if (tokens[b] == kTokPad) {
      for (int off = 0; off < kBlockSize; ++off)
        if (tokens[b + off] != kTokPad) bad(b + off, "token of an empty agent block (pad expected)", tokens[b + off]);
      ended = true;
      continue;
    }
    if (ended) bad(b, "agent block after an empty one", tokens[b]);
    DecodedAgent a;
    a.rel_row = rel_value(tokens, b + kOffRelRow, "relative row", kNeighbourRadius);
    a.rel_col = rel_value(tokens, b + kOffRelCol, "relative column", kNeighbourRadius);
    a.goal_row = rel_value(tokens, b + kOffGoalRow, "goal row offset", kValueLimit);
    a.goal_col = rel_value(tokens, b + kOffGoalCol, "goal column offset", kValueLimit);
    for (int i = 0; i < kHistoryLen; ++i) {
      const Token t = tokens[b + kOffHistory + i];
      if (t == kTokNoAction) a.history[i] = -1;
      else if (is_action_token(t)) a.history[i] = t - kTokActionBase;
      else bad(b + kOffHistory + i, "history token", t);
    }
    const Token g = tokens[b + kOffGreedy];
    if (!is_greedy_token(g)) bad(b + kOffGreedy, "greedy-bits token", g);
    for (int m = 0; m < 4; ++m) a.greedy[m] = greedy_bit(g, m + 1);
    d.agents.push_back(a);
  }
  if (!d.agents.empty() && (d.agents[0].rel_row != 0 || d.agents[0].rel_col != 0))
    bad(kAgentsBegin, "observer position (slot 0 must be at 0,0)", tokens[kAgentsBegin]);
  for (int p = kPadsBegin; p < kSeqLen; ++p)
    if (tokens[p] != kTokPad) bad(p, "trailing pad", tokens[p]);
  return d;
}

Observation encode_tokens(const DecodedObservation& d) {
  Observation o;
  o.fill(kTokPad);
  for (int k = 0; k < kWindowCells; ++k) {
    const CostCell& c = d.cost[k];
    switch (c.kind) {
      case CostCell::Kind::Value: o[k] = value_token(c.value); break;
      case CostCell::Kind::Blocked: o[k] = kTokBlocked; break;
      case CostCell::Kind::Below: o[k] = kTokBelow; break;
      case CostCell::Kind::Above: o[k] = kTokAbove; break;
    }
  }
  if (d.agents.size() > static_cast<size_t>(kMaxAgents))
    throw std::invalid_argument("an observation holds at most 13 agents");
  for (size_t slot = 0; slot < d.agents.size(); ++slot) {
    const DecodedAgent& a = d.agents[slot];
    const int b = block_pos(static_cast<int>(slot), 0);
    o[b + kOffRelRow] = value_token(a.rel_row);
    o[b + kOffRelCol] = value_token(a.rel_col);
    o[b + kOffGoalRow] = value_token(clamp_value(a.goal_row));
    o[b + kOffGoalCol] = value_token(clamp_value(a.goal_col));
    for (int i = 0; i < kHistoryLen; ++i)
      o[b + kOffHistory + i] = a.history[i] < 0 ? kTokNoAction : action_token(a.history[i]);
    o[b + kOffGreedy] = greedy_token(a.greedy[0], a.greedy[1], a.greedy[2], a.greedy[3]);
  }
  return o;
}

std::string render(const DecodedObservation& d) {
  std::ostringstream out;
  // Cells holding an agent show its slot letter (A = observer) next to the value.
  std::array<char, kWindowCells> mark;
  mark.fill(' ');
  for (size_t s = 0; s < d.agents.size(); ++s)
    mark[window_pos(d.agents[s].rel_row, d.agents[s].rel_col)] = static_cast<char>('A' + s);
  out << "cost-to-go relative to the centre (# blocked, << below -20, >> above +20, letters = agent slots)\n";
  for (int dr = -kWindowRadius; dr <= kWindowRadius; ++dr) {
    for (int dc = -kWindowRadius; dc <= kWindowRadius; ++dc) {
      const CostCell& c = d.at(dr, dc);
      char cell[8];
      switch (c.kind) {
        case CostCell::Kind::Value: std::snprintf(cell, sizeof cell, "%3d", c.value); break;
        case CostCell::Kind::Blocked: std::snprintf(cell, sizeof cell, "  #"); break;
        case CostCell::Kind::Below: std::snprintf(cell, sizeof cell, " <<"); break;
        case CostCell::Kind::Above: std::snprintf(cell, sizeof cell, " >>"); break;
      }
      out << cell << mark[window_pos(dr, dc)];
    }
    out << "\n";
  }
  out << "agents (slot: position, goal offset, history oldest..newest, greedy up/down/left/right)\n";
  for (size_t s = 0; s < d.agents.size(); ++s) {
    const DecodedAgent& a = d.agents[s];
    out << static_cast<char>('A' + s) << ": pos (" << a.rel_row << "," << a.rel_col << ") goal (" << a.goal_row
        << "," << a.goal_col << ") history ";
    for (int h : a.history) out << (h < 0 ? 'n' : kActionLetters[h]);
    out << " greedy ";
    for (bool b : a.greedy) out << (b ? '1' : '0');
    out << "\n";
  }
  return out.str();
}

}  // namespace mapfw::tokens
