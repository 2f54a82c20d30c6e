// The collision shield (+shield): the model's action logits become each agent's
// preferences in one PIBT step. Checked with a network whose logits the test
// sets, then with the real engine: no move is ever reverted or conflicting, and
// where the model's own choices do not conflict they are taken unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/policies.hpp"

using namespace mapfw;
using namespace mapfw::model;

namespace {

// Action logits chosen by the test (`preset`, agents x 5 over the whole batch)
// or, when none are preset, drawn at random at every call.
class PresetNetwork final : public Network {
 public:
  std::vector<float> preset;
  Rng rng{11};

  void fast(std::span<const uint8_t> tokens, std::span<float> logits) override { fill(logits); }
  void hybrid(std::span<const uint8_t> tokens, std::span<const float> sre, std::span<float> logits,
              std::span<float> world) override {
    fill(logits);
    std::fill(world.begin(), world.end(), 0.0f);
  }

 private:
  void fill(std::span<float> logits) {
    if (!preset.empty()) {
      ASSERT_EQ(preset.size(), logits.size());
      std::copy(preset.begin(), preset.end(), logits.begin());
      return;
    }
    for (float& x : logits) x = static_cast<float>(rng.uniform() * 6.0 - 3.0);
  }
};

// Empty when the joint move is valid: no wall, no vertex and no swap conflict.
std::string conflict(const Simulator& sim, const std::vector<Action>& actions) {
  const Config& now = sim.positions();
  Config next(now.size(), kNoCell);
  for (size_t i = 0; i < now.size(); ++i) {
    if (!sim.active(static_cast<int>(i))) continue;
    next[i] = sim.grid().move(now[i], actions[i]);
    if (next[i] == kNoCell) return "agent " + std::to_string(i) + " into a wall";
  }
  for (size_t i = 0; i < now.size(); ++i)
    for (size_t j = i + 1; j < now.size(); ++j) {
      if (next[i] == kNoCell || next[j] == kNoCell) continue;
      if (next[i] == next[j]) return "vertex conflict " + std::to_string(i) + "/" + std::to_string(j);
      if (next[i] == now[j] && next[j] == now[i] && now[i] != now[j])
        return "swap conflict " + std::to_string(i) + "/" + std::to_string(j);
    }
  return "";
}

// Random maps with their simulators (which keep a pointer to their grid: the
// grids' buffer is reserved once and moves with the struct).
struct Episodes {
  std::vector<Grid> grids;
  std::vector<Simulator> sims;
};

Episodes random_episodes(int count, int agents, int max_steps) {
  Episodes out;
  out.grids.reserve(count);
  for (int e = 0; e < count; ++e) {
    out.grids.push_back(generate_random_map({}, 40 + e).grid);
    out.sims.emplace_back(out.grids.back(), sample_instance(out.grids.back(), agents, 40 + e),
                          SimConfig{OnTarget::Nothing, max_steps});
  }
  return out;
}

struct BatchRun {
  long moves = 0, reverted = 0;
  std::string first_conflict;
};

// Runs `solver` over the episodes in lock-step; counts planned moves, the ones
// the simulator reverted, and notes the first conflicting joint move.
BatchRun run_batch(const std::string& solver, std::shared_ptr<Network> net, std::vector<Simulator>& sims, int steps) {
  auto policy = make_model_batch_policy(solver, std::move(net));
  std::vector<const Simulator*> ptrs;
  std::vector<uint64_t> seeds;
  std::vector<int> slots;
  for (size_t e = 0; e < sims.size(); ++e) {
    ptrs.push_back(&sims[e]);
    seeds.push_back(e);
    slots.push_back(static_cast<int>(e));
  }
  policy->reset(ptrs, seeds);
  std::vector<std::vector<Action>> actions(sims.size());
  BatchRun out;
  for (int t = 0; t < steps; ++t) {
    policy->act(ptrs, slots, actions);
    for (size_t e = 0; e < sims.size(); ++e) {
      const std::string c = conflict(sims[e], actions[e]);
      if (!c.empty() && out.first_conflict.empty()) out.first_conflict = "episode " + std::to_string(e) + ": " + c;
      const std::vector<Action> executed = sims[e].step(actions[e]);
      for (size_t i = 0; i < executed.size(); ++i) {
        out.moves += actions[e][i] != kWait;
        out.reverted += executed[i] != actions[e][i];
      }
    }
  }
  return out;
}

// One episode's encoder and shield read the distance cache its simulator carries (the runner hands
// the episodes of one map the same one): each holds it, and each goal's table exists once.
TEST(Shield, EncoderAndShieldReadTheSimulatorsDistanceCache) {
  const Grid grid = generate_random_map({}, 40).grid;
  const auto distances = std::make_shared<DistanceCache>(grid);
  const Simulator sim(grid, sample_instance(grid, 16, 40), SimConfig{OnTarget::Nothing, 32}, distances);
  auto policy = make_model_batch_policy("fast+shield", std::make_shared<PresetNetwork>());
  const Simulator* ptrs[] = {&sim};
  const uint64_t seeds[] = {1};
  const long before = distances.use_count();  // this test's and the simulator's
  policy->reset(ptrs, seeds);
  EXPECT_EQ(distances.use_count(), before + 2);  // + the encoder's, + the shield's
  EXPECT_EQ(distances->tables(), 16u);
}

TEST(Shield, NamesAreTheirOwn) {
  EXPECT_EQ(PolicySpec::parse("fast+shield").solver_name(), "mapfw-fast+shield");
  EXPECT_EQ(PolicySpec::parse("slow:2+sample+shield").solver_name(), "mapfw-slow2+sample+shield");
  EXPECT_EQ(PolicySpec::parse("mapfw-think3+shield").solver_name(), "mapfw-think3+shield");
  EXPECT_FALSE(PolicySpec::parse("fast").shield);
  EXPECT_THROW(PolicySpec::parse("fast+shields"), std::invalid_argument);
}

TEST(Shield, RandomPreferencesNeverCollideWhileUnshieldedOnesDo) {
  for (const char* mode : {"fast", "slow:2", "thinking:2+sample"}) {
    Episodes shielded = random_episodes(6, 56, 64);
    const BatchRun s = run_batch(std::string(mode) + "+shield", std::make_shared<PresetNetwork>(), shielded.sims, 60);
    EXPECT_EQ(s.first_conflict, "") << mode;
    EXPECT_EQ(s.reverted, 0) << mode;
    EXPECT_GT(s.moves, 6 * 60 * 56 / 4) << mode << ": the shielded agents do move";
    // The same logits without the shield: the test's scenes do have conflicts.
    Episodes plain = random_episodes(6, 56, 64);
    const BatchRun p = run_batch(mode, std::make_shared<PresetNetwork>(), plain.sims, 60);
    EXPECT_NE(p.first_conflict, "") << mode;
    EXPECT_GT(p.reverted, 0) << mode;
  }
}

TEST(Shield, ConflictFreeArgmaxActionsAreTakenExactly) {
  for (const char* solver : {"fast+shield", "slow:2+shield"}) {
    Episodes episodes = random_episodes(1, 40, 64);
    Simulator& sim = episodes.sims[0];
    auto net = std::make_shared<PresetNetwork>();
    auto policy = make_model_policy(solver, net);
    policy->reset(sim, 3);
    Rng rng(5);
    std::vector<Action> wanted(sim.num_agents()), actions;
    int moving = 0;
    for (int t = 0; t < 40; ++t) {
      // Random valid moves, each kept only when it conflicts with none chosen
      // before it (agents after it waiting), so the joint move is conflict-free.
      for (int i = 0; i < sim.num_agents(); ++i) {
        wanted[i] = kWait;
        const Action a = static_cast<Action>(rng.below(kNumActions));
        if (sim.grid().move(sim.positions()[i], a) == kNoCell) continue;
        std::vector<Action> trial(wanted.begin(), wanted.begin() + i);
        trial.push_back(a);
        trial.resize(sim.num_agents(), kWait);
        if (conflict(sim, trial).empty()) wanted[i] = a;
      }
      ASSERT_EQ(conflict(sim, wanted), "");
      net->preset.assign(wanted.size() * 5, 0.0f);
      for (size_t i = 0; i < wanted.size(); ++i) {
        for (int a = 0; a < 5; ++a) net->preset[i * 5 + a] = static_cast<float>(rng.uniform() * 2.0 - 1.0);
        net->preset[i * 5 + wanted[i]] = 2.0f;  // the argmax
      }
      policy->act(sim, actions);
      ASSERT_EQ(actions, wanted) << solver << " t " << t;
      moving += static_cast<int>(std::count_if(wanted.begin(), wanted.end(), [](Action a) { return a != kWait; }));
      sim.step(actions);
    }
    EXPECT_GT(moving, 40 * 10) << solver;
  }
}

TEST(Shield, RealEngineEpisodesHaveNoRevertedMoves) {
  auto engine = std::make_shared<Engine>(std::make_shared<const Weights>(random_weights(ModelConfig::preset("tiny"), 9)),
                                         EngineOptions{.threads = 1});
  Episodes episodes = random_episodes(2, 32, 16);
  const BatchRun s = run_batch("fast+shield", engine, episodes.sims, 12);
  EXPECT_EQ(s.first_conflict, "");
  EXPECT_EQ(s.reverted, 0);
  EXPECT_GT(s.moves, 0);
}

}  // namespace
