// Per-episode wall time in a batch: each episode is charged what was spent on
// it, not the batch's elapsed time. Checked without any wall-clock limit: the
// episodes' times are disjoint parts of the batch's run, so they add up to at
// most its elapsed time, and each is at least what its own policy slept.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "mapfw/core/policy.hpp"
#include "test_util.hpp"

namespace mapfw {
namespace {

using Clock = std::chrono::steady_clock;

// Sleeps `ms_per_act` in every act and waits in place: an episode of a 1-agent
// instance whose start is its goal ends at once, one whose goal is elsewhere
// runs to the horizon.
class SleepyPolicy final : public Policy {
 public:
  explicit SleepyPolicy(int ms_per_act) : ms_(ms_per_act) {}
  void reset(const Simulator&, uint64_t) override {}
  void act(const Simulator&, std::vector<Action>& actions) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms_));
    std::fill(actions.begin(), actions.end(), kWait);
  }

 private:
  int ms_;
};

// One call for the whole batch, as a model's shared forward pass is.
class SharedPolicy final : public BatchPolicy {
 public:
  void reset(std::span<const Simulator* const>, std::span<const uint64_t>) override {}
  void act(std::span<const Simulator* const>, std::span<const int>, std::span<std::vector<Action>> actions) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(4));
    for (auto& a : actions) std::fill(a.begin(), a.end(), kWait);
  }
};

std::vector<Simulator> batch(const Grid& g, int n, int horizon) {
  std::vector<Simulator> sims;
  for (int i = 0; i < n; ++i) sims.emplace_back(g, Instance{{0}, {2}}, SimConfig{OnTarget::Nothing, horizon});
  return sims;
}

TEST(EpisodeTime, PerEpisodeSolversAreChargedTheirOwnTime) {
  const Grid g = test::grid_of({"...."});
  const int horizon = 3, ms = 5;
  auto sims = batch(g, 4, horizon);
  PerEpisodeBatch policy([&] { return std::make_unique<SleepyPolicy>(ms); });
  const std::vector<uint64_t> seeds = {0, 1, 2, 3};
  const auto t0 = Clock::now();
  const auto metrics = run_episodes(sims, policy, seeds);
  const double elapsed = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  double sum = 0;
  for (const auto& m : metrics) {
    EXPECT_EQ(m.steps, horizon);
    EXPECT_GE(m.wall_ms, horizon * ms);  // its own sleeps
    sum += m.wall_ms;
  }
  // Charging each episode the batch's elapsed time would sum to about 4x that.
  EXPECT_LE(sum, elapsed);
}

TEST(EpisodeTime, SharedCallsAreSplitAmongTheirEpisodes) {
  const Grid g = test::grid_of({"...."});
  auto sims = batch(g, 4, 3);
  SharedPolicy policy;
  const std::vector<uint64_t> seeds = {0, 1, 2, 3};
  const auto t0 = Clock::now();
  const auto metrics = run_episodes(sims, policy, seeds);
  const double elapsed = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  double sum = 0;
  for (const auto& m : metrics) {
    EXPECT_GE(m.wall_ms, 3 * 4.0 / 4);  // a quarter of each of its three 4 ms calls
    sum += m.wall_ms;
  }
  EXPECT_LE(sum, elapsed);
}

}  // namespace
}  // namespace mapfw
