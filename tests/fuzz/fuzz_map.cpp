// MovingAI .map files (parse_movingai_map), then a write and re-read of what was accepted.
#include <sstream>

#include "fuzz_target.hpp"
#include "mapfw/core/map_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mapfw::fuzz::refusals_allowed([&] {
    std::istringstream in{std::string(mapfw::fuzz::text_of(data, size))};
    const mapfw::Grid grid = mapfw::parse_movingai_map(in, "fuzz.map");
    std::stringstream out;
    mapfw::write_movingai_map(grid, out);
    const mapfw::Grid again = mapfw::parse_movingai_map(out, "fuzz-rewritten.map");
    if (again.rows() != grid.rows() || again.cols() != grid.cols()) std::abort();  // an accepted map round-trips
  });
  return 0;
}
