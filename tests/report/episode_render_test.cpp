#include <gtest/gtest.h>

#include <cstdio>
#include <regex>

#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/report/episode_svg.hpp"

namespace mapfw::report {
namespace {

const std::string kShared = MAPFW_SHARED_DIR;

// The cell each agent's chosen action leads to: what a world model would
// predict if it believed every move succeeds.
class IntendedCellProbe final : public StepProbe {
 public:
  std::string label() const override { return "intended cell"; }
  ProbeFrame observe(const Simulator& sim, const BatchPolicy&, const std::vector<Action>& chosen) override {
    ProbeFrame frame;
    for (int a = 0; a < sim.num_agents(); ++a) frame.cells.push_back(sim.grid().move(sim.positions()[a], chosen[a]));
    frame.predictions = sim.num_agents();
    return frame;
  }
};

TEST(EpisodeTrace, RecordsEveryStepFromTheStartsWithLegalMoves) {
  const Grid grid = read_movingai_map(kShared + "/data/maps/movingai/random-32-32-10.map");
  const Instance inst = sample_instance(grid, 24, 7);
  auto policy = eval::make_solver("greedy", {});
  SimConfig cfg;
  cfg.max_steps = 64;
  const EpisodeTrace trace = record_episode(grid, inst, cfg, *policy, 7);
  ASSERT_GE(trace.steps(), 1);
  EXPECT_EQ(trace.steps(), trace.metrics.steps);
  EXPECT_EQ(trace.positions.front(), inst.starts);
  EXPECT_EQ(trace.goals, inst.goals);
  for (int t = 0; t < trace.steps(); ++t)
    for (int a = 0; a < inst.size(); ++a)
      ASSERT_GE(grid.action_between(trace.positions[t][a], trace.positions[t + 1][a]), 0) << "t=" << t << " a=" << a;
  int on_goal = 0;
  for (int a = 0; a < inst.size(); ++a) on_goal += trace.positions.back()[a] == inst.goals[a];
  EXPECT_DOUBLE_EQ(trace.metrics.isr, static_cast<double>(on_goal) / inst.size());
}

TEST(EpisodeTrace, ProbesFillOneOverlayFramePerStep) {
  const Grid grid = Grid::empty(8, 8);
  Instance inst;
  inst.starts = {grid.id(0, 0)};
  inst.goals = {grid.id(5, 3)};
  auto policy = eval::make_solver("greedy", {});
  IntendedCellProbe probe;
  const EpisodeTrace trace = record_episode(grid, inst, {}, *policy, 0, {&probe});
  ASSERT_EQ(trace.steps(), 8);  // a lone agent walks its shortest path
  ASSERT_EQ(trace.overlays.size(), 1u);
  ASSERT_EQ(trace.overlays[0].frames.size(), 8u);
  for (int t = 0; t < 8; ++t) EXPECT_EQ(trace.overlays[0].frames[t].cells[0], trace.positions[t + 1][0]) << t;
  const PredictionScore total = score_overlay(trace, trace.overlays[0]);
  EXPECT_EQ(total.correct, 8);
  EXPECT_EQ(total.predictions, 8);
  const std::string svg = render_episode_svg(trace);
  EXPECT_NE(svg.find("class=\"overlay\" data-label=\"intended cell\""), std::string::npos);
}

TEST(EpisodeTrace, ScoresCountPredictionsThatNameNoCellAsWrong) {
  EpisodeTrace trace;
  trace.positions = {{1, 2, 3}, {1, 5, 4}};
  trace.overlays.push_back({"p", {ProbeFrame{{1, 6, kNoCell}, 3}}});
  const PredictionScore s = score_frame(trace, trace.overlays[0], 0);
  EXPECT_EQ(s.correct, 1);  // agent 0 stays and was predicted to; 1 went elsewhere; 2 named no cell
  EXPECT_EQ(s.predictions, 3);
  EXPECT_DOUBLE_EQ(s.fraction(), 1.0 / 3);
  EXPECT_DOUBLE_EQ(PredictionScore{}.fraction(), 0.0);
}

// The SVG of a prediction overlay: per agent a ring whose discrete cx/cy lists
// are the predicted cells (off the picture at -9 where there is none), a line
// from the agent's cell to it, a legend, and per step a text with the step's
// score that matches the frames.
TEST(EpisodeSvg, DrawsPredictionsWithALegendAndPerStepScores) {
  const Grid grid = Grid::empty(6, 6);
  Instance inst;
  inst.starts = {grid.id(0, 0), grid.id(5, 5)};
  inst.goals = {grid.id(0, 4), grid.id(5, 1)};
  auto policy = eval::make_solver("greedy", {});
  IntendedCellProbe probe;
  EpisodeTrace trace = record_episode(grid, inst, {}, *policy, 0, {&probe});
  ASSERT_EQ(trace.steps(), 4);  // both walk their straight shortest paths
  // Make step 1's prediction of agent 1 wrong, and step 2 a step without predictions.
  trace.overlays[0].frames[1].cells[1] = grid.id(4, 4);
  trace.overlays[0].frames[2] = {{kNoCell, kNoCell}, 0};
  const std::string svg = render_episode_svg(trace);

  const std::regex ring("<g class=\"prediction\" data-agent=\"(\\d+)\"[^>]*><path[^>]*><animate attributeName=\"d\" "
                        "calcMode=\"discrete\"[^>]* values=\"([^\"]*)\"[^>]*/></path><circle[^>]*>"
                        "<animate attributeName=\"cx\" calcMode=\"discrete\"[^>]* values=\"([^\"]*)\"");
  int rings = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), ring); it != std::sregex_iterator(); ++it, ++rings) {
    const int a = std::stoi((*it)[1]);
    std::string xs;
    for (int t = 0; t < 4; ++t) {
      const CellId v = trace.overlays[0].frames[t].cells[a];
      if (t) xs += ';';
      xs += v == kNoCell ? std::string("-9") : std::to_string(grid.cell(v).col);
    }
    EXPECT_EQ((*it)[3].str(), xs) << "agent " << a;
  }
  EXPECT_EQ(rings, 2);
  EXPECT_NE(svg.find("values=\"M0 0l1 0;M1 0l1 0;M0 0;"), std::string::npos) << "agent 0's predicted moves as lines";
  EXPECT_NE(svg.find("<g class=\"legend\""), std::string::npos);
  EXPECT_NE(svg.find(">intended cell</text>"), std::string::npos);
  for (int t = 0; t < 4; ++t) {
    const PredictionScore s = score_frame(trace, trace.overlays[0], t);
    const std::string tag = "data-step=\"" + std::to_string(t) + "\" data-correct=\"" + std::to_string(s.correct) +
                            "\" data-predictions=\"" + std::to_string(s.predictions) + "\"";
    EXPECT_NE(svg.find(tag), std::string::npos) << tag;
  }
  EXPECT_EQ(score_frame(trace, trace.overlays[0], 1).correct, 1);
  EXPECT_NE(svg.find("step 2: no world prediction at this step"), std::string::npos);
  EXPECT_NE(svg.find("keyTimes=\"0;0.25;0.5\" values=\"hidden;visible;hidden\""), std::string::npos) << "step 1 shows during its step";
  const PredictionScore total = score_overlay(trace, trace.overlays[0]);
  EXPECT_EQ(total.predictions, 6);
  EXPECT_EQ(total.correct, 5);
  EXPECT_NE(svg.find("whole episode: 5 / 6 predictions correct (0.833)"), std::string::npos);
  EXPECT_NE(render_episode_html(trace).find("intended cell: 5 / 6 correct (0.833)"), std::string::npos);
  // Without overlays there is neither a legend strip nor prediction markup.
  trace.overlays.clear();
  const std::string plain = render_episode_svg(trace);
  EXPECT_EQ(plain.find("class=\"legend\""), std::string::npos);
  EXPECT_NE(plain.find("viewBox=\"0 0 6 6\""), std::string::npos);
}

TEST(EpisodeSvg, AnimatesEveryAgentThroughItsRecordedCells) {
  const Grid grid = read_movingai_map(kShared + "/data/maps/movingai/random-32-32-10.map");
  const Instance inst = sample_instance(grid, 10, 1);
  auto policy = eval::make_solver("greedy", {});
  SimConfig cfg;
  cfg.max_steps = 40;
  const EpisodeTrace trace = record_episode(grid, inst, cfg, *policy, 1);
  const std::string svg = render_episode_svg(trace);
  const std::regex agent("<circle class=\"agent\"[^>]*><animate attributeName=\"cx\" dur=\"[^\"]*\" values=\"([^\"]*)\"");
  size_t a = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), agent); it != std::sregex_iterator(); ++it, ++a) {
    ASSERT_LT(a, trace.goals.size());
    std::string expected;
    for (size_t t = 0; t < trace.positions.size(); ++t) {
      if (t) expected += ';';
      expected += std::to_string(grid.cell(trace.positions[t][a]).col);
    }
    EXPECT_EQ((*it)[1].str(), expected) << "agent " << a;
  }
  EXPECT_EQ(a, trace.goals.size());
  const std::string html = render_episode_html(trace);
  EXPECT_NE(html.find(svg), std::string::npos);  // the page embeds the same animation
  EXPECT_NE(html.find("setCurrentTime"), std::string::npos);
}

TEST(EpisodeSvg, StaysSmallFor256AgentsOn64x64) {
  const Grid grid = read_movingai_map(kShared + "/data/maps/movingai/random-64-64-10.map");
  const Instance inst = sample_instance(grid, 256, 0);
  auto policy = eval::make_solver("greedy", {});
  SimConfig cfg;
  cfg.max_steps = 256;
  // A prediction for every agent at every step: more than Slow or Thinking make.
  IntendedCellProbe probe;
  const EpisodeTrace trace = record_episode(grid, inst, cfg, *policy, 0, {&probe});
  const std::string svg = render_episode_svg(trace);
  EXPECT_LT(svg.size(), 4u << 20) << "steps " << trace.steps();
  EpisodeTrace without = trace;
  without.overlays.clear();
  const size_t plain = render_episode_svg(without).size();
  EXPECT_LT(plain, 3u << 20) << "steps " << trace.steps();
  std::printf("256 agents, %d steps on 64x64: %zu KiB, %zu KiB with a prediction per agent and step\n", trace.steps(),
              plain / 1024, svg.size() / 1024);
  EXPECT_EQ(trace.goals.size(), 256u);
}

}  // namespace
}  // namespace mapfw::report
