#pragma once
// The parts of an episode SVG beyond agents, goals and trails (internal to
// episode_svg.cpp): the predicted-next-position layers and the legend strip
// under the map that names them and shows how many predictions came true.
#include <string>

#include "mapfw/report/episode_trace.hpp"

namespace mapfw::report {

// Per agent a hollow ring on its predicted next cell and a thin line from its
// cell to it, one discrete frame per step. Coordinates are cell indices (the
// caller shifts by half a cell).
std::string prediction_layer_svg(const EpisodeTrace& trace, const TraceOverlay& overlay, const std::string& dur);

// Height in user units (cells) of the legend strip: 0 without overlays.
double legend_height(const EpisodeTrace& trace);
// The strip itself, drawn from y = rows: the symbols, and per overlay the step's
// and the whole episode's count of correct predictions.
std::string legend_svg(const EpisodeTrace& trace, const std::string& dur);

}  // namespace mapfw::report
