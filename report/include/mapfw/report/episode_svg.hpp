#pragma once
// An episode as an animated SVG (SMIL: no script, opens in any browser) or as an
// HTML page around the same SVG with play/pause and a step slider. Agents are
// discs, goals small squares in the agent's colour, and each agent's path so far
// a line that grows with it. Overlays (episode_trace.hpp, predicted next
// positions) are hollow rings on the predicted cell with a thin line from the
// agent's cell, one frame per step; a legend strip under the map names them and
// shows each step's and the episode's count of correct predictions.
#include <string>

#include "mapfw/report/episode_trace.hpp"

namespace mapfw::report {

struct EpisodeSvgOptions {
  double seconds_per_step = 0.2;
  bool trails = true;
  int max_pixels = 768;  // the longer side of the picture
};

std::string render_episode_svg(const EpisodeTrace& trace, const EpisodeSvgOptions& options = {});
std::string render_episode_html(const EpisodeTrace& trace, const EpisodeSvgOptions& options = {});

}  // namespace mapfw::report
