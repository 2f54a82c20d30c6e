#include <gtest/gtest.h>

#include <regex>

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

}  // namespace
}  // namespace mapfw::report
