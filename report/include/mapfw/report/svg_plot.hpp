#pragma once
// Line plots with 95% confidence bands as standalone SVG (no scripts, no
// external fonts), one line per series, x at the given ticks (agent counts).
#include <cstddef>
#include <string>
#include <vector>

namespace mapfw::report {

struct PlotPoint {
  double x = 0, mean = 0, ci95 = 0;  // the band is mean ± ci95, clipped to the y range ...
  bool has_bounds = false;           // ... or, when set, [lo, hi] (a Wilson interval of a rate)
  double lo = 0, hi = 0;
};

struct PlotSeries {
  std::string label;
  std::string color;  // any SVG colour
  std::vector<PlotPoint> points;  // sorted by x
};

struct PlotSpec {
  std::string title, x_label, y_label;
  std::string css_class = "plot";
  std::vector<std::pair<std::string, std::string>> data;  // extra data-* attributes of the <svg>
  std::vector<double> x_ticks;
  bool unit_interval = false;  // y from 0 to 1 (rates); otherwise 0 to a rounded-up maximum
  bool log_x = false;          // x on a log scale (agent counts that double: 8, 16, 32, 64)
  std::vector<PlotSeries> series;
  int width = 360, height = 260;
};

// Each series has its own marker shape and is drawn a few units apart from the others along x
// (a dodge), so lines that coincide (every solver at CSR 1) all stay visible.
std::string render_line_plot(const PlotSpec& spec);

// Whether agent counts grow geometrically (each about the same ratio of at least 1.5 over the one
// before, as in MAPF-GPT's configs: 8, 16, 32, 64), for which a log axis spaces them evenly.
bool geometric(const std::vector<double>& ticks);

// Where the legend goes below the plot: up to three entries a row, fewer when the longest label
// would run into the next entry (many solvers named "NAME @HASH" on one plot).
struct LegendLayout {
  size_t columns = 3, rows = 1;
  double column_width = 0;
};
LegendLayout legend_layout(const PlotSpec& spec);

// Colour of series i in every plot of a report (a colour-blind-safe palette, then hues).
std::string series_color(size_t i);
// XML text and attribute escaping.
std::string xml_escape(const std::string& s);
// "0.875", "1234.5", "12": short, fixed rules so tests can find the numbers.
std::string format_number(double v);

}  // namespace mapfw::report
