#pragma once
// MovingAI `.scen` files: `version 1` then one tab-separated line per agent:
// bucket, map file, width, height, start x, start y, goal x, goal y, optimal length
// (x = column, y = row).
#include <iosfwd>
#include <string>
#include <vector>

#include "mapfw/core/grid.hpp"

namespace mapfw {

struct ScenEntry {
  int bucket = 0;
  std::string map_file;
  int width = 0, height = 0;
  Cell start, goal;
  double optimal_length = 0.0;
};

std::vector<ScenEntry> parse_scen(std::istream& in, const std::string& source);
std::vector<ScenEntry> read_scen(const std::string& path);
void write_scen(const std::vector<ScenEntry>& entries, std::ostream& out);
void write_scen(const std::vector<ScenEntry>& entries, const std::string& path);

}  // namespace mapfw
