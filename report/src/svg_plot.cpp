#include "mapfw/report/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mapfw::report {

namespace {

// 1, 2 or 5 times a power of ten, at least `raw`.
double nice_step(double raw) {
  if (raw <= 0) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw * 0.999) return m * p;
  return 10 * p;
}

// Tick labels with as many decimals as the step needs: 0.2, 50, 8000.
std::string tick_label(double v, double step) {
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// "x,y " with one decimal: a point of a path or polyline.
std::string xy(double x, double y) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.1f,%.1f ", x, y);
  return buf;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

}  // namespace

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out.push_back(c);
    }
  }
  return out;
}

std::string format_number(double v) {
  char buf[32];
  if (std::fabs(v) >= 100) std::snprintf(buf, sizeof buf, "%.1f", v);
  else std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::string series_color(size_t i) {
  // Okabe-Ito, which stays distinguishable for the common colour-vision deficiencies.
  static const char* kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"};
  constexpr size_t n = sizeof kPalette / sizeof kPalette[0];
  if (i < n) return kPalette[i];
  char buf[32];
  std::snprintf(buf, sizeof buf, "hsl(%d,65%%,45%%)", static_cast<int>((i - n) * 137 % 360));
  return buf;
}

namespace {
// Margins around the plot area (tick labels on the left) and the height of one legend row, shared
// by the legend's layout and the drawing.
constexpr double kLeft = 62, kRight = 12, kLegendRow = 14;
}  // namespace

bool geometric(const std::vector<double>& ticks) {
  std::vector<double> t = ticks;
  std::sort(t.begin(), t.end());
  if (t.size() < 3 || t.front() <= 0) return false;
  const double first = t[1] / t[0];
  if (first < 1.5) return false;
  for (size_t i = 2; i < t.size(); ++i)
    if (std::fabs(t[i] / t[i - 1] - first) > 0.1 * first) return false;
  return true;
}

namespace {
// A marker of series i at (x, y): circle, square, triangle, diamond, then again.
std::string marker(size_t i, double x, double y, const std::string& color) {
  const double r = 3.2;
  switch (i % 4) {
    case 0:
      return "<circle cx=\"" + num(x) + "\" cy=\"" + num(y) + "\" r=\"3\" fill=\"" + color + "\">";
    case 1:
      return "<rect x=\"" + num(x - r) + "\" y=\"" + num(y - r) + "\" width=\"" + num(2 * r) + "\" height=\"" + num(2 * r) +
             "\" fill=\"" + color + "\">";
    case 2:
      return "<polygon points=\"" + xy(x, y - r - 0.8) + xy(x - r, y + r) + xy(x + r, y + r) + "\" fill=\"" + color + "\">";
    default:
      return "<polygon points=\"" + xy(x, y - r - 0.6) + xy(x + r + 0.6, y) + xy(x, y + r + 0.6) + xy(x - r - 0.6, y) +
             "\" fill=\"" + color + "\">";
  }
}
const char* marker_end(size_t i) {
  switch (i % 4) {
    case 0: return "</circle>";
    case 1: return "</rect>";
    default: return "</polygon>";
  }
}
}  // namespace

LegendLayout legend_layout(const PlotSpec& spec) {
  const double pw = spec.width - kLeft - kRight;
  size_t longest = 0;
  for (const auto& s : spec.series) longest = std::max(longest, s.label.size());
  // An entry is the 16-unit swatch, a gap, and the label at about 6.2 units per character of
  // the 11-unit sans-serif text, then a gap to the next entry: as many columns as fit, at most 3,
  // so labels such as "mapfw-fast+sample+shield @e931fd04" do not run into each other.
  const double entry = 20 + 6.2 * static_cast<double>(longest) + 10;
  LegendLayout out;
  out.columns = static_cast<size_t>(std::clamp(std::floor(pw / entry), 1.0, 3.0));
  out.rows = std::max<size_t>(1, (spec.series.size() + out.columns - 1) / out.columns);
  out.column_width = pw / static_cast<double>(out.columns);
  return out;
}

std::string render_line_plot(const PlotSpec& spec) {
  const LegendLayout legend = legend_layout(spec);
  // spec.height is the picture with one legend row; each further row makes it taller, so the
  // plot area keeps its size however many series there are.
  const int height = spec.height + static_cast<int>(kLegendRow) * static_cast<int>(legend.rows - 1);
  const double left = kLeft, right = kRight, top = 28, bottom = 50 + kLegendRow * static_cast<double>(legend.rows);
  const double pw = spec.width - left - right, ph = height - top - bottom;
  double x_min = 0, x_max = 1;
  if (!spec.x_ticks.empty()) {
    x_min = *std::min_element(spec.x_ticks.begin(), spec.x_ticks.end());
    x_max = *std::max_element(spec.x_ticks.begin(), spec.x_ticks.end());
  }
  if (x_max <= x_min) x_max = x_min + 1;
  const bool log_x = spec.log_x && x_min > 0;
  double y_max = 1;
  if (!spec.unit_interval) {
    double hi = 0;
    for (const auto& s : spec.series)
      for (const auto& p : s.points) hi = std::max(hi, p.has_bounds ? p.hi : p.mean + p.ci95);
    const double step = nice_step(std::max(hi, 1e-9) / 5);
    y_max = std::max(step, std::ceil(hi / step) * step);
  }
  const double y_step = spec.unit_interval ? 0.2 : nice_step(y_max / 5);
  auto sx = [&](double x) {
    if (log_x) return left + std::log(x / x_min) / std::log(x_max / x_min) * pw;
    return left + (x - x_min) / (x_max - x_min) * pw;
  };
  // Series i is drawn dodge(i) units off its x, centred on the true position, so that equal lines
  // lie side by side instead of on top of each other.
  const size_t n_series = spec.series.size();
  auto dodge = [&](size_t i) { return n_series < 2 ? 0.0 : (static_cast<double>(i) - (n_series - 1) / 2.0) * 2.5; };
  auto band_hi = [](const PlotPoint& p) { return p.has_bounds ? p.hi : p.mean + p.ci95; };
  auto band_lo = [](const PlotPoint& p) { return p.has_bounds ? p.lo : p.mean - p.ci95; };
  auto sy = [&](double y) { return top + ph - std::clamp(y, 0.0, y_max) / y_max * ph; };

  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"" + xml_escape(spec.css_class) + "\"";
  for (const auto& [k, v] : spec.data) svg += " data-" + k + "=\"" + xml_escape(v) + "\"";
  svg += " width=\"" + std::to_string(spec.width) + "\" height=\"" + std::to_string(height) + "\" viewBox=\"0 0 " +
         std::to_string(spec.width) + " " + std::to_string(height) + "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  svg += "<title>" + xml_escape(spec.title) + "</title>\n";
  svg += "<rect x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  svg += "<text x=\"" + num(left + pw / 2) + "\" y=\"16\" text-anchor=\"middle\" font-size=\"13\" font-weight=\"bold\">" +
         xml_escape(spec.title) + "</text>\n";
  // Grid lines and tick labels.
  svg += "<g class=\"axes\" stroke=\"#ddd\">\n";
  for (double y = 0; y <= y_max * 1.0001; y += y_step) {
    svg += "<line x1=\"" + num(left) + "\" x2=\"" + num(left + pw) + "\" y1=\"" + num(sy(y)) + "\" y2=\"" + num(sy(y)) + "\"/>";
    svg += "<text stroke=\"none\" fill=\"#333\" x=\"" + num(left - 6) + "\" y=\"" + num(sy(y) + 4) + "\" text-anchor=\"end\">" +
           tick_label(y, y_step) + "</text>\n";
  }
  for (double x : spec.x_ticks) {
    char label[32];
    std::snprintf(label, sizeof label, "%g", x);
    svg += "<line x1=\"" + num(sx(x)) + "\" x2=\"" + num(sx(x)) + "\" y1=\"" + num(top) + "\" y2=\"" + num(top + ph) + "\"/>";
    svg += "<text stroke=\"none\" fill=\"#333\" x=\"" + num(sx(x)) + "\" y=\"" + num(top + ph + 14) + "\" text-anchor=\"middle\">" +
           label + "</text>\n";
  }
  svg += "</g>\n<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(pw) + "\" height=\"" + num(ph) +
         "\" fill=\"none\" stroke=\"#888\"/>\n";
  svg += "<text x=\"" + num(left + pw / 2) + "\" y=\"" + num(top + ph + 30) + "\" text-anchor=\"middle\">" +
         xml_escape(spec.x_label) + "</text>\n";
  svg += "<text transform=\"translate(14 " + num(top + ph / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         xml_escape(spec.y_label) + "</text>\n";
  // Bands first, then lines and points on top of every band.
  for (size_t i = 0; i < n_series; ++i) {
    const auto& s = spec.series[i];
    if (s.points.empty()) continue;
    std::string d = "M";
    for (const auto& p : s.points) d += xy(sx(p.x) + dodge(i), sy(band_hi(p)));
    for (auto it = s.points.rbegin(); it != s.points.rend(); ++it) {
      d.push_back('L');
      d += xy(sx(it->x) + dodge(i), sy(band_lo(*it)));
    }
    svg += "<path class=\"band\" data-solver=\"" + xml_escape(s.label) + "\" d=\"" + d + "Z\" fill=\"" + s.color +
           "\" fill-opacity=\"0.18\" stroke=\"none\"/>\n";
  }
  for (size_t i = 0; i < n_series; ++i) {
    const auto& s = spec.series[i];
    svg += "<g class=\"series\" data-solver=\"" + xml_escape(s.label) + "\">\n<polyline class=\"line\" fill=\"none\" stroke=\"" +
           s.color + "\" stroke-width=\"2\" points=\"";
    for (const auto& p : s.points) svg += xy(sx(p.x) + dodge(i), sy(p.mean));
    svg += "\"/>\n";
    for (const auto& p : s.points) {
      char tip[200];
      if (p.has_bounds)
        std::snprintf(tip, sizeof tip, "%s, %g agents: %s [%s, %s]", s.label.c_str(), p.x, format_number(p.mean).c_str(),
                      format_number(p.lo).c_str(), format_number(p.hi).c_str());
      else
        std::snprintf(tip, sizeof tip, "%s, %g agents: %s ± %s", s.label.c_str(), p.x, format_number(p.mean).c_str(),
                      format_number(p.ci95).c_str());
      svg += marker(i, sx(p.x) + dodge(i), sy(p.mean), s.color) + "<title>" + xml_escape(tip) + "</title>" + marker_end(i) + "\n";
    }
    svg += "</g>\n";
  }
  // Legend below the x label, in rows of legend.columns entries.
  for (size_t i = 0; i < spec.series.size(); ++i) {
    const double lx = left + static_cast<double>(i % legend.columns) * legend.column_width,
                 ly = top + ph + 44 + static_cast<double>(i / legend.columns) * kLegendRow;
    svg += "<g class=\"legend\"><line x1=\"" + num(lx) + "\" x2=\"" + num(lx + 16) + "\" y1=\"" + num(ly - 4) + "\" y2=\"" +
           num(ly - 4) + "\" stroke=\"" + spec.series[i].color + "\" stroke-width=\"3\"/>" +
           marker(i, lx + 8, ly - 4, spec.series[i].color) + marker_end(i) + "<text x=\"" + num(lx + 20) + "\" y=\"" +
           num(ly) + "\">" + xml_escape(spec.series[i].label) + "</text></g>\n";
  }
  return svg + "</svg>\n";
}

}  // namespace mapfw::report
