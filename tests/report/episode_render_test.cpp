#include <gtest/gtest.h>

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
  std::vector<CellId> observe(const Simulator& sim, const BatchPolicy&, const std::vector<Action>& chosen) override {
    std::vector<CellId> out;
    for (int a = 0; a < sim.num_agents(); ++a) out.push_back(sim.grid().move(sim.positions()[a], chosen[a]));
    return out;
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
  ASSERT_EQ(trace.overlays[0].cells.size(), 8u);
  for (int t = 0; t < 8; ++t) EXPECT_EQ(trace.overlays[0].cells[t][0], trace.positions[t + 1][0]) << t;
  const std::string svg = render_episode_svg(trace);
  EXPECT_NE(svg.find("class=\"overlay\" data-label=\"intended cell\""), std::string::npos);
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
    for (size_t t = 0; t < trace.positions.size(); ++t)
      expected += (t ? ";" : "") + std::to_string(grid.cell(trace.positions[t][a]).col);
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
  const EpisodeTrace trace = record_episode(grid, inst, cfg, *policy, 0);
  const std::string svg = render_episode_svg(trace);
  EXPECT_LT(svg.size(), 3u << 20) << "steps " << trace.steps();
  EXPECT_EQ(trace.goals.size(), 256u);
}

}  // namespace
}  // namespace mapfw::report
