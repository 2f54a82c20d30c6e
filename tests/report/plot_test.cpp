#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "mapfw/core/metrics.hpp"
#include "mapfw/report/svg_plot.hpp"

namespace mapfw::report {
namespace {

std::vector<std::pair<double, double>> polyline_points(const std::string& svg) {
  const std::regex line("<polyline class=\"line\"[^>]*points=\"([^\"]*)\"");
  std::smatch m;
  std::vector<std::pair<double, double>> out;
  if (!std::regex_search(svg, m, line)) return out;
  std::stringstream ss(m[1].str());
  std::string pt;
  while (ss >> pt) {
    const size_t comma = pt.find(',');
    out.push_back({std::stod(pt.substr(0, comma)), std::stod(pt.substr(comma + 1))});
  }
  return out;
}

TEST(LinePlot, PlacesPointsOnTheAxesAndClipsBandsToTheRange) {
  PlotSpec spec;
  spec.title = "t";
  spec.unit_interval = true;
  spec.x_ticks = {8, 16, 32};
  spec.series.push_back({"a", series_color(0), {{8, 1.0, 0.2}, {16, 0.5, 0.1}, {32, 0.0, 0.3}}});
  const std::string svg = render_line_plot(spec);
  const auto pts = polyline_points(svg);
  ASSERT_EQ(pts.size(), 3u);
  // x is linear in agents, y linear in the rate: the middle point is at half height.
  const double top = pts[0].second, bottom = pts[2].second;
  EXPECT_LT(top, bottom);
  EXPECT_NEAR(pts[1].second, (top + bottom) / 2, 0.11);
  EXPECT_NEAR((pts[1].first - pts[0].first) * 2, pts[2].first - pts[1].first, 0.11);
  // The band of the first point would reach 1.2: it is clipped to the top of the plot.
  const std::regex band("<path class=\"band\"[^>]*d=\"M([0-9.]+),([0-9.]+) ");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, band));
  EXPECT_NEAR(std::stod(m[2].str()), top, 0.01);
  EXPECT_NE(svg.find("a, 16 agents: 0.500 ± 0.100"), std::string::npos);
}

TEST(LinePlot, ScalesTheYAxisToTheDataAndEscapesLabels) {
  PlotSpec spec;
  spec.title = "SoC <&>";
  spec.x_ticks = {1, 2};
  spec.series.push_back({"x\"y", series_color(1), {{1, 730, 20}, {2, 1990, 40}}});
  const std::string svg = render_line_plot(spec);
  EXPECT_NE(svg.find("SoC &lt;&amp;&gt;"), std::string::npos);
  EXPECT_NE(svg.find("data-solver=\"x&quot;y\""), std::string::npos);
  EXPECT_NE(svg.find(">2500</text>"), std::string::npos);  // 2030 rounds up to a 500 step
  EXPECT_EQ(svg.find(">3000</text>"), std::string::npos);
  EXPECT_NE(series_color(0), series_color(1));
  EXPECT_NE(series_color(7), series_color(8));
}


// The frame of the plot area: <rect x y width height fill="none">.
double plot_area_height(const std::string& svg) {
  const std::regex frame("<rect x=\"[0-9.]+\" y=\"[0-9.]+\" width=\"[0-9.]+\" height=\"([0-9.]+)\" fill=\"none\"");
  std::smatch m;
  return std::regex_search(svg, m, frame) ? std::stod(m[1].str()) : -1;
}

// Legend entries as (x, y) of their text, in series order.
std::vector<std::pair<double, double>> legend_text_positions(const std::string& svg) {
  const std::regex entry("<g class=\"legend\">.*?<text x=\"([0-9.]+)\" y=\"([0-9.]+)\">");
  std::vector<std::pair<double, double>> out;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), entry); it != std::sregex_iterator(); ++it)
    out.push_back({std::stod((*it)[1].str()), std::stod((*it)[2].str())});
  return out;
}

// A report comparing two checkpoints names each solver "NAME @HASH": 17 such labels on one plot
// ran into each other in three columns and squeezed the plot area to nothing.
TEST(LinePlot, LongLegendLabelsGetTheirOwnRowAndThePlotAreaKeepsItsSize) {
  auto spec_with = [](size_t n, const std::string& stem) {
    PlotSpec spec;
    spec.title = "random: success rate (CSR)";
    spec.unit_interval = true;
    spec.x_ticks = {8, 16, 32};
    for (size_t i = 0; i < n; ++i)
      spec.series.push_back({stem + std::to_string(i), series_color(i), {{8, 1.0, 0.0}, {16, 0.5, 0.1}, {32, 0.2, 0.1}}});
    return spec;
  };
  const std::string one = render_line_plot(spec_with(1, "pibt"));
  const std::string many_short = render_line_plot(spec_with(6, "s"));
  const std::string many_long = render_line_plot(spec_with(17, "mapfw-fast+sample+shield @e931fd04-"));

  EXPECT_EQ(legend_layout(spec_with(6, "s")).columns, 3u);  // short labels: three a row, as before
  const auto short_pos = legend_text_positions(many_short);
  ASSERT_EQ(short_pos.size(), 6u);
  EXPECT_EQ(short_pos[0].second, short_pos[2].second);
  EXPECT_LT(short_pos[2].second, short_pos[3].second);

  const auto long_pos = legend_text_positions(many_long);
  ASSERT_EQ(long_pos.size(), 17u);
  for (size_t i = 1; i < long_pos.size(); ++i) {
    // A 37-character label is about 230 units wide, more than half the 286-unit plot: one a row.
    EXPECT_EQ(long_pos[i].first, long_pos[0].first) << i;
    EXPECT_GT(long_pos[i].second, long_pos[i - 1].second) << i;
  }
  // The picture grows with the legend; the plot area does not shrink.
  EXPECT_GT(plot_area_height(one), 100);
  EXPECT_EQ(plot_area_height(many_long), plot_area_height(one));
  EXPECT_EQ(plot_area_height(many_short), plot_area_height(one));
  EXPECT_NE(many_long.find("height=\"484\""), std::string::npos);  // 260 + 16 further rows of 14
}

// CSR's interval is Wilson's: 7 of 8 episodes was 0.875 ± 0.245 (up to 1.12), now inside [0, 1].
TEST(Wilson, IntervalsStayInTheUnitIntervalAndAreNotEmptyAtTheEnds) {
  const Interval w = wilson_interval(0.875, 8);
  EXPECT_NEAR(w.lo, 0.529, 0.001);
  EXPECT_NEAR(w.hi, 0.978, 0.001);
  const Interval all = wilson_interval(1.0, 8);
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  EXPECT_NEAR(all.lo, 0.676, 0.001);
  const Interval none = wilson_interval(0.0, 20);
  EXPECT_DOUBLE_EQ(none.lo, 0.0);
  EXPECT_GT(none.hi, 0.1);
  EXPECT_DOUBLE_EQ(wilson_interval(0.5, 0).lo, 0.0);
  EXPECT_DOUBLE_EQ(wilson_interval(0.5, 0).hi, 1.0);
}

TEST(LinePlot, GeometricAgentCountsGetALogAxis) {
  EXPECT_TRUE(geometric({8, 16, 32, 64}));
  EXPECT_TRUE(geometric({64, 128, 192}) == false);  // 2 then 1.5: not one ratio
  EXPECT_FALSE(geometric({8, 16}));                 // two points say nothing
  EXPECT_FALSE(geometric({8, 16, 24, 32}));
  PlotSpec spec;
  spec.title = "t";
  spec.unit_interval = true;
  spec.log_x = true;
  spec.x_ticks = {8, 16, 32, 64};
  spec.series.push_back({"a", series_color(0), {{8, 1, 0}, {16, 1, 0}, {32, 1, 0}, {64, 1, 0}}});
  const auto pts = polyline_points(render_line_plot(spec));
  ASSERT_EQ(pts.size(), 4u);
  EXPECT_NEAR(pts[1].first - pts[0].first, pts[3].first - pts[2].first, 0.11);  // doublings evenly spaced
}

// Every solver at CSR 1.0: the lines are drawn side by side with their own markers, not on top of one another.
TEST(LinePlot, CoincidingLinesStayVisible) {
  PlotSpec spec;
  spec.title = "t";
  spec.unit_interval = true;
  spec.x_ticks = {8, 16};
  spec.series.push_back({"a", series_color(0), {{8, 1, 0}, {16, 1, 0}}});
  spec.series.push_back({"b", series_color(1), {{8, 1, 0}, {16, 1, 0}}});
  const std::string svg = render_line_plot(spec);
  const std::regex line("<polyline class=\"line\"[^>]*points=\"([0-9.]+),");
  std::vector<double> first_x;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), line); it != std::sregex_iterator(); ++it)
    first_x.push_back(std::stod((*it)[1].str()));
  ASSERT_EQ(first_x.size(), 2u);
  EXPECT_GE(std::fabs(first_x[0] - first_x[1]), 2.0);
  EXPECT_NE(svg.find("<circle"), std::string::npos);
  EXPECT_NE(svg.find("<rect x="), std::string::npos);  // b's markers are squares
}

// A band given as bounds (a Wilson interval) is drawn as given, and the tooltip says so.
TEST(LinePlot, BoundsBandsAreDrawnAsGiven) {
  PlotSpec spec;
  spec.title = "t";
  spec.unit_interval = true;
  spec.x_ticks = {8, 16};
  PlotPoint p{8, 0.875, 0.245, true, 0.529, 0.978};
  spec.series.push_back({"a", series_color(0), {p, {16, 0.5, 0.1}}});
  const std::string svg = render_line_plot(spec);
  EXPECT_NE(svg.find("a, 8 agents: 0.875 [0.529, 0.978]"), std::string::npos) << svg;
}

}  // namespace
}  // namespace mapfw::report
