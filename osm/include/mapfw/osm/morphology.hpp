#pragma once
// Clean-up of a raster after drawing. Masks are row-major, 1 = free, 0 = blocked.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mapfw::osm {

struct Mask {
  int rows = 0, cols = 0;
  std::vector<uint8_t> cells;
  uint8_t& at(int r, int c) { return cells[static_cast<size_t>(r) * cols + c]; }
  uint8_t at(int r, int c) const { return cells[static_cast<size_t>(r) * cols + c]; }
};

// Opening of the free space by a k x k square: a free cell stays free only when
// some all-free k x k square covers it. Removes free gaps narrower than k cells
// (slits between buildings that no robot fits through). k <= 1 does nothing.
void open_free(Mask& mask, int k);
// The same on the obstacles: removes obstacle slivers thinner than k cells
// (a fence drawn too thin to matter, a noisy building edge).
void open_blocked(Mask& mask, int k);
// Flips 4-connected components of `value` with fewer than `min_cells` cells to the
// other value, except components touching the border (they may continue outside).
// Components come from core's Grid, like every other connectivity question.
void remove_small_components(Mask& mask, uint8_t value, int min_cells);
// `passes` rounds of a 3x3 majority filter: smooths ragged boundaries.
void majority_smooth(Mask& mask, int passes);

}  // namespace mapfw::osm
