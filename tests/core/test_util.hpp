#pragma once
#include <string>
#include <vector>

#include "mapfw/core/map_io.hpp"

namespace mapfw::test {

// A map from ASCII rows ('.' free, '#' blocked), e.g. {"...", ".#."}.
inline Grid grid_of(const std::vector<std::string>& rows) {
  std::string text;
  for (const auto& r : rows) text += r + "\n";
  return parse_pogema_ascii(text, "test", "test").grid;
}

}  // namespace mapfw::test
