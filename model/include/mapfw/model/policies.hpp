#pragma once
// The MAPF-World policies on the simulator's interfaces (core/policy.hpp):
// Fast, Slow(H) and Thinking(H) (policy_spec.hpp, docs/model.md). One
// ModelPolicy acts for every agent of every episode it was reset with, in one
// batched call of the network per step (two when some episodes need the world
// head and others do not). With the collision shield (+shield) the chosen
// actions go through one PIBT step (solvers/pibt_stepper.hpp) as each agent's
// preferences, so that the joint move is conflict-free.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mapfw/core/policy.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/model/network.hpp"
#include "mapfw/model/policy_spec.hpp"
#include "mapfw/solvers/pibt_stepper.hpp"
#include "mapfw/tokens/encoder.hpp"

namespace mapfw::model {

class ModelPolicy final : public BatchPolicy {
 public:
  ModelPolicy(PolicySpec spec, std::shared_ptr<Network> network);

  void reset(std::span<const Simulator* const> sims, std::span<const uint64_t> seeds) override;
  void act(std::span<const Simulator* const> sims, std::span<const int> slots,
           std::span<std::vector<Action>> actions) override;

  const PolicySpec& spec() const { return spec_; }
  std::string solver_name() const { return spec_.solver_name(); }

  // What the last act() fed the network for one agent: the 256 tokens, and
  // whether they were the real observation (else Slow's injected or Thinking's
  // predicted one). For tests and debugging.
  std::span<const uint8_t> last_input(int slot, int agent) const;
  bool last_input_was_real(int slot) const { return episodes_[slot].real_input; }
  // The world head's logits (256 x 67) the last act() computed for one agent of
  // episode `slot`: its prediction of the next observation, before decoding.
  // Empty when that step ran no world head (Fast; the plain step of Slow and
  // Thinking's cycles). Valid until the next act(). For renderers and tests.
  std::span<const float> last_world_logits(int slot, int agent) const;
  // The next observation the last act() decoded from those logits for one agent, as the
  // next step uses it: for Thinking the whole observation it will act on (argmax, or with
  // +sample the sample it drew); for Slow only the neighbours' greedy bits are predicted
  // (the rest is the input). Empty when that step ran no world head. Valid until the next act().
  std::span<const uint8_t> last_prediction(int slot, int agent) const;

 private:
  struct Episode {
    tokens::ObservationEncoder encoder;
    Rng rng;
    int agents = 0;
    int start_t = 0;                 // simulator time at reset
    int row = 0;                     // first row of its agents in this step's (world or fast) batch
    bool world = false;              // runs the world head this step (its rows are in the world batch)
    bool real_input = true;
    std::vector<uint8_t> predicted{};  // agents x 256: the last world prediction
    bool has_prediction = false;
    // The shield's PIBT state (priorities carried between steps); on the heap
    // because it refers to its own members and episodes move.
    std::unique_ptr<solvers::PibtStepper> shield{};
  };

  // Step t (since reset) of the mode's cycle; phase 0 acts on the real observation.
  int phase(int t) const;
  bool needs_world(int phase) const;
  // Replaces `actions` by the PIBT step over the agents' preferences (logits: agents x 5).
  void shield(Episode& e, const Simulator& sim, std::span<const float> logits, std::vector<Action>& actions);

  PolicySpec spec_;
  std::shared_ptr<Network> network_;
  std::vector<Episode> episodes_;
  // Per-step buffers, grown to the largest batch and then reused.
  // Rows of episodes that run the world head this step go to the world batch,
  // the others to the fast batch.
  std::vector<uint8_t> world_tokens_, fast_tokens_;
  std::vector<float> sre_, world_logits_, world_actions_, fast_actions_;
  std::vector<float> shield_scores_;  // agents x 5 of the episode being shielded
};

// Adapts the batch policy to one episode at a time.
class SingleEpisodeModelPolicy final : public Policy {
 public:
  explicit SingleEpisodeModelPolicy(std::unique_ptr<ModelPolicy> batch) : batch_(std::move(batch)) {}
  void reset(const Simulator& sim, uint64_t seed) override;
  void act(const Simulator& sim, std::vector<Action>& actions) override;
  ModelPolicy& batch() { return *batch_; }

 private:
  std::unique_ptr<ModelPolicy> batch_;
};

// The factory the eval layer calls with a solver name ("mapfw-fast",
// "slow:2", "thinking:3+sample", ...; see policy_spec.hpp). Throws
// std::invalid_argument on a bad name.
std::unique_ptr<ModelPolicy> make_model_batch_policy(const std::string& solver, std::shared_ptr<Network> network);
std::unique_ptr<Policy> make_model_policy(const std::string& solver, std::shared_ptr<Network> network);

}  // namespace mapfw::model
