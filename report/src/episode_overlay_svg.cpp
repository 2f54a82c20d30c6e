#include <string>
#include <vector>

#include "episode_parts.hpp"
#include "mapfw/report/svg_plot.hpp"
#include "smil.hpp"

namespace mapfw::report {

namespace {

// Legend text size in cells: about 16 px when the map's width is the picture's longer side.
double font_size(const Grid& g) { return g.cols() / 48.0; }
constexpr double kLineHeight = 1.3;  // in font sizes

std::string score_text(const PredictionScore& s) {
  if (!s.predictions) return "no world predictions";
  return std::to_string(s.correct) + " / " + std::to_string(s.predictions) + " predictions correct (" +
         format_number(s.fraction()) + ")";
}

// A text shown only during step t of `steps` (discrete visibility, looping with the episode).
std::string step_visibility(int t, int steps, const std::string& dur) {
  if (steps <= 1) return "";
  const auto at = [&](int k) { return smil::units(static_cast<double>(k) / steps); };
  std::vector<std::string> values, key_times;
  if (t > 0) {
    values.emplace_back("hidden");
    key_times.emplace_back("0");
  }
  values.emplace_back("visible");
  key_times.push_back(at(t));
  if (t + 1 < steps) {
    values.emplace_back("hidden");
    key_times.push_back(at(t + 1));
  }
  std::string v, k;
  for (size_t i = 0; i < values.size(); ++i) {
    smil::add_value(v, i, values[i]);
    smil::add_value(k, i, key_times[i]);
  }
  return "<animate attributeName=\"visibility\" calcMode=\"discrete\" dur=\"" + dur + "\" keyTimes=\"" + k +
         "\" values=\"" + v + "\" repeatCount=\"indefinite\"/>";
}

}  // namespace

std::string prediction_layer_svg(const EpisodeTrace& trace, const TraceOverlay& overlay, const std::string& dur) {
  const Grid& g = trace.grid;
  const int agents = static_cast<int>(trace.goals.size());
  std::string svg = "<g class=\"overlay\" data-label=\"" + xml_escape(overlay.label) + "\" fill=\"none\">\n";
  for (int a = 0; a < agents; ++a) {
    // A step without a prediction parks the ring off the picture and draws no line
    // (one value list per attribute, no visibility list: a third less to store).
    std::string xs, ys, lines;
    bool any = false;
    for (size_t t = 0; t < overlay.frames.size(); ++t) {
      const auto& cells = overlay.frames[t].cells;
      const CellId v = a < static_cast<int>(cells.size()) ? cells[a] : kNoCell;
      if (v == kNoCell) {
        smil::add_value(xs, t, "-9");
        smil::add_value(ys, t, "-9");
        smil::add_value(lines, t, "M0 0");
        continue;
      }
      any = true;
      const Cell c = g.cell(v), from = g.cell(trace.positions[t][a]);
      smil::add_value(xs, t, std::to_string(c.col));
      smil::add_value(ys, t, std::to_string(c.row));
      char line[48];
      if (c.row == from.row && c.col == from.col) std::snprintf(line, sizeof line, "M0 0");  // a predicted wait: the ring alone
      else std::snprintf(line, sizeof line, "M%d %dl%d %d", from.col, from.row, c.col - from.col, c.row - from.row);
      smil::add_value(lines, t, line);
    }
    if (!any) continue;
    svg += "<g class=\"prediction\" data-agent=\"" + std::to_string(a) + "\" stroke=\"" + smil::agent_color(a) +
           "\"><path stroke-width=\"0.08\" d=\"M0 0\">" + smil::animate("d", lines, dur, true) +
           "</path><circle r=\"0.42\" stroke-width=\"0.1\" cx=\"-9\" cy=\"-9\">" + smil::animate("cx", xs, dur, true) +
           smil::animate("cy", ys, dur, true) + "</circle></g>\n";
  }
  return svg + "</g>\n";
}

double legend_height(const EpisodeTrace& trace) {
  if (trace.overlays.empty()) return 0;
  return font_size(trace.grid) * kLineHeight * (1 + 2 * static_cast<double>(trace.overlays.size())) + font_size(trace.grid) * 0.6;
}

std::string legend_svg(const EpisodeTrace& trace, const std::string& dur) {
  if (trace.overlays.empty()) return "";
  const Grid& g = trace.grid;
  const double f = font_size(g), line = f * kLineHeight;
  const auto u = [](double v) { return smil::units(v); };
  std::string svg = "<g class=\"legend\" font-family=\"sans-serif\" font-size=\"" + u(f) + "\" transform=\"translate(0 " +
                    std::to_string(g.rows()) + ")\">\n<rect width=\"" + std::to_string(g.cols()) + "\" height=\"" +
                    u(legend_height(trace)) + "\" fill=\"#fff\"/>\n";
  // Line 1: the symbols, left to right; x advances by an estimate of the text's width.
  double x = f * 0.5;
  const double y = line, mid = y - f * 0.35;
  const auto label = [&](const std::string& text) {
    svg += "<text x=\"" + u(x) + "\" y=\"" + u(y) + "\">" + xml_escape(text) + "</text>\n";
    x += (static_cast<double>(text.size()) * 0.55 + 1.2) * f;
  };
  svg += "<circle cx=\"" + u(x + f * 0.4) + "\" cy=\"" + u(mid) + "\" r=\"" + u(f * 0.4) + "\" fill=\"#666\"/>\n";
  x += f * 1.1;
  label("agent");
  svg += "<rect x=\"" + u(x) + "\" y=\"" + u(mid - f * 0.25) + "\" width=\"" + u(f * 0.5) + "\" height=\"" + u(f * 0.5) +
         "\" fill=\"#666\"/>\n";
  x += f * 0.8;
  label("goal (same colour)");
  for (const auto& overlay : trace.overlays) {
    svg += "<line class=\"legend-prediction\" x1=\"" + u(x) + "\" y1=\"" + u(mid) + "\" x2=\"" + u(x + f * 1.2) +
           "\" y2=\"" + u(mid) + "\" stroke=\"#666\" stroke-width=\"" + u(f * 0.1) + "\"/><circle cx=\"" +
           u(x + f * 1.6) + "\" cy=\"" + u(mid) + "\" r=\"" + u(f * 0.45) + "\" fill=\"none\" stroke=\"#666\" stroke-width=\"" +
           u(f * 0.12) + "\"/>\n";
    x += f * 2.4;
    label(overlay.label);
  }
  // Per overlay: this step's score (one text per step, shown during its step) and the episode's.
  double row = y;
  for (const auto& overlay : trace.overlays) {
    row += line;
    const int steps = static_cast<int>(overlay.frames.size());
    svg += "<g class=\"step-scores\" data-label=\"" + xml_escape(overlay.label) + "\">\n";
    for (int t = 0; t < steps; ++t) {
      const PredictionScore s = score_frame(trace, overlay, t);
      const std::string text = "step " + std::to_string(t) + ": " +
                               (s.predictions ? score_text(s) : std::string("no world prediction at this step"));
      svg += "<text class=\"step-score\" data-step=\"" + std::to_string(t) + "\" data-correct=\"" + std::to_string(s.correct) +
             "\" data-predictions=\"" + std::to_string(s.predictions) + "\" x=\"" + u(f * 0.5) + "\" y=\"" + u(row) + "\"" +
             (steps > 1 && t > 0 ? " visibility=\"hidden\"" : "") + ">" + xml_escape(text) + step_visibility(t, steps, dur) +
             "</text>\n";
    }
    row += line;
    const PredictionScore total = score_overlay(trace, overlay);
    svg += "</g>\n<text class=\"episode-score\" data-correct=\"" + std::to_string(total.correct) + "\" data-predictions=\"" +
           std::to_string(total.predictions) + "\" x=\"" + u(f * 0.5) + "\" y=\"" + u(row) + "\">" +
           xml_escape("whole episode: " + score_text(total)) + "</text>\n";
  }
  return svg + "</g>\n";
}

}  // namespace mapfw::report
