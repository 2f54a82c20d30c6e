#include "mapfw/osm/projection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "mapfw/core/comma_list.hpp"
#include "mapfw/core/errors.hpp"

namespace mapfw::osm {
namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

GeoBox GeoBox::intersection(const GeoBox& o) const {
  return {std::max(west, o.west), std::max(south, o.south), std::min(east, o.east), std::min(north, o.north)};
}

std::string GeoBox::to_string() const {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "%.7f,%.7f,%.7f,%.7f", west, south, east, north);
  return buffer;
}

GeoBox parse_geobox(const std::string& text, const std::string& field) {
  std::vector<std::string> parts;
  try {
    parts = split_comma_list(text, field);
  } catch (const std::invalid_argument& e) {
    throw InputError(field, 0, std::string(e.what()) + " (expected W,S,E,N in degrees)");
  }
  std::vector<double> values;
  for (const std::string& part : parts) {
    try {
      size_t used = 0;
      values.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw InputError(field, 0, "'" + part + "' is not a number (expected W,S,E,N in degrees)");
    }
  }
  if (values.size() != 4) throw InputError(field, 0, "expected 4 numbers W,S,E,N, got '" + text + "'");
  GeoBox box{values[0], values[1], values[2], values[3]};
  if (box.west < -180 || box.east > 180 || box.south < -85 || box.north > 85)
    throw InputError(field, 0, "'" + text + "' lies outside longitude -180..180 / latitude -85..85");
  if (!box.valid()) throw InputError(field, 0, "'" + text + "' is empty: need W < E and S < N");
  return box;
}

LocalProjection::LocalProjection(double lon0_deg, double lat0_deg) : lon0_deg_(lon0_deg), lat0_deg_(lat0_deg) {}

PointM LocalProjection::forward(double lon_deg, double lat_deg) const {
  const double lat = lat_deg * kDegToRad;
  const double dlon = (lon_deg - lon0_deg_) * kDegToRad;
  const double b = std::cos(lat) * std::sin(dlon);
  return {kEarthRadiusM * std::atanh(b),
          kEarthRadiusM * (std::atan2(std::tan(lat), std::cos(dlon)) - lat0_deg_ * kDegToRad)};
}

RectM inscribed_rect(const LocalProjection& p, const GeoBox& box) {
  const PointM sw = p.forward(box.west, box.south), se = p.forward(box.east, box.south);
  const PointM nw = p.forward(box.west, box.north), ne = p.forward(box.east, box.north);
  // Edges of constant latitude bow towards the pole in this projection, so the
  // middle of the southern edge lies north of its corners.
  const double mid_lon = 0.5 * (box.west + box.east);
  const PointM s_mid = p.forward(mid_lon, box.south), n_mid = p.forward(mid_lon, box.north);
  RectM r;
  r.min_x = std::max(sw.x, nw.x);
  r.max_x = std::min(se.x, ne.x);
  r.min_y = std::max({sw.y, se.y, s_mid.y});
  r.max_y = std::min({nw.y, ne.y, n_mid.y});
  return r;
}

}  // namespace mapfw::osm
