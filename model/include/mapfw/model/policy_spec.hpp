#pragma once
// Which MAPF-World policy to run, and its recorded solver name (docs/model.md).
//   mapfw-fast             Fast: the fast head on the real observation, every step
//   mapfw-slow<H>          Slow(H): H steps whose neighbours' greedy-bit tokens come from the
//                          world head's prediction, then one plain fast step (cycle H+1)
//   mapfw-think<H>         Thinking(H): one step on the real observation, then H-1 steps
//                          on the model's own predicted observations (cycle H)
//   +sample                seeded sampling instead of argmax (actions and predictions)
//   +shield                collision shield, not one of the paper's modes: the action logits are
//                          each agent's preferences in one PIBT step (the chosen action first),
//                          so the joint move is conflict-free (docs/model.md)
// Accepted spellings: "fast", "slow", "slow:3", "thinking:2", "think2", "mapfw-slow2+sample", "fast+argmax",
// "fast+shield", "slow:2+sample+shield" (the grammar: core/solver_name.hpp)
#include <string>
#include <string_view>

#include "mapfw/core/solver_name.hpp"

namespace mapfw::model {

// The names' grammar is core's (solver_name.hpp), shared with the protocol.
using Mode = ModelSolverName::Mode;

struct PolicySpec {
  Mode mode = Mode::Fast;
  int horizon = 2;      // H of Slow and Thinking (ignored by Fast)
  bool sample = false;  // seeded sampling; argmax otherwise
  bool shield = false;  // PIBT collision shield over the action preferences

  // Whether the mode ever runs the world head (Slow, Thinking with H >= 2): a
  // fast-only model (no world head) cannot run it.
  bool needs_world_head() const;
  // The canonical name recorded with results, e.g. "mapfw-slow2+sample", "mapfw-fast+shield".
  std::string solver_name() const;
  // Throws std::invalid_argument naming the bad part of the name.
  static PolicySpec parse(std::string_view solver);
  friend bool operator==(const PolicySpec&, const PolicySpec&) = default;
};

// The refusal of a mode that needs the world head on a fast-only model (one
// wording for the engine's callers, the CLI and the coordinator).
std::string no_world_head_message(const std::string& solver);

// True for names parse() accepts (so an eval front end can route them here).
bool is_model_solver(std::string_view solver);

}  // namespace mapfw::model
