// `mapfw render` with the committed tiny checkpoint: MAPF-World Slow and Thinking
// draw the world model's predicted next positions, and the accuracy the command
// and the picture report is the one the markers show.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "cli_runner.hpp"

namespace {

const std::string kShared = MAPFW_SHARED_DIR;
const std::string kModel = std::string(MAPFW_SOURCE_DIR) + "/models/tiny/model.mfw";

std::vector<int> ints(const std::string& list) {
  std::vector<int> out;
  std::stringstream in(list);
  for (std::string v; std::getline(in, v, ';');) out.push_back(std::stoi(v));
  return out;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Cells {
  std::vector<int> x, y;  // one entry per frame
};

// Agents' cx/cy lists (steps + 1 values) and the prediction rings' (steps values), by agent.
std::map<int, Cells> agents_of(const std::string& svg) {
  std::map<int, Cells> out;
  const std::regex agent("<circle class=\"agent\"[^>]*><animate attributeName=\"cx\" dur=\"[^\"]*\" values=\"([^\"]*)\"[^>]*/>"
                         "<animate attributeName=\"cy\" dur=\"[^\"]*\" values=\"([^\"]*)\"");
  int a = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), agent); it != std::sregex_iterator(); ++it, ++a)
    out[a] = {ints((*it)[1]), ints((*it)[2])};
  return out;
}
std::map<int, Cells> rings_of(const std::string& svg) {
  std::map<int, Cells> out;
  const std::regex ring("<g class=\"prediction\" data-agent=\"(\\d+)\"[^>]*>.*?<circle[^>]*>"
                        "<animate attributeName=\"cx\"[^>]* values=\"([^\"]*)\"[^>]*/>"
                        "<animate attributeName=\"cy\"[^>]* values=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), ring); it != std::sregex_iterator(); ++it)
    out[std::stoi((*it)[1])] = {ints((*it)[2]), ints((*it)[3])};
  return out;
}

void check_predictions_match_markers(const std::string& solver, const std::string& ext) {
  const auto dir = mapfw::test::fresh_temp_dir("render-" + solver);
  const std::string out = (dir / ("episode" + ext)).string();
  const auto r = mapfw::test::run_mapfw("render --map " + kShared + "/data/maps/movingai/random-32-32-10.map --agents 16 "
                                        "--seed 2 --max-steps 24 --solver " + solver + " --model " + kModel + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string svg = slurp(out);
  const auto agents = agents_of(svg);
  const auto rings = rings_of(svg);
  ASSERT_EQ(agents.size(), 16u);
  ASSERT_FALSE(rings.empty()) << "no predicted markers drawn";
  const int steps = static_cast<int>(agents.at(0).x.size()) - 1;
  ASSERT_GT(steps, 0);

  // Each step's text: its counts equal the markers that sit on the agent's next cell.
  const std::regex step_score("data-step=\"(\\d+)\" data-correct=\"(\\d+)\" data-predictions=\"(\\d+)\"");
  int seen = 0, markers = 0, total_correct = 0, total_predictions = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), step_score); it != std::sregex_iterator(); ++it, ++seen) {
    const int t = std::stoi((*it)[1]), correct = std::stoi((*it)[2]), predictions = std::stoi((*it)[3]);
    ASSERT_EQ(t, seen);
    int on_next = 0, shown = 0;
    for (const auto& [a, ring] : rings) {
      ASSERT_EQ(static_cast<int>(ring.x.size()), steps);
      if (ring.x[t] == -9) continue;
      ++shown;
      on_next += ring.x[t] == agents.at(a).x[t + 1] && ring.y[t] == agents.at(a).y[t + 1];
    }
    EXPECT_EQ(correct, on_next) << solver << " step " << t;
    EXPECT_LE(shown, predictions) << solver << " step " << t;
    EXPECT_TRUE(predictions == 0 || predictions == 16) << "all agents predict in a world step, none otherwise";
    markers += shown;
    total_correct += correct;
    total_predictions += predictions;
  }
  EXPECT_EQ(seen, steps);
  EXPECT_GT(markers, 0);
  ASSERT_GT(total_predictions, 0);

  // The command's summary line: the same counts, an accuracy in [0, 1].
  const std::regex summary("predicted next position \\(world model\\): (\\d+) of (\\d+) correct \\(accuracy ([0-9.e+-]+)\\)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, summary)) << r.out;
  EXPECT_EQ(std::stoi(m[1]), total_correct);
  EXPECT_EQ(std::stoi(m[2]), total_predictions);
  const double accuracy = std::stod(m[3]);
  EXPECT_GE(accuracy, 0.0);
  EXPECT_LE(accuracy, 1.0);
  EXPECT_NEAR(accuracy, static_cast<double>(total_correct) / total_predictions, 1e-5);
  EXPECT_NE(svg.find("data-correct=\"" + std::to_string(total_correct) + "\" data-predictions=\"" +
                     std::to_string(total_predictions) + "\""),
            std::string::npos)
      << "the legend's whole-episode score";
}

TEST(RenderCli, SlowDrawsTheWorldModelsPredictedNextPositions) { check_predictions_match_markers("mapfw-slow2", ".svg"); }

TEST(RenderCli, ThinkingDrawsThemInTheHtmlPageToo) { check_predictions_match_markers("mapfw-think2", ".html"); }

TEST(RenderCli, FastHasNoWorldHeadAndDrawsNoPredictions) {
  const auto dir = mapfw::test::fresh_temp_dir("render-fast");
  const std::string out = (dir / "fast.svg").string();
  const auto r = mapfw::test::run_mapfw("render --map " + kShared + "/data/maps/movingai/random-32-32-10.map --agents 8 "
                                        "--max-steps 8 --solver mapfw-fast --model " + kModel + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("predicted next position"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(out).find("class=\"prediction\""), std::string::npos);
}

}  // namespace
