#pragma once
// The interface every decentralised (step-wise) solver implements, and the
// episode loops that drive it. A Policy acts for all agents of one episode; a
// BatchPolicy acts for several episodes at once so that a learned model can put
// every agent of every episode into one forward pass.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mapfw/core/metrics.hpp"
#include "mapfw/core/simulator.hpp"

namespace mapfw {

class Policy {
 public:
  virtual ~Policy() = default;
  // Called once before the first step of an episode.
  virtual void reset(const Simulator& sim, uint64_t seed) = 0;
  // Fills one action per agent for the current state of `sim`.
  virtual void act(const Simulator& sim, std::vector<Action>& actions) = 0;
};

class BatchPolicy {
 public:
  virtual ~BatchPolicy() = default;
  // Starts a batch of episodes; seeds[i] belongs to sims[i].
  virtual void reset(std::span<const Simulator* const> sims, std::span<const uint64_t> seeds) = 0;
  // Acts for the episodes in `slots` (indices into the batch given to reset),
  // all of them not done; actions[k] is for slots[k].
  virtual void act(std::span<const Simulator* const> sims, std::span<const int> slots,
                   std::span<std::vector<Action>> actions) = 0;
  // Milliseconds this policy has spent on episode `slot` of the current batch
  // (its reset and every act for it), when its calls can tell the episodes
  // apart; negative when each call serves the whole batch at once (a model's
  // shared forward pass), and run_episodes then charges each episode an equal
  // share of every call it took part in.
  virtual double episode_policy_ms(int slot) const {
    (void)slot;
    return -1.0;
  }
};

using PolicyFactory = std::function<std::unique_ptr<Policy>()>;

// Adapts a per-episode policy to the batch interface (one Policy per episode).
class PerEpisodeBatch final : public BatchPolicy {
 public:
  explicit PerEpisodeBatch(PolicyFactory factory) : factory_(std::move(factory)) {}
  void reset(std::span<const Simulator* const> sims, std::span<const uint64_t> seeds) override;
  void act(std::span<const Simulator* const> sims, std::span<const int> slots,
           std::span<std::vector<Action>> actions) override;
  double episode_policy_ms(int slot) const override { return policy_ms_.at(slot); }

 private:
  PolicyFactory factory_;
  std::vector<std::unique_ptr<Policy>> policies_;
  std::vector<double> policy_ms_;  // per episode: its own policy's reset + acts
};

// Runs one episode to its end; fills wall_ms (its planning and stepping).
EpisodeMetrics run_episode(Simulator& sim, Policy& policy, uint64_t seed);
// Where a batch of run_episodes stands after one of its lock-step steps.
struct BatchStep {
  int step = 0;         // steps the batch has taken (1 after its first)
  size_t running = 0;   // its episodes not done yet
  size_t finished = 0;  // its episodes done (running + finished: the batch)
};
// Called once after each step of the batch, before the next act: a batch of a model's episodes
// can run for minutes, and its caller reports progress meanwhile.
using OnBatchStep = std::function<void(const BatchStep&)>;

// Runs several episodes in lock-step until each is done; metrics in input order.
// Each episode's wall_ms is its own time: its planning (episode_policy_ms, or
// its share of the batch's shared calls) plus stepping its simulator, not the
// batch's elapsed time.
std::vector<EpisodeMetrics> run_episodes(std::vector<Simulator>& sims, BatchPolicy& policy,
                                         std::span<const uint64_t> seeds, const OnBatchStep& on_step = {});

}  // namespace mapfw
