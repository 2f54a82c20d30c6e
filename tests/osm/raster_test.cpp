#include <gtest/gtest.h>

#include <cmath>

#include "mapfw/core/grid.hpp"
#include "mapfw/osm/raster.hpp"
#include "mapfw/osm/tile_stats.hpp"

using namespace mapfw::osm;

namespace {
Feature area(std::vector<std::vector<PointM>> rings) {
  Feature f;
  f.is_area = true;
  f.layer = Layer::BlockedArea;
  for (auto& ring : rings) {
    f.points.insert(f.points.end(), ring.begin(), ring.end());
    f.ring_ends.push_back(static_cast<uint32_t>(f.points.size()));
  }
  f.bounds = {1e300, 1e300, -1e300, -1e300};
  for (auto p : f.points) {
    f.bounds.min_x = std::min(f.bounds.min_x, p.x);
    f.bounds.min_y = std::min(f.bounds.min_y, p.y);
    f.bounds.max_x = std::max(f.bounds.max_x, p.x);
    f.bounds.max_y = std::max(f.bounds.max_y, p.y);
  }
  return f;
}
Feature line(Layer layer, double width, std::vector<PointM> pts) {
  Feature f = area({pts});
  f.is_area = false;
  f.ring_ends.clear();
  f.layer = layer;
  f.width_m = width;
  return f;
}
int count(const Raster& r, uint8_t v) {
  int n = 0;
  for (uint8_t c : r.cells()) n += c == v;
  return n;
}
mapfw::Grid to_grid(const Raster& r) { return mapfw::Grid(r.rows(), r.cols(), r.cells()); }
}  // namespace

TEST(OsmRaster, PolygonWithHoleUsesCellCentres) {
  // 20 x 20 m window at 1 m/cell; a 10 x 10 m square with a 4 x 4 m hole.
  Raster r(Window{0, 20, 1.0, 20, 20}, 1);
  r.fill_polygon(area({{{5, 5}, {15, 5}, {15, 15}, {5, 15}, {5, 5}}, {{8, 8}, {12, 8}, {12, 12}, {8, 12}, {8, 8}}}), 0);
  EXPECT_EQ(count(r, 0), 100 - 16);
  // Row 0 is north: y = 14.5 is row 5, x = 5.5 is col 5.
  EXPECT_EQ(r.at(5, 5), 0);
  EXPECT_EQ(r.at(4, 5), 1);
  EXPECT_EQ(r.at(9, 9), 1);  // inside the hole
}

TEST(OsmRaster, BufferedLineCoversCentresWithinRadius) {
  Raster r(Window{0, 20, 1.0, 20, 20}, 0);
  const Feature road = line(Layer::WalkableLine, 4.0, {{2, 10}, {18, 10}});
  r.fill_buffered_line(road, 2.0, 1);
  // Centres at y = 8.5 .. 11.5 (4 rows) between x = 0.5 .. 19.5 within 2 m of the segment.
  for (int row = 0; row < 20; ++row)
    for (int col = 0; col < 20; ++col) {
      const double x = col + 0.5, y = 20 - (row + 0.5);
      const double dx = x < 2 ? 2 - x : (x > 18 ? x - 18 : 0.0), dy = y - 10;
      EXPECT_EQ(r.at(row, col), std::hypot(dx, dy) <= 2.0 ? 1 : 0) << row << "," << col;
    }
}

TEST(OsmRaster, ThinFreeLineStaysFourConnected) {
  // A 2.5 m footway at 12 m per cell, at an awkward angle: still one 4-connected path.
  const double res = 12.0;
  Raster r(Window{0, 600, res, 50, 50}, 0);
  const Feature path = line(Layer::WalkableLine, 2.5, {{10, 20}, {590, 380}});
  r.fill_buffered_line(path, draw_radius_m(path, res), 1);
  const mapfw::Grid g = to_grid(r);
  EXPECT_GT(g.free_count(), 48);
  EXPECT_EQ(component_sizes(g).size(), 1u);
}

TEST(OsmRaster, ThinFenceLeavesNoDiagonalGap) {
  // A 0.2 m fence across the whole window at 1 m/cell splits the free space in two.
  Raster r(Window{0, 40, 1.0, 40, 40}, 1);
  const Feature fence = line(Layer::BlockedLine, 0.2, {{-1, 3}, {41, 31}});
  r.fill_buffered_line(fence, draw_radius_m(fence, 1.0), 0);
  EXPECT_EQ(component_sizes(to_grid(r)).size(), 2u);
}

TEST(OsmProjection, MetresMatchTheSphereNearTheCentre) {
  const LocalProjection p(24.94, 60.17);
  const PointM origin = p.forward(24.94, 60.17);
  EXPECT_NEAR(origin.x, 0.0, 1e-9);
  EXPECT_NEAR(origin.y, 0.0, 1e-9);
  const double deg = 3.14159265358979323846 / 180.0, R = LocalProjection::kEarthRadiusM;
  EXPECT_NEAR(p.forward(24.94, 60.18).y, R * 0.01 * deg, 0.01);                         // 1112 m north
  EXPECT_NEAR(p.forward(24.96, 60.17).x, R * 0.02 * deg * std::cos(60.17 * deg), 0.05);  // 555 m east
  // Conformal: the east-west and north-south scales agree 1 km away from the centre.
  const PointM e0 = p.forward(24.958, 60.17), e1 = p.forward(24.9581, 60.17);
  const PointM n0 = p.forward(24.958, 60.17), n1 = p.forward(24.958, 60.1701);
  const double sx = std::hypot(e1.x - e0.x, e1.y - e0.y) / (R * 0.0001 * deg * std::cos(60.17 * deg));
  const double sy = std::hypot(n1.x - n0.x, n1.y - n0.y) / (R * 0.0001 * deg);
  EXPECT_NEAR(sx / sy, 1.0, 1e-5);
}
