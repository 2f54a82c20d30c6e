// Fast / Slow(H) / Thinking(H) bookkeeping with a scripted network (which
// observation each step acts on, which tokens are replaced, when the world
// head runs), solver names, prediction decoding, and whole episodes on the
// real engine.
#include <gtest/gtest.h>

#include <memory>

#include "mapfw/core/simulator.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/policies.hpp"
#include "mapfw/model/prediction.hpp"
#include "mapfw/tokens/decoder.hpp"
#include "mapfw/tokens/encoder.hpp"
#include "mapfw/tokens/vocab.hpp"
#include "mapfw/tokens/world_targets.hpp"

using namespace mapfw;
using namespace mapfw::model;
namespace tk = mapfw::tokens;

namespace {

constexpr uint8_t kScriptedGreedy = tk::kTokGreedyBase + 15;  // '1111': never the real bits here
constexpr uint8_t kScriptedCost = 7;                          // cost-to-go value -13 everywhere

// Records every call; answers "wait" from the fast head and a world prediction
// whose argmax is kScriptedGreedy for greedy positions, kScriptedCost on the
// window, a zero move delta, goal value +3, and `w` in the history.
class ScriptedNetwork final : public Network {
 public:
  struct Call {
    bool world;
    std::vector<uint8_t> tokens;
  };
  std::vector<Call> calls;
  std::vector<float> action_bias = {3, 0, 0, 0, 0};

  void fast(std::span<const uint8_t> tokens, std::span<float> logits) override {
    calls.push_back({false, {tokens.begin(), tokens.end()}});
    fill_actions(logits);
  }
  void hybrid(std::span<const uint8_t> tokens, std::span<const float> sre, std::span<float> logits,
              std::span<float> world) override {
    calls.push_back({true, {tokens.begin(), tokens.end()}});
    EXPECT_EQ(sre.size(), tokens.size() * 3);
    fill_actions(logits);
    std::fill(world.begin(), world.end(), 0.0f);
    for (size_t row = 0; row < tokens.size() / 256; ++row)
      for (int p = 0; p < 256; ++p) {
        float* l = world.data() + (row * 256 + p) * 67;
        switch (tk::layout_region(p)) {
          case tk::Region::CostToGo: l[kScriptedCost] = 5; break;
          case tk::Region::Position: l[2] = 5; break;  // delta 0
          case tk::Region::Goal: l[tk::value_token(3)] = 5; break;
          case tk::Region::History: l[tk::action_token(0)] = 5; break;
          case tk::Region::Greedy: l[kScriptedGreedy] = 5; break;
          default: break;
        }
      }
  }

 private:
  void fill_actions(std::span<float> logits) {
    for (size_t i = 0; i < logits.size(); ++i) logits[i] = action_bias[i % 5];
  }
};

// Three agents close together on an open 9x9 map, goals far away so that no
// one is done within the scripted steps.
Simulator make_sim(const Grid& grid) {
  Instance inst;
  inst.starts = {grid.id(4, 4), grid.id(4, 5), grid.id(5, 4)};
  inst.goals = {grid.id(0, 0), grid.id(8, 8), grid.id(0, 8)};
  return Simulator(grid, inst, SimConfig{OnTarget::Nothing, 32});
}

std::vector<uint8_t> real_observations(const Simulator& sim, tk::ObservationEncoder& enc) {
  std::vector<uint8_t> out(static_cast<size_t>(sim.num_agents()) * 256);
  enc.encode_all(out);
  return out;
}

struct Step {
  bool world;                 // the network call was hybrid
  std::vector<uint8_t> input; // the tokens it got
  std::vector<uint8_t> real;  // the real observations of that step
};

// Runs `steps` steps of `solver` against the scripted network, with an
// independent encoder beside it for the real observations.
std::vector<Step> script(const std::string& solver, int steps) {
  const Grid grid = Grid::empty(9, 9);
  Simulator sim = make_sim(grid);
  auto net = std::make_shared<ScriptedNetwork>();
  auto policy = make_model_policy(solver, net);
  tk::ObservationEncoder enc(grid);
  enc.reset(sim);
  policy->reset(sim, 1);
  std::vector<Step> out;
  std::vector<Action> actions(sim.num_agents());
  for (int t = 0; t < steps; ++t) {
    policy->act(sim, actions);
    EXPECT_EQ(net->calls.size(), static_cast<size_t>(t + 1)) << "one network call per step";
    out.push_back({net->calls.back().world, net->calls.back().tokens, real_observations(sim, enc)});
    for (Action a : actions) EXPECT_EQ(a, kWait);  // the scripted fast head says wait
    sim.step(actions);
    enc.step(sim);
  }
  return out;
}

// Positions where two observation batches differ.
std::vector<int> diff_positions(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  std::vector<int> d;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) d.push_back(static_cast<int>(i));
  return d;
}

// The greedy positions of the neighbour slots present in a batch of observations.
std::vector<int> neighbour_greedy_positions(const std::vector<uint8_t>& obs) {
  std::vector<int> d;
  for (size_t row = 0; row < obs.size() / 256; ++row)
    for (int slot = 1; slot < tk::kMaxAgents; ++slot)
      if (obs[row * 256 + tk::block_pos(slot, 0)] != tk::kTokPad)
        d.push_back(static_cast<int>(row * 256 + tk::block_pos(slot, tk::kOffGreedy)));
  return d;
}

}  // namespace

TEST(PolicySpec, NamesRoundTripAndBadNamesAreRejected) {
  EXPECT_EQ(PolicySpec::parse("fast").solver_name(), "mapfw-fast");
  EXPECT_EQ(PolicySpec::parse("mapfw-fast").solver_name(), "mapfw-fast");
  EXPECT_EQ(PolicySpec::parse("slow").solver_name(), "mapfw-slow2");
  EXPECT_EQ(PolicySpec::parse("slow:3").solver_name(), "mapfw-slow3");
  EXPECT_EQ(PolicySpec::parse("thinking:4+sample").solver_name(), "mapfw-think4+sample");
  EXPECT_EQ(PolicySpec::parse("mapfw-think2+sample").solver_name(), "mapfw-think2+sample");
  EXPECT_EQ(PolicySpec::parse("mapfw-slow2+sample+argmax").sample, false);
  for (const char* bad : {"pibt", "fast:2", "slow:0", "slow:", "slow:x", "slow2+greedy", "thinking:999"}) {
    EXPECT_THROW(PolicySpec::parse(bad), std::invalid_argument) << bad;
    EXPECT_FALSE(is_model_solver(bad)) << bad;
  }
  EXPECT_TRUE(is_model_solver("mapfw-slow2"));
}

TEST(ModelPolicyScript, FastAlwaysActsOnTheRealObservation) {
  const auto steps = script("fast", 3);
  for (const Step& s : steps) {
    EXPECT_FALSE(s.world);
    EXPECT_EQ(s.input, s.real);
  }
}

TEST(ModelPolicyScript, Slow2InjectsPredictedNeighbourGreedyBitsForTwoStepsThenOnePlainStep) {
  const auto steps = script("slow:2", 4);
  // t=0 (phase 0): real observation, world head runs to predict t=1.
  EXPECT_TRUE(steps[0].world);
  EXPECT_EQ(steps[0].input, steps[0].real);
  // t=1, t=2 (phases 1, 2): exactly the neighbours' greedy tokens are replaced;
  // the world head runs at t=1 (feeding t=2) but not at t=2 (t=3 is plain).
  for (int t : {1, 2}) {
    const auto changed = diff_positions(steps[t].input, steps[t].real);
    const auto greedy = neighbour_greedy_positions(steps[t].real);
    ASSERT_FALSE(greedy.empty());
    for (int p : greedy) EXPECT_EQ(steps[t].input[p], kScriptedGreedy) << "t=" << t << " position " << p;
    for (int p : changed) EXPECT_NE(std::find(greedy.begin(), greedy.end(), p), greedy.end()) << "t=" << t << " changed " << p;
    EXPECT_FALSE(changed.empty());
    // The observer's own greedy bits (slot 0) are exact and never replaced.
    for (size_t row = 0; row < 3; ++row) {
      const size_t own = row * 256 + tk::block_pos(0, tk::kOffGreedy);
      EXPECT_EQ(steps[t].input[own], steps[t].real[own]);
    }
  }
  EXPECT_TRUE(steps[1].world);
  EXPECT_FALSE(steps[2].world);
  // t=3: a new cycle, the plain real observation again.
  EXPECT_TRUE(steps[3].world);
  EXPECT_EQ(steps[3].input, steps[3].real);
}

TEST(ModelPolicyScript, Thinking3ActsOnPredictedObservationsBetweenRealOnes) {
  const auto steps = script("thinking:3", 4);
  EXPECT_TRUE(steps[0].world);
  EXPECT_EQ(steps[0].input, steps[0].real);
  for (int t : {1, 2}) {
    EXPECT_NE(steps[t].input, steps[t].real) << t;
    for (size_t row = 0; row < 3; ++row) {
      const auto obs = std::span<const uint8_t>(steps[t].input).subspan(row * 256, 256);
      for (int p = 0; p < tk::kWindowCells; ++p) EXPECT_EQ(obs[p], kScriptedCost);
      EXPECT_EQ(obs[tk::block_pos(0, tk::kOffGoalRow)], tk::value_token(3));
      EXPECT_EQ(obs[tk::kOwnLastActionPos], tk::action_token(0));
      EXPECT_EQ(obs[tk::block_pos(0, tk::kOffGreedy)], kScriptedGreedy);
      // Slots keep their presence and their (zero-delta) positions.
      const auto real = std::span<const uint8_t>(steps[0].real).subspan(row * 256, 256);
      for (int slot = 0; slot < tk::kMaxAgents; ++slot) {
        EXPECT_EQ(obs[tk::block_pos(slot, 0)], real[tk::block_pos(slot, 0)]) << slot;
        EXPECT_EQ(obs[tk::block_pos(slot, 1)], real[tk::block_pos(slot, 1)]) << slot;
      }
      EXPECT_NO_THROW(tk::decode(obs));  // a valid observation
    }
  }
  EXPECT_TRUE(steps[1].world);   // predicts the observation of t=2
  EXPECT_FALSE(steps[2].world);  // t=3 is real again: nothing to predict
  EXPECT_TRUE(steps[3].world);
  EXPECT_EQ(steps[3].input, steps[3].real);
}

TEST(Prediction, PickIsArgmaxOrASeededSample) {
  const std::vector<float> logits = {0.0f, 2.0f, 2.0f, -1.0f};
  EXPECT_EQ(pick(logits, nullptr), 1);  // lowest index on ties
  Rng a(5), b(5);
  std::vector<int> counts(4, 0);
  for (int i = 0; i < 4000; ++i) {
    const int x = pick(logits, &a);
    EXPECT_EQ(x, pick(logits, &b));
    ++counts[x];
  }
  // softmax: 0.0619, 0.4576, 0.4576, 0.0228 (expected counts 248, 1831, 1831, 91; ~4 sd margins)
  EXPECT_NEAR(counts[0], 248, 60);
  EXPECT_NEAR(counts[1], 1831, 120);
  EXPECT_NEAR(counts[3], 91, 40);
}

// ---- the real engine -----------------------------------------------------------

namespace {
std::shared_ptr<Engine> tiny_engine() {
  static auto w = std::make_shared<const Weights>(random_weights(ModelConfig::tiny(), 21));
  return std::make_shared<Engine>(w, EngineOptions{.threads = 2});
}
}  // namespace

TEST(ModelPolicyEngine, BatchedEpisodesActAsIfRunAlone) {
  const Grid grid = Grid::empty(9, 9);
  auto engine = tiny_engine();
  for (const char* solver : {"fast", "slow:2", "thinking:2"}) {
    std::vector<Simulator> together = {make_sim(grid), make_sim(grid)};
    std::vector<uint64_t> seeds = {1, 2};
    // The second episode gets another instance so the rows differ.
    Instance other;
    other.starts = {grid.id(1, 1), grid.id(1, 2)};
    other.goals = {grid.id(7, 7), grid.id(7, 1)};
    together[1] = Simulator(grid, other, SimConfig{OnTarget::Nothing, 12});
    together[0] = Simulator(grid, make_sim(grid).instance(), SimConfig{OnTarget::Nothing, 12});
    auto batch = make_model_batch_policy(solver, engine);
    const auto metrics = run_episodes(together, *batch, seeds);
    ASSERT_EQ(metrics.size(), 2u);
    for (int i = 0; i < 2; ++i) {
      Simulator alone(grid, together[i].instance(), SimConfig{OnTarget::Nothing, 12});
      auto single = make_model_policy(solver, engine);
      const EpisodeMetrics m = run_episode(alone, *single, seeds[i]);
      EXPECT_EQ(alone.positions(), together[i].positions()) << solver << " episode " << i;
      EXPECT_EQ(m.steps, metrics[i].steps);
      EXPECT_EQ(m.soc, metrics[i].soc);
    }
  }
}

TEST(ModelPolicyEngine, SamplingIsReproducibleBySeed) {
  const Grid grid = Grid::empty(9, 9);
  auto engine = tiny_engine();
  auto run = [&](uint64_t seed) {
    Simulator sim(grid, make_sim(grid).instance(), SimConfig{OnTarget::Nothing, 16});
    auto p = make_model_policy("slow:2+sample", engine);
    run_episode(sim, *p, seed);
    return sim.positions();
  };
  EXPECT_EQ(run(3), run(3));
  // Random tiny weights give near-uniform preferences: other seeds move differently.
  bool differs = false;
  for (uint64_t s = 4; s < 8 && !differs; ++s) differs = run(s) != run(3);
  EXPECT_TRUE(differs);
}
