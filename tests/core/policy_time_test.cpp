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

// Four one-agent episodes on "....", run as one batch: their metrics, the wall time of the
// whole run, and the sum of the times charged to the episodes.
struct TimedBatch {
  std::vector<EpisodeMetrics> metrics;
  double elapsed_ms = 0, charged_ms = 0;
};

TimedBatch run_timed_batch(BatchPolicy& policy, int horizon) {
  const Grid g = test::grid_of({"...."});
  std::vector<Simulator> sims;
  for (int i = 0; i < 4; ++i) sims.emplace_back(g, Instance{{0}, {2}}, SimConfig{OnTarget::Nothing, horizon});
  const std::vector<uint64_t> seeds = {0, 1, 2, 3};
  TimedBatch run;
  const auto t0 = Clock::now();
  run.metrics = run_episodes(sims, policy, seeds);
  run.elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  for (const auto& m : run.metrics) run.charged_ms += m.wall_ms;
  return run;
}

TEST(EpisodeTime, PerEpisodeSolversAreChargedTheirOwnTime) {
  const int horizon = 3, ms = 5;
  PerEpisodeBatch policy([&] { return std::make_unique<SleepyPolicy>(ms); });
  const TimedBatch run = run_timed_batch(policy, horizon);
  for (const auto& m : run.metrics) {
    EXPECT_EQ(m.steps, horizon);
    EXPECT_GE(m.wall_ms, horizon * ms);  // its own sleeps
  }
  // Charging each episode the batch's elapsed time would sum to about 4x that.
  EXPECT_LE(run.charged_ms, run.elapsed_ms);
}

TEST(EpisodeTime, SharedCallsAreSplitAmongTheirEpisodes) {
  SharedPolicy policy;
  const TimedBatch run = run_timed_batch(policy, 3);
  for (const auto& m : run.metrics) EXPECT_GE(m.wall_ms, 3 * 4.0 / 4);  // a quarter of each of its three 4 ms calls
  EXPECT_LE(run.charged_ms, run.elapsed_ms);
}

}  // namespace
}  // namespace mapfw
