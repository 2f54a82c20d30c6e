#include "mapfw/osm/tag_rules.hpp"

#include <cstdlib>
#include <cstring>
#include <string_view>

#include "mapfw/core/errors.hpp"

namespace mapfw::osm {
namespace {

bool one_of(const char* value, std::initializer_list<std::string_view> set) {
  if (value == nullptr) return false;
  for (std::string_view s : set)
    if (s == value) return true;
  return false;
}

// Highway classes that never become map content in either preset: not built, or not a way to walk on.
bool unused_highway(const char* highway) {
  return one_of(highway, {"abandoned", "construction", "proposed", "platform", "raceway", "razed", "disused"});
}

// Below ground or indoors: such a way does not change the surface a robot moves on.
bool off_surface(const TagView& tags) {
  const char* tunnel = tags.get("tunnel");
  if (tunnel != nullptr && std::strcmp(tunnel, "no") != 0 && std::strcmp(tunnel, "building_passage") != 0) return true;
  if (tags.has("indoor", "yes") || tags.has("location", "underground")) return true;
  const char* layer = tags.get("layer");
  return layer != nullptr && std::atoi(layer) < 0 && tags.get("bridge") == nullptr;
}

bool is_bridge(const TagView& tags) {
  const char* bridge = tags.get("bridge");
  return bridge != nullptr && std::strcmp(bridge, "no") != 0;
}

double class_default_width_m(std::string_view highway) {
  if (highway.ends_with("_link")) highway.remove_suffix(5);
  struct Entry { std::string_view name; double width; };
  static constexpr Entry table[] = {
      {"motorway", 12}, {"trunk", 10},        {"primary", 9},    {"secondary", 8}, {"tertiary", 7},
      {"residential", 6}, {"living_street", 5}, {"pedestrian", 5}, {"service", 4},   {"track", 3},
      {"footway", 2.5}, {"cycleway", 2.5},    {"path", 2},       {"steps", 1.5},
  };
  for (const auto& e : table)
    if (e.name == highway) return e.width;
  return 3.0;
}

std::optional<Layer> paper_area(const TagView& tags) {
  const char* building = tags.get("building");
  // A roof stands on pillars and leaves the ground below walkable.
  if (building != nullptr && !one_of(building, {"no", "roof"}) && !off_surface(tags)) return Layer::BlockedArea;
  if (one_of(tags.get("natural"), {"water", "wetland", "wood", "scrub", "cliff", "glacier", "reef"}))
    return Layer::BlockedArea;
  if (one_of(tags.get("landuse"), {"forest", "reservoir", "basin", "industrial", "railway", "military",
                                   "construction", "quarry", "landfill", "farmland", "orchard", "vineyard",
                                   "allotments", "greenhouse_horticulture", "plant_nursery"}))
    return Layer::BlockedArea;
  if (one_of(tags.get("waterway"), {"riverbank", "dock"})) return Layer::BlockedArea;
  if (tags.has("leisure", "swimming_pool")) return Layer::BlockedArea;
  if (one_of(tags.get("barrier"), {"wall", "fence", "hedge", "city_wall", "retaining_wall"}) &&
      tags.has("area", "yes"))
    return Layer::BlockedArea;

  const char* highway = tags.get("highway");
  if (tags.get("area:highway") != nullptr) return Layer::WalkableArea;
  if (one_of(highway, {"pedestrian", "footway", "living_street", "service", "path", "cycleway", "platform"}) &&
      tags.has("area", "yes"))
    return Layer::WalkableArea;
  if (tags.has("place", "square")) return Layer::WalkableArea;
  if (one_of(tags.get("leisure"), {"park", "playground", "garden", "pitch", "common", "dog_park"}))
    return Layer::WalkableArea;
  if (one_of(tags.get("landuse"), {"grass", "recreation_ground", "village_green", "meadow"}))
    return Layer::WalkableArea;
  if (one_of(tags.get("amenity"), {"parking", "marketplace"})) return Layer::WalkableArea;
  if (one_of(tags.get("natural"), {"beach", "sand", "grassland"})) return Layer::WalkableArea;
  if (tags.has("man_made", "pier")) return Layer::WalkableArea;
  return std::nullopt;
}

std::optional<LineRule> paper_way(const TagView& tags, double width_scale) {
  if (tags.has("area", "yes")) return std::nullopt;  // drawn as an area, if at all
  if (off_surface(tags)) return std::nullopt;
  const char* highway = tags.get("highway");
  if (highway != nullptr) {
    // Motorways and trunk roads are not walkable; they stay whatever the background is.
    if (unused_highway(highway) ||
        one_of(highway, {"motorway", "motorway_link", "trunk", "trunk_link", "corridor", "elevator", "bus_guideway"}))
      return std::nullopt;
    return LineRule{Layer::WalkableLine, highway_width_m(tags) * width_scale};
  }
  if (one_of(tags.get("man_made"), {"pier"})) return LineRule{Layer::WalkableLine, 3.0 * width_scale};

  // Obstacles drawn along a line. An elevated railway or a bridge leaves the ground below free.
  if (is_bridge(tags)) return std::nullopt;
  const auto width_or = [&](double fallback) { return parse_width_m(tags.get("width")).value_or(fallback); };
  const char* barrier = tags.get("barrier");
  if (barrier != nullptr) {
    struct Entry { std::string_view name; double width; };
    static constexpr Entry table[] = {{"wall", 0.5},           {"fence", 0.2},      {"hedge", 1.0},
                                      {"city_wall", 3.0},      {"retaining_wall", 0.5}, {"guard_rail", 0.3},
                                      {"jersey_barrier", 0.6}, {"ditch", 1.0}};
    for (const auto& e : table)
      if (e.name == barrier) return LineRule{Layer::BlockedLine, width_or(e.width)};
    return std::nullopt;
  }
  if (tags.has("natural", "cliff")) return LineRule{Layer::BlockedLine, width_or(1.0)};
  const char* railway = tags.get("railway");
  // Trams run in the street and do not fence it off.
  if (one_of(railway, {"rail", "light_rail", "subway", "narrow_gauge", "preserved", "monorail"}))
    return LineRule{Layer::BlockedLine, width_or(std::strcmp(railway, "narrow_gauge") == 0 ? 2.5 : 3.0)};
  const char* waterway = tags.get("waterway");
  if (one_of(waterway, {"river", "canal"})) return LineRule{Layer::BlockedLine, width_or(10.0)};
  if (one_of(waterway, {"stream"})) return LineRule{Layer::BlockedLine, width_or(2.0)};
  if (one_of(waterway, {"ditch", "drain"})) return LineRule{Layer::BlockedLine, width_or(1.0)};
  return std::nullopt;
}

std::optional<LineRule> roads_way(const TagView& tags, double width_scale) {
  const char* highway = tags.get("highway");
  if (highway == nullptr || tags.has("area", "yes") || unused_highway(highway)) return std::nullopt;
  return LineRule{Layer::WalkableLine, highway_width_m(tags) * width_scale};
}

}  // namespace

Preset parse_preset(const std::string& text) {
  if (text == "paper") return Preset::Paper;
  if (text == "roads") return Preset::Roads;
  throw InputError("--preset", 0, "unknown preset '" + text + "' (expected paper or roads)");
}

const char* preset_name(Preset preset) { return preset == Preset::Paper ? "paper" : "roads"; }

const char* layer_name(Layer layer) {
  switch (layer) {
    case Layer::WalkableArea: return "walkable_area";
    case Layer::BlockedArea: return "blocked_area";
    case Layer::BlockedLine: return "blocked_line";
    case Layer::WalkableLine: return "walkable_line";
  }
  return "?";
}

bool TagView::has(const char* key, const char* value) const {
  const char* v = get(key);
  return v != nullptr && std::strcmp(v, value) == 0;
}

std::optional<double> parse_width_m(const char* text) {
  if (text == nullptr) return std::nullopt;
  char* end = nullptr;
  double value = std::strtod(text, &end);
  if (end == text) return std::nullopt;
  std::string_view unit(end);
  while (!unit.empty() && unit.front() == ' ') unit.remove_prefix(1);
  if (unit == "ft" || unit == "'" || unit == "feet") value *= 0.3048;
  else if (unit != "" && unit != "m") return std::nullopt;
  if (!(value >= 0.5 && value <= 60.0)) return std::nullopt;
  return value;
}

double highway_width_m(const TagView& tags) {
  const char* highway = tags.get("highway");
  double width = parse_width_m(tags.get("width")).value_or(class_default_width_m(highway ? highway : ""));
  if (const char* lanes = tags.get("lanes")) {
    int n = std::atoi(lanes);
    if (n > 0 && n < 20) width = std::max(width, n * 3.2);
  }
  return width;
}

std::optional<Layer> classify_area(const TagView& tags, Preset preset) {
  // The roads preset draws nothing but centrelines (reference/mapf-world-release.md §6).
  if (preset == Preset::Roads) return std::nullopt;
  return paper_area(tags);
}

std::optional<LineRule> classify_way(const TagView& tags, Preset preset, double width_scale) {
  return preset == Preset::Paper ? paper_way(tags, width_scale) : roads_way(tags, width_scale);
}

}  // namespace mapfw::osm
