// run_episodes' per-step callback: once after every lock-step step of the batch, with the
// episodes still running and those done, so that a caller can report progress inside a batch.
#include <gtest/gtest.h>

#include "mapfw/core/policy.hpp"
#include "test_util.hpp"

namespace mapfw {
namespace {

// Every agent waits in place; one call serves the whole batch, as a model's forward pass does.
class WaitingBatch final : public BatchPolicy {
 public:
  void reset(std::span<const Simulator* const>, std::span<const uint64_t>) override {}
  void act(std::span<const Simulator* const>, std::span<const int> slots, std::span<std::vector<Action>> actions) override {
    acts_with.push_back(slots.size());
    for (auto& a : actions) std::fill(a.begin(), a.end(), kWait);
  }
  std::vector<size_t> acts_with;  // the episodes of each act call
};

TEST(BatchStep, CalledOncePerStepWithTheRunningAndFinishedEpisodes) {
  // Two episodes whose agent starts on its goal (done before any step), one that waits to a
  // horizon of 3 and one to 5: the batch takes five steps.
  const Grid g = test::grid_of({"...."});
  std::vector<Simulator> sims;
  sims.emplace_back(g, Instance{{0}, {0}}, SimConfig{OnTarget::Nothing, 5});
  sims.emplace_back(g, Instance{{0}, {2}}, SimConfig{OnTarget::Nothing, 3});
  sims.emplace_back(g, Instance{{3}, {3}}, SimConfig{OnTarget::Nothing, 5});
  sims.emplace_back(g, Instance{{1}, {3}}, SimConfig{OnTarget::Nothing, 5});
  const std::vector<uint64_t> seeds = {0, 1, 2, 3};
  WaitingBatch policy;
  std::vector<BatchStep> calls;
  const auto metrics = run_episodes(sims, policy, seeds, [&](const BatchStep& b) { calls.push_back(b); });

  ASSERT_EQ(calls.size(), 5u);
  const size_t running[] = {2, 2, 1, 1, 0};
  for (size_t s = 0; s < calls.size(); ++s) {
    EXPECT_EQ(calls[s].step, static_cast<int>(s) + 1);
    EXPECT_EQ(calls[s].running, running[s]) << "after step " << s + 1;
    EXPECT_EQ(calls[s].finished, 4 - running[s]) << "after step " << s + 1;
    // The episodes still running after a step are those the next act serves.
    if (s + 1 < calls.size()) {
      EXPECT_EQ(policy.acts_with.at(s + 1), calls[s].running);
    }
  }
  EXPECT_EQ(policy.acts_with.size(), calls.size());
  // The callback changes nothing of the episodes.
  const int steps[] = {0, 3, 0, 5};
  for (size_t i = 0; i < metrics.size(); ++i) EXPECT_EQ(metrics[i].steps, steps[i]);
}

TEST(BatchStep, ABatchDoneBeforeAnyStepMakesNoCall) {
  const Grid g = test::grid_of({".."});
  std::vector<Simulator> sims;
  sims.emplace_back(g, Instance{{1}, {1}}, SimConfig{OnTarget::Nothing, 4});
  WaitingBatch policy;
  int calls = 0;
  run_episodes(sims, policy, std::vector<uint64_t>{7}, [&](const BatchStep&) { ++calls; });
  EXPECT_EQ(calls, 0);
  EXPECT_TRUE(policy.acts_with.empty());
}

}  // namespace
}  // namespace mapfw
