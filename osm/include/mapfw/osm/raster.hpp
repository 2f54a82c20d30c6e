#pragma once
// Drawing projected features into a window of cells. A cell is covered by an
// area when its centre lies inside (even-odd rule over all rings, so holes of
// multipolygons stay out), and by a line when its centre lies within the
// buffer radius of the centreline (round caps and joins).
#include <cstdint>
#include <vector>

#include "mapfw/osm/features.hpp"

namespace mapfw::osm {

// Cell (row, col) of the window has its centre at
//   x = left_x + (col + 0.5) * resolution_m,  y = top_y - (row + 0.5) * resolution_m,
// so row 0 is the northern edge (SPEC §3: row 0 on top).
struct Window {
  double left_x = 0, top_y = 0, resolution_m = 1;
  int rows = 0, cols = 0;
  RectM rect() const { return {left_x, top_y - rows * resolution_m, left_x + cols * resolution_m, top_y}; }
};

class Raster {
 public:
  Raster(Window window, uint8_t background);
  const Window& window() const { return window_; }
  int rows() const { return window_.rows; }
  int cols() const { return window_.cols; }
  uint8_t at(int row, int col) const { return cells_[static_cast<size_t>(row) * window_.cols + col]; }
  std::vector<uint8_t>& cells() { return cells_; }
  const std::vector<uint8_t>& cells() const { return cells_; }

  void fill_polygon(const Feature& area, uint8_t value);
  void fill_buffered_line(const Feature& line, double radius_m, uint8_t value);

 private:
  // Sets the cells of `row` whose centre x lies in [x_lo, x_hi].
  void fill_span(int row, double x_lo, double x_hi, uint8_t value);
  Window window_;
  std::vector<uint8_t> cells_;
};

// The radius a line is drawn with: half its width, but never thinner than the
// cell size demands. A free line gets at least half a cell diagonal, so it
// covers every cell the centreline crosses and stays 4-connected (the
// "all touched" rule of the authors' release); a blocking line gets at least
// half a cell, which leaves no diagonal gap a 4-connected agent could pass.
double draw_radius_m(const Feature& line, double resolution_m);

}  // namespace mapfw::osm
