#pragma once
// The world model's predicted next position of every agent (MAPF-World Slow and
// Thinking), read from the model policy after each step's decision, as a
// StepProbe for record_episode (episode_trace.hpp).
//
// Decoding (docs/report.md): in o_{t+1} the observer's newest history token
// (tokens::kOwnLastActionPos) is the action it executed at t, wait where the
// simulator reverted a move; the next cell follows from that action exactly.
// So the predicted next cell is the agent's real cell moved by the most likely
// token (argmax) of the world head at that position, over the history tokens;
// for Thinking, which acts on a decoded observation, it is that observation's
// token (the same argmax, or with +sample the sample Thinking acted on).
// `n` (no action yet) and a move into an obstacle or off the map cannot appear
// in a real o_{t+1}: such a prediction names no cell and counts as wrong.
#include <memory>
#include <span>

#include "mapfw/core/grid.hpp"
#include "mapfw/core/policy.hpp"
#include "mapfw/report/episode_trace.hpp"

namespace mapfw::report {

// world_logits: one agent's 256 x 67 world-head logits. Returns kNoCell when
// the predicted token names no cell reachable from `position` in one step.
CellId decode_predicted_next_cell(const Grid& grid, CellId position, std::span<const float> world_logits);

// The cell that the newest history token `token` of o_{t+1} names for an agent at
// `position`: moved by the action, or kNoCell for `n`, a non-action token, or a move
// into an obstacle or off the map.
CellId cell_after_token(const Grid& grid, CellId position, int token);

// A probe of episode slot 0 of a model policy (record_episode's batch of one);
// nullptr when `policy` has no world head to read (not a MAPF-World policy, or Fast).
std::unique_ptr<StepProbe> make_world_prediction_probe(const BatchPolicy& policy);

}  // namespace mapfw::report
