#pragma once
// Longitude/latitude to a local metric frame: a spherical transverse Mercator
// centred on the region. It is conformal (a square cell is square on the
// ground) and its scale error stays under 0.01 % within 60 km of the centre,
// far below a cell at any resolution we use. x grows east, y grows north.
#include <string>

namespace mapfw::osm {

struct GeoBox {
  double west = 0, south = 0, east = 0, north = 0;
  bool valid() const { return west < east && south < north; }
  bool intersects(const GeoBox& o) const {
    return west < o.east && o.west < east && south < o.north && o.south < north;
  }
  GeoBox intersection(const GeoBox& o) const;
  std::string to_string() const;  // "W,S,E,N"
};
// Parses "W,S,E,N" in degrees; throws InputError naming `field`.
GeoBox parse_geobox(const std::string& text, const std::string& field);

struct PointM {
  double x = 0, y = 0;
};

class LocalProjection {
 public:
  LocalProjection() = default;
  LocalProjection(double lon0_deg, double lat0_deg);
  PointM forward(double lon_deg, double lat_deg) const;
  double lon0() const { return lon0_deg_; }
  double lat0() const { return lat0_deg_; }
  static constexpr double kEarthRadiusM = 6371008.8;  // mean radius (IUGG)

 private:
  double lon0_deg_ = 0, lat0_deg_ = 0;
};

// Axis-aligned rectangle in projected metres.
struct RectM {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  double width() const { return max_x - min_x; }
  double height() const { return max_y - min_y; }
};
// The largest axis-aligned rectangle inside the projected outline of `box`
// (meridians converge, so the outline is not quite a rectangle).
RectM inscribed_rect(const LocalProjection& projection, const GeoBox& box);

}  // namespace mapfw::osm
