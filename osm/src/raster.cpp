#include "mapfw/osm/raster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mapfw::osm {
namespace {

struct Interval {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool empty() const { return lo > hi; }
  void intersect(double a, double b) {
    lo = std::max(lo, std::min(a, b));
    hi = std::min(hi, std::max(a, b));
  }
};

// x with lo <= a*x + b <= hi, intersected into `range`.
void constrain(Interval& range, double a, double b, double lo, double hi) {
  if (a == 0.0) {
    if (b < lo || b > hi) range = Interval{};
    return;
  }
  range.intersect((lo - b) / a, (hi - b) / a);
}

// The x-extent on the horizontal line y = yc of all points within r of segment AB.
// The buffered segment is convex, so it is the hull of the three convex pieces
// (two end discs and the band between them) that meet the line.
Interval capsule_row(PointM a, PointM b, double r, double yc) {
  Interval out;
  const auto disc = [&](PointM c) {
    const double dy = yc - c.y;
    if (std::abs(dy) > r) return;
    const double h = std::sqrt(r * r - dy * dy);
    out.lo = std::min(out.lo, c.x - h);
    out.hi = std::max(out.hi, c.x + h);
  };
  disc(a);
  disc(b);
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  if (len2 > 0) {
    const double len = std::sqrt(len2);
    Interval band{-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    // Projection onto AB within the segment: 0 <= (P-A).d <= |d|^2.
    constrain(band, dx, -a.x * dx + (yc - a.y) * dy, 0.0, len2);
    // Distance from the line AB at most r: |d x (P-A)| <= r|d|.
    constrain(band, -dy, dy * a.x + dx * (yc - a.y), -r * len, r * len);
    if (!band.empty()) {
      out.lo = std::min(out.lo, band.lo);
      out.hi = std::max(out.hi, band.hi);
    }
  }
  return out;
}

}  // namespace

Raster::Raster(Window window, uint8_t background)
    : window_(window), cells_(static_cast<size_t>(window.rows) * window.cols, background) {}

void Raster::fill_span(int row, double x_lo, double x_hi, uint8_t value) {
  const double res = window_.resolution_m;
  const int c0 = std::max(0, static_cast<int>(std::ceil((x_lo - window_.left_x) / res - 0.5)));
  const int c1 = std::min(window_.cols - 1, static_cast<int>(std::floor((x_hi - window_.left_x) / res - 0.5)));
  if (c0 > c1) return;
  std::fill(cells_.begin() + static_cast<ptrdiff_t>(row) * window_.cols + c0,
            cells_.begin() + static_cast<ptrdiff_t>(row) * window_.cols + c1 + 1, value);
}

// Rows whose centre y lies in [y_lo, y_hi], clamped to the window.
static std::pair<int, int> rows_between(const Window& w, double y_lo, double y_hi) {
  const int r0 = std::max(0, static_cast<int>(std::ceil((w.top_y - y_hi) / w.resolution_m - 0.5)));
  const int r1 = std::min(w.rows - 1, static_cast<int>(std::floor((w.top_y - y_lo) / w.resolution_m - 0.5)));
  return {r0, r1};
}

void Raster::fill_polygon(const Feature& area, uint8_t value) {
  const auto [r0, r1] = rows_between(window_, area.bounds.min_y, area.bounds.max_y);
  std::vector<double> crossings;
  for (int row = r0; row <= r1; ++row) {
    const double yc = window_.top_y - (row + 0.5) * window_.resolution_m;
    crossings.clear();
    uint32_t begin = 0;
    for (uint32_t end : area.ring_ends) {
      for (uint32_t i = begin; i < end; ++i) {
        const PointM& p = area.points[i];
        const PointM& q = area.points[i + 1 < end ? i + 1 : begin];  // closes the ring if the data did not
        if ((p.y > yc) != (q.y > yc)) crossings.push_back(p.x + (yc - p.y) * (q.x - p.x) / (q.y - p.y));
      }
      begin = end;
    }
    std::sort(crossings.begin(), crossings.end());
    // Even-odd: inside between the 1st and 2nd crossing, the 3rd and 4th, ...
    // A centre exactly on the right edge is outside, so touching polygons share no cell.
    for (size_t k = 0; k + 1 < crossings.size(); k += 2)
      fill_span(row, crossings[k], std::nextafter(crossings[k + 1], -1e300), value);
  }
}

void Raster::fill_buffered_line(const Feature& line, double r, uint8_t value) {
  const RectM box = window_.rect();
  for (size_t i = 0; i + 1 < line.points.size(); ++i) {
    const PointM a = line.points[i], b = line.points[i + 1];
    if (std::max(a.x, b.x) + r < box.min_x || std::min(a.x, b.x) - r > box.max_x ||
        std::max(a.y, b.y) + r < box.min_y || std::min(a.y, b.y) - r > box.max_y)
      continue;
    const auto [r0, r1] = rows_between(window_, std::min(a.y, b.y) - r, std::max(a.y, b.y) + r);
    for (int row = r0; row <= r1; ++row) {
      const Interval span = capsule_row(a, b, r, window_.top_y - (row + 0.5) * window_.resolution_m);
      if (!span.empty()) fill_span(row, span.lo, span.hi, value);
    }
  }
}

double draw_radius_m(const Feature& line, double resolution_m) {
  const double floor_cells = layer_is_free(line.layer) ? 0.7072 : 0.5;
  return std::max(0.5 * line.width_m, floor_cells * resolution_m);
}

}  // namespace mapfw::osm
