#pragma once
// The simplest decentralised baseline: every agent takes a move that lowers its
// BFS distance to its goal (ties by action order), waiting when none does. It
// ignores other agents; the simulator's collision rules arbitrate.
#include <memory>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/policy.hpp"

namespace mapfw::eval {

class GreedyPolicy final : public Policy {
 public:
  void reset(const Simulator& sim, uint64_t seed) override;
  void act(const Simulator& sim, std::vector<Action>& actions) override;

 private:
  std::shared_ptr<DistanceCache> cache_;
  std::vector<const DistanceTable*> tables_;
};

}  // namespace mapfw::eval
