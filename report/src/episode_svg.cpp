#include "mapfw/report/episode_svg.hpp"

#include <algorithm>
#include <cstdio>

#include "episode_parts.hpp"
#include "mapfw/report/svg_plot.hpp"
#include "smil.hpp"

namespace mapfw::report {

namespace {

using smil::add_value;
using smil::agent_color;
using smil::animate;

// Obstacles as one path of horizontal runs: far smaller than a rect per cell.
std::string obstacle_path(const Grid& g) {
  std::string d;
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols();) {
      if (g.is_free(r, c)) {
        ++c;
        continue;
      }
      int e = c;
      while (e < g.cols() && !g.is_free(r, e)) ++e;
      char run[64];
      std::snprintf(run, sizeof run, "M%d %dh%dv1h-%dz", c, r, e - c, e - c);
      d += run;
      c = e;
    }
  return d;
}

}  // namespace

std::string render_episode_svg(const EpisodeTrace& trace, const EpisodeSvgOptions& options) {
  const Grid& g = trace.grid;
  const int agents = static_cast<int>(trace.goals.size());
  const int steps = std::max(1, trace.steps());
  const double scale = static_cast<double>(options.max_pixels) / std::max(g.rows(), g.cols());
  const double height = g.rows() + legend_height(trace);  // the map, then the legend strip (if any)
  char dur_buf[32];
  std::snprintf(dur_buf, sizeof dur_buf, "%.3fs", steps * options.seconds_per_step);
  const std::string dur = dur_buf;
  char head[512];
  std::snprintf(head, sizeof head,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"episode\" data-agents=\"%d\" data-steps=\"%d\" "
                "width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %s\">\n",
                agents, trace.steps(), static_cast<int>(g.cols() * scale), static_cast<int>(height * scale), g.cols(),
                smil::units(height).c_str());
  std::string svg = head;
  svg += "<title>" + xml_escape(trace.solver + " on " + trace.map_name + ", " + std::to_string(agents) + " agents, " +
                                std::to_string(trace.steps()) + " steps, CSR " + format_number(trace.metrics.csr) +
                                ", ISR " + format_number(trace.metrics.isr)) +
         "</title>\n";
  svg += "<rect width=\"" + std::to_string(g.cols()) + "\" height=\"" + std::to_string(g.rows()) + "\" fill=\"#fafafa\"/>\n";
  svg += "<path class=\"obstacles\" fill=\"#444\" d=\"" + obstacle_path(g) + "\"/>\n";
  // Cell centres are at +0.5: shift once so every coordinate below is an integer.
  svg += "<g transform=\"translate(0.5 0.5)\">\n<g class=\"goals\">\n";
  for (int a = 0; a < agents; ++a) {
    const Cell c = g.cell(trace.goals[a]);
    svg += "<rect x=\"" + std::to_string(c.col) + "\" y=\"" + std::to_string(c.row) +
           "\" width=\"0.5\" height=\"0.5\" transform=\"translate(-0.25 -0.25)\" fill=\"" + agent_color(a) + "\"/>\n";
  }
  svg += "</g>\n";
  if (options.trails) {
    // A polyline through the cells visited, revealed as the agent walks: the
    // dash offset at step t is the path length still ahead.
    svg += "<g class=\"trails\" fill=\"none\" stroke-width=\"0.15\" stroke-opacity=\"0.55\">\n";
    for (int a = 0; a < agents; ++a) {
      std::string points;
      std::vector<int> walked(1, 0);
      CellId last = trace.positions[0][a];
      int length = 0;
      points = std::to_string(g.cell(last).col) + "," + std::to_string(g.cell(last).row);
      for (size_t t = 1; t < trace.positions.size(); ++t) {
        const CellId v = trace.positions[t][a];
        if (v != last) {
          ++length;
          char point[32];
          std::snprintf(point, sizeof point, " %d,%d", g.cell(v).col, g.cell(v).row);
          points += point;
          last = v;
        }
        walked.push_back(length);
      }
      if (length == 0) continue;
      std::string offsets;
      for (size_t t = 0; t < walked.size(); ++t) add_value(offsets, t, std::to_string(length - walked[t]));
      svg += "<polyline stroke=\"" + agent_color(a) + "\" points=\"" + points + "\" stroke-dasharray=\"" +
             std::to_string(length) + " " + std::to_string(length) + "\">" + animate("stroke-dashoffset", offsets, dur) +
             "</polyline>\n";
    }
    svg += "</g>\n";
  }
  for (const auto& overlay : trace.overlays) svg += prediction_layer_svg(trace, overlay, dur);
  svg += "<g class=\"agents\">\n";
  for (int a = 0; a < agents; ++a) {
    std::string xs, ys;
    for (size_t t = 0; t < trace.positions.size(); ++t) {
      const Cell c = g.cell(trace.positions[t][a]);
      add_value(xs, t, std::to_string(c.col));
      add_value(ys, t, std::to_string(c.row));
    }
    const Cell c0 = g.cell(trace.positions[0][a]);
    svg += "<circle class=\"agent\" cx=\"" + std::to_string(c0.col) + "\" cy=\"" + std::to_string(c0.row) +
           "\" r=\"0.36\" fill=\"" + agent_color(a) + "\">" + animate("cx", xs, dur) + animate("cy", ys, dur) + "</circle>\n";
  }
  svg += "</g>\n</g>\n" + legend_svg(trace, dur) + "</svg>\n";
  return svg;
}

std::string render_episode_html(const EpisodeTrace& trace, const EpisodeSvgOptions& options) {
  // The page drives the SVG's own SMIL clock (pauseAnimations / setCurrentTime),
  // so the HTML and the bare SVG show exactly the same animation.
  char script[1400];
  std::snprintf(script, sizeof script, R"(<script>
(function(){
  var svg=document.querySelector('svg.episode'), steps=%d, sps=%g;
  var slider=document.getElementById('step'), label=document.getElementById('label'), btn=document.getElementById('play');
  function show(){ var t=Math.min(steps, svg.getCurrentTime()/sps); slider.value=Math.floor(t %% (steps+1)); label.textContent='step '+slider.value+' / '+steps; }
  btn.onclick=function(){ if(svg.animationsPaused()){svg.unpauseAnimations();btn.textContent='pause';} else {svg.pauseAnimations();btn.textContent='play';} };
  slider.oninput=function(){ svg.pauseAnimations(); btn.textContent='play'; svg.setCurrentTime(slider.value*sps); show(); };
  setInterval(show, 100);
})();
</script>)",
                trace.steps(), options.seconds_per_step);
  std::string prediction_summary;
  for (const auto& overlay : trace.overlays) {
    const PredictionScore s = score_overlay(trace, overlay);
    prediction_summary += "<br><span class=\"episode-score\">" + xml_escape(overlay.label) + ": " + std::to_string(s.correct) +
                          " / " + std::to_string(s.predictions) + " correct (" + format_number(s.fraction()) + ")</span>";
  }
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
         xml_escape(trace.solver + " on " + trace.map_name) +
         "</title><style>body{font-family:sans-serif;margin:16px}#bar{margin:8px 0}</style></head><body>\n<h1 style=\"font-size:18px\">" +
         xml_escape(trace.solver + " on " + trace.map_name) + "</h1>\n<p>" + std::to_string(trace.goals.size()) + " agents, " +
         std::to_string(trace.steps()) + " steps, CSR " + format_number(trace.metrics.csr) + ", ISR " +
         format_number(trace.metrics.isr) + ", SoC " + std::to_string(trace.metrics.soc) + ", makespan " +
         std::to_string(trace.metrics.makespan) + prediction_summary + "</p>\n<div id=\"bar\"><button id=\"play\">pause</button> <input id=\"step\" type=\"range\" min=\"0\" max=\"" +
         std::to_string(trace.steps()) + "\" value=\"0\" style=\"width:60%\"> <span id=\"label\"></span></div>\n" +
         render_episode_svg(trace, options) + script + "\n</body></html>\n";
}

}  // namespace mapfw::report
