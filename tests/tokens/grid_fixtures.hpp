#pragma once
// Small helpers for the tokens tests: grids from ASCII rows ('.' free, '#' obstacle).
#include <string>
#include <vector>

#include "mapfw/core/grid.hpp"

namespace mapfw::tokens::testing {

inline Grid grid_from_rows(const std::vector<std::string>& rows) {
  std::vector<uint8_t> free;
  for (const auto& r : rows)
    for (char c : r) free.push_back(c == '#' ? 0 : 1);
  return Grid(static_cast<int>(rows.size()), static_cast<int>(rows[0].size()), std::move(free));
}

}  // namespace mapfw::tokens::testing
