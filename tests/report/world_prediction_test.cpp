// Decoding the world model's prediction into each agent's next cell
// (report/world_prediction.hpp), on predictions whose answer is known.
#include <gtest/gtest.h>

#include <sstream>
#include <tuple>
#include <vector>

#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/model/policies.hpp"
#include "mapfw/report/world_prediction.hpp"
#include "mapfw/tokens/encoder.hpp"
#include "mapfw/tokens/vocab.hpp"

namespace mapfw::report {
namespace {

using namespace mapfw::tokens;

// World logits that put all their weight on the tokens of `next`: a world head
// that predicts this observation exactly.
std::vector<float> logits_of(std::span<const uint8_t> next) {
  std::vector<float> logits(static_cast<size_t>(kSeqLen) * kVocabSize, 0.0f);
  for (int p = 0; p < kSeqLen; ++p) logits[static_cast<size_t>(p) * kVocabSize + next[p]] = 10.0f;
  return logits;
}

// Logits whose only preference is `token` at the observer's newest history position.
std::vector<float> own_action_logits(Token token) {
  std::vector<float> logits(static_cast<size_t>(kSeqLen) * kVocabSize, 0.0f);
  logits[static_cast<size_t>(kOwnLastActionPos) * kVocabSize + token] = 5.0f;
  // Noise elsewhere must not matter: other positions, and logits outside the history slice.
  logits[static_cast<size_t>(kOwnLastActionPos) * kVocabSize + kTokGreedyBase] = 50.0f;
  logits[static_cast<size_t>(kWindowCentre) * kVocabSize + kTokActionBase] = 50.0f;
  return logits;
}

// The committed tiny checkpoint: a real world head to read.
eval::SolverOptions tiny_model() {
  eval::SolverOptions o;
  o.model_path = std::string(MAPFW_SOURCE_DIR) + "/models/tiny/model.mfw";
  return o;
}

Grid random_32_map() {
  return read_movingai_map(std::string(MAPFW_SHARED_DIR) + "/data/maps/movingai/random-32-32-10.map");
}

TEST(WorldPrediction, DecodesTheOwnNewestActionIntoACell) {
  // . . .
  // . @ #      the agent at (1, 1); an obstacle to its right
  // . . .
  std::istringstream map("type octile\nheight 3\nwidth 3\nmap\n...\n..@\n...\n");
  const Grid g = parse_movingai_map(map, "t.map");
  const CellId here = g.id(1, 1);
  EXPECT_EQ(decode_predicted_next_cell(g, here, own_action_logits(action_token(kWait))), here);
  EXPECT_EQ(decode_predicted_next_cell(g, here, own_action_logits(action_token(kUp))), g.id(0, 1));
  EXPECT_EQ(decode_predicted_next_cell(g, here, own_action_logits(action_token(kDown))), g.id(2, 1));
  EXPECT_EQ(decode_predicted_next_cell(g, here, own_action_logits(action_token(kLeft))), g.id(1, 0));
  // A move into the obstacle and `n` never appear in a real next observation: no cell.
  EXPECT_EQ(decode_predicted_next_cell(g, here, own_action_logits(action_token(kRight))), kNoCell);
  EXPECT_EQ(decode_predicted_next_cell(g, here, own_action_logits(kTokNoAction)), kNoCell);
  EXPECT_EQ(decode_predicted_next_cell(g, g.id(0, 0), own_action_logits(action_token(kUp))), kNoCell);  // off the map
  EXPECT_THROW(decode_predicted_next_cell(g, here, std::vector<float>(10, 0.0f)), std::invalid_argument);
}

TEST(WorldPrediction, AnExactPredictionOfTheNextObservationGivesTheRealNextCells) {
  // Agents that collide (two onto one cell, a swap) next to ones that move freely:
  // the reverted moves are waits in the next observation, and decoding must say so.
  const Grid g = Grid::empty(6, 6);
  Instance inst;
  inst.starts = {g.id(0, 0), g.id(0, 2), g.id(3, 3), g.id(3, 4), g.id(5, 0), g.id(2, 5)};
  inst.goals = {g.id(5, 5), g.id(4, 4), g.id(0, 5), g.id(1, 1), g.id(0, 0), g.id(1, 3)};
  Simulator sim(g, inst);
  ObservationEncoder encoder(g);
  encoder.reset(sim);
  const std::vector<Action> actions = {kRight, kLeft, kRight, kLeft, kUp, kUp};  // 0,1 meet at (0,1); 2,3 swap
  const std::vector<CellId> before = sim.positions();
  sim.step(actions);
  encoder.step(sim);
  std::vector<uint8_t> next(static_cast<size_t>(inst.size()) * kSeqLen);
  encoder.encode_all(next);
  int reverted = 0;
  for (int a = 0; a < inst.size(); ++a) {
    const auto row = std::span<const uint8_t>(next).subspan(static_cast<size_t>(a) * kSeqLen, kSeqLen);
    EXPECT_EQ(decode_predicted_next_cell(g, before[a], logits_of(row)), sim.positions()[a]) << "agent " << a;
    reverted += sim.positions()[a] == before[a];
  }
  EXPECT_GE(reverted, 2) << "the instance must exercise reverted moves";
}

TEST(WorldPrediction, ProbesOnlyPoliciesWithAWorldHead) {
  EXPECT_EQ(make_world_prediction_probe(*eval::make_solver("greedy", {})), nullptr);
  const eval::SolverOptions o = tiny_model();
  EXPECT_EQ(make_world_prediction_probe(*eval::make_solver("mapfw-fast", o)), nullptr);
  EXPECT_NE(make_world_prediction_probe(*eval::make_solver("mapfw-slow2", o)), nullptr);
  EXPECT_NE(make_world_prediction_probe(*eval::make_solver("mapfw-think2", o)), nullptr);
}

// Slow(2) runs the world head in phases 0 and 1 of its 3-step cycle, Thinking(2)
// in phase 0 of its 2-step cycle: a prediction for every agent exactly then.
TEST(WorldPrediction, ProbeFramesFollowTheModesCycles) {
  const Grid grid = random_32_map();
  const Instance inst = sample_instance(grid, 12, 3);
  const eval::SolverOptions o = tiny_model();
  SimConfig cfg;
  cfg.max_steps = 12;
  for (const auto& [solver, cycle, world_phases] : {std::tuple{"mapfw-slow2", 3, 2}, std::tuple{"mapfw-think2", 2, 1}}) {
    auto policy = eval::make_solver(solver, o);
    auto probe = make_world_prediction_probe(*policy);
    ASSERT_NE(probe, nullptr);
    const EpisodeTrace trace = record_episode(grid, inst, cfg, *policy, 3, {probe.get()});
    ASSERT_EQ(trace.overlays.size(), 1u);
    const auto& frames = trace.overlays[0].frames;
    ASSERT_EQ(static_cast<int>(frames.size()), trace.steps());
    int decoded = 0;
    for (int t = 0; t < trace.steps(); ++t) {
      EXPECT_EQ(frames[t].predictions, t % cycle < world_phases ? inst.size() : 0) << solver << " t=" << t;
      for (CellId v : frames[t].cells) {
        if (frames[t].predictions == 0) {
          EXPECT_EQ(v, kNoCell);
        }
        if (v == kNoCell) continue;
        ++decoded;
        EXPECT_TRUE(grid.is_free(v));
      }
      const PredictionScore s = score_frame(trace, trace.overlays[0], t);
      EXPECT_LE(s.correct, s.predictions);
    }
    EXPECT_GT(decoded, 0) << solver;
  }
}

// Records, per step, the argmax cell of the world logits and the cell named by the
// observation the policy decoded (Thinking acts on that one).
class ArgmaxAndDecodedProbe final : public StepProbe {
 public:
  std::string label() const override { return "test"; }
  ProbeFrame observe(const Simulator& sim, const BatchPolicy& policy, const std::vector<Action>&) override {
    const auto& model = dynamic_cast<const model::ModelPolicy&>(policy);
    ProbeFrame frame;
    frame.cells.assign(static_cast<size_t>(sim.num_agents()), kNoCell);
    std::vector<CellId> argmax(frame.cells);
    for (int a = 0; a < sim.num_agents(); ++a) {
      const auto logits = model.last_world_logits(0, a);
      if (logits.empty()) continue;
      ++frame.predictions;
      argmax[a] = decode_predicted_next_cell(sim.grid(), sim.positions()[a], logits);
      frame.cells[a] = cell_after_token(sim.grid(), sim.positions()[a], model.last_prediction(0, a)[kOwnLastActionPos]);
    }
    argmax_frames.push_back(std::move(argmax));
    return frame;
  }
  std::vector<std::vector<CellId>> argmax_frames;
};

// Thinking acts on the observation it decoded; with +sample that is a sample, and the
// overlay must show it, not the argmax. Without sampling both are the same.
TEST(WorldPrediction, ThinkingShowsTheObservationItActsOnAlsoWhenSampling) {
  const Grid grid = random_32_map();
  const Instance inst = sample_instance(grid, 16, 5);
  const eval::SolverOptions o = tiny_model();
  SimConfig cfg;
  cfg.max_steps = 24;
  for (const char* solver : {"mapfw-think2", "mapfw-think2+sample"}) {
    auto policy = eval::make_solver(solver, o);
    auto shown = make_world_prediction_probe(*policy);
    ArgmaxAndDecodedProbe reference;
    const EpisodeTrace trace = record_episode(grid, inst, cfg, *policy, 7, {shown.get(), &reference});
    ASSERT_EQ(trace.overlays.size(), 2u);
    int predictions = 0, sampled_away_from_argmax = 0;
    for (int t = 0; t < trace.steps(); ++t) {
      EXPECT_EQ(trace.overlays[0].frames[t].cells, trace.overlays[1].frames[t].cells) << solver << " t=" << t;
      predictions += trace.overlays[0].frames[t].predictions;
      for (size_t a = 0; a < reference.argmax_frames[t].size(); ++a)
        sampled_away_from_argmax += reference.argmax_frames[t][a] != trace.overlays[1].frames[t].cells[a];
    }
    EXPECT_GT(predictions, 0) << solver;
    if (std::string(solver).ends_with("+sample")) {
      EXPECT_GT(sampled_away_from_argmax, 0) << "the tiny model's samples should sometimes differ from its argmax";
    } else {
      EXPECT_EQ(sampled_away_from_argmax, 0);
    }
  }
}

}  // namespace
}  // namespace mapfw::report
