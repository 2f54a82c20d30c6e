#pragma once
// Reading an OSM extract (.osm, .osm.bz2, .osm.pbf, anything libosmium reads)
// into the projected features the rasteriser draws: areas (multipolygons and
// closed ways, assembled by libosmium) and buffered lines, each tagged with the
// layer its tags decide (tag_rules.hpp).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mapfw/osm/projection.hpp"
#include "mapfw/osm/tag_rules.hpp"

namespace mapfw::osm {

struct Feature {
  Layer layer = Layer::BlockedArea;
  bool is_area = false;
  double width_m = 0;               // lines: full buffer width
  std::vector<PointM> points;       // lines: the centreline; areas: every ring, one after another
  std::vector<uint32_t> ring_ends;  // areas: end offset of each ring in `points`
  RectM bounds;
};

struct ReadOptions {
  Preset preset = Preset::Paper;
  std::optional<GeoBox> bbox;  // keep only features touching it; the region is bbox ∩ data
  double width_scale = 1.0;
};

struct FeatureSet {
  std::vector<Feature> features;  // in layer order, then file order (the drawing order)
  GeoBox data_bounds;             // the nodes' extent, narrowed by the file's <bounds> where it overlaps them
  GeoBox region;                  // the part of the data that is mapped (data ∩ bbox)
  LocalProjection projection;     // centred on `region`
  RectM region_m;                 // `region` in projected metres (inscribed rectangle)
  uint64_t nodes = 0, ways = 0, relations = 0, areas = 0;
  std::array<uint64_t, kNumLayers> per_layer{};
};

// Throws InputError (naming the file) when it cannot be read, holds no nodes or
// ways, or when `bbox` does not overlap the data.
FeatureSet read_features(const std::string& path, const ReadOptions& options);

}  // namespace mapfw::osm
