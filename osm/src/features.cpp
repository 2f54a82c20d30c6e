#include "mapfw/osm/features.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <optional>

#include <osmium/area/assembler.hpp>
#include <osmium/area/multipolygon_manager.hpp>
#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/index/map/flex_mem.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/relations/relations_manager.hpp>
#include <osmium/handler/check_order.hpp>
#include <osmium/object_pointer_collection.hpp>
#include <osmium/osm/object_comparisons.hpp>
#include <osmium/visitor.hpp>

#include "mapfw/core/errors.hpp"

namespace mapfw::osm {
namespace {

class OsmiumTags final : public TagView {
 public:
  explicit OsmiumTags(const osmium::TagList& tags) : tags_(tags) {}
  const char* get(const char* key) const override { return tags_.get_value_by_key(key); }

 private:
  const osmium::TagList& tags_;
};

// A feature before projection: locations are kept in OSM's fixed-point form
// until the whole file is read and the projection centre is known.
struct RawFeature {
  Layer layer;
  bool is_area;
  double width_m;
  std::vector<osmium::Location> points;
  std::vector<uint32_t> ring_ends;
  osmium::Box box;
};

// Only objects with these keys can matter to any rule, so only they are assembled into areas.
osmium::TagsFilter area_key_filter() {
  osmium::TagsFilter filter{false};
  for (const char* key : {"building", "natural", "landuse", "waterway", "leisure", "barrier", "highway",
                          "area:highway", "place", "amenity", "man_made"})
    filter.add_rule(true, osmium::TagMatcher{key});
  return filter;
}

class FeatureCollector : public osmium::handler::Handler {
 public:
  explicit FeatureCollector(const ReadOptions& options) : options_(options) {}

  void node(const osmium::Node& node) {
    ++nodes;
    if (node.location().valid()) node_box.extend(node.location());
  }
  void relation(const osmium::Relation&) { ++relations; }

  void way(const osmium::Way& way) {
    ++ways;
    const OsmiumTags tags(way.tags());
    const auto rule = classify_way(tags, options_.preset, options_.width_scale);
    if (!rule) return;
    RawFeature f{rule->layer, false, rule->width_m, {}, {}, {}};
    f.points.reserve(way.nodes().size());
    for (const auto& ref : way.nodes()) {
      // Ways leaving the extract reference nodes it does not hold: keep the pieces we know.
      if (!ref.location().valid()) continue;
      f.points.push_back(ref.location());
      f.box.extend(ref.location());
    }
    if (f.points.size() >= 2) keep(std::move(f));
  }

  void area(const osmium::Area& area) {
    ++areas;
    const OsmiumTags tags(area.tags());
    const auto layer = classify_area(tags, options_.preset);
    if (!layer) return;
    RawFeature f{*layer, true, 0.0, {}, {}, {}};
    const auto add_ring = [&](const osmium::NodeRefList& ring) {
      for (const auto& ref : ring) {
        f.points.push_back(ref.location());
        f.box.extend(ref.location());
      }
      f.ring_ends.push_back(static_cast<uint32_t>(f.points.size()));
    };
    for (const auto& outer : area.outer_rings()) {
      add_ring(outer);
      for (const auto& inner : area.inner_rings(outer)) add_ring(inner);
    }
    if (!f.ring_ends.empty()) keep(std::move(f));
  }

  std::vector<RawFeature> features;
  osmium::Box node_box;
  uint64_t nodes = 0, ways = 0, relations = 0, areas = 0;

 private:
  void keep(RawFeature&& f) {
    if (options_.bbox) {
      const GeoBox& b = *options_.bbox;
      const GeoBox fb{f.box.bottom_left().lon(), f.box.bottom_left().lat(), f.box.top_right().lon(),
                      f.box.top_right().lat()};
      // A point-thin box (a north-south line) still counts when it lies inside.
      if (fb.east < b.west || fb.west > b.east || fb.north < b.south || fb.south > b.north) return;
    }
    features.push_back(std::move(f));
  }
  const ReadOptions& options_;
};

GeoBox to_geobox(const osmium::Box& box) {
  return {box.bottom_left().lon(), box.bottom_left().lat(), box.top_right().lon(), box.top_right().lat()};
}

// The two passes libosmium's area assembly needs: relations first (to know
// which ways they use), then everything, with node locations added to ways.
// `relations(handler)` and `everything(handlers...)` apply handlers to the data.
template <class ApplyRelations, class ApplyAll>
void assemble(FeatureCollector& collector, ApplyRelations&& relations, ApplyAll&& everything) {
  osmium::area::Assembler::config_type assembler_config;
  osmium::area::MultipolygonManager<osmium::area::Assembler> multipolygons{assembler_config, area_key_filter()};
  relations(multipolygons);
  multipolygons.prepare_for_lookup();
  using Index = osmium::index::map::FlexMem<osmium::unsigned_object_id_type, osmium::Location>;
  Index index;
  osmium::handler::NodeLocationsForWays<Index> locations{index};
  locations.ignore_errors();  // extracts cut ways at their border
  auto areas = multipolygons.handler([&collector](osmium::memory::Buffer&& buffer) { osmium::apply(buffer, collector); });
  everything(locations, collector, areas);
}

GeoBox header_box_of(const osmium::io::Header& header) {
  return header.box().valid() ? to_geobox(header.box()) : GeoBox{};
}

GeoBox read_streaming(const osmium::io::File& file, FeatureCollector& collector) {
  GeoBox box;
  assemble(
      collector,
      [&](auto& manager) {
        osmium::io::Reader reader{file, osmium::osm_entity_bits::relation};
        osmium::apply(reader, manager);
        reader.close();
      },
      [&](auto&... handlers) {
        osmium::io::Reader reader{file};
        box = header_box_of(reader.header());
        osmium::apply(reader, handlers...);
        reader.close();
      });
  return box;
}

GeoBox read_sorted_in_memory(const osmium::io::File& file, FeatureCollector& collector) {
  osmium::io::Reader reader{file};
  const GeoBox box = header_box_of(reader.header());
  osmium::memory::Buffer all{1 << 20, osmium::memory::Buffer::auto_grow::yes};
  while (osmium::memory::Buffer buffer = reader.read()) {
    all.add_buffer(buffer);
    all.commit();
  }
  reader.close();
  osmium::ObjectPointerCollection objects;
  osmium::apply(all, objects);
  objects.sort(osmium::object_order_type_id_version());
  assemble(
      collector, [&](auto& manager) { osmium::apply(objects.begin(), objects.end(), manager); },
      [&](auto&... handlers) { osmium::apply(objects.begin(), objects.end(), handlers...); });
  return box;
}

}  // namespace

FeatureSet read_features(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, 0, "no such OSM file");
  if (std::filesystem::file_size(path, ec) == 0) throw InputError(path, 0, "the OSM file is empty");

  // Streaming needs the file sorted by type and id (as every .pbf extract is);
  // a hand-edited or exported .osm may not be, and is read into memory and sorted.
  std::optional<FeatureCollector> collector;
  GeoBox header_box;
  try {
    const osmium::io::File file{path};
    try {
      collector.emplace(options);
      header_box = read_streaming(file, *collector);
    } catch (const osmium::out_of_order_error&) {
      collector.emplace(options);
      header_box = read_sorted_in_memory(file, *collector);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, 0, std::string("cannot read OSM data: ") + e.what());
  }
  if (collector->nodes == 0 || collector->ways == 0)
    throw InputError(path, 0, "holds no OSM data (" + std::to_string(collector->nodes) + " nodes, " +
                                  std::to_string(collector->ways) + " ways)");

  FeatureSet set;
  set.nodes = collector->nodes;
  set.ways = collector->ways;
  set.relations = collector->relations;
  set.areas = collector->areas;
  // The region comes from the data, the extent of its nodes. A <bounds> header only narrows
  // it (an extract's clip box, which the nodes of ways crossing it overshoot); on its own it
  // proves nothing: a 327-byte file claiming 10 degrees once planned 18.8 million tiles.
  const GeoBox nodes = to_geobox(collector->node_box);
  if (!nodes.valid())
    throw InputError(path, 0, "the nodes span no area (" + std::to_string(collector->nodes) + " nodes on one line or point)");
  set.data_bounds = header_box.valid() && header_box.intersects(nodes) ? header_box.intersection(nodes) : nodes;
  set.region = set.data_bounds;
  if (options.bbox) {
    if (!options.bbox->intersects(set.data_bounds))
      throw InputError("--bbox", 0, "bounding box " + options.bbox->to_string() + " lies outside the data of " +
                                        path + " (" + set.data_bounds.to_string() + ")");
    set.region = options.bbox->intersection(set.data_bounds);
  }
  set.projection = LocalProjection(0.5 * (set.region.west + set.region.east), 0.5 * (set.region.south + set.region.north));
  set.region_m = inscribed_rect(set.projection, set.region);

  // Drawing order: layer first, then file order (stable), so output does not depend on hashing.
  std::stable_sort(collector->features.begin(), collector->features.end(),
                   [](const RawFeature& a, const RawFeature& b) { return a.layer < b.layer; });
  set.features.reserve(collector->features.size());
  for (RawFeature& raw : collector->features) {
    Feature f;
    f.layer = raw.layer;
    f.is_area = raw.is_area;
    f.width_m = raw.width_m;
    f.ring_ends = std::move(raw.ring_ends);
    f.points.reserve(raw.points.size());
    f.bounds = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()};
    for (const auto& loc : raw.points) {
      const PointM p = set.projection.forward(loc.lon(), loc.lat());
      f.points.push_back(p);
      f.bounds.min_x = std::min(f.bounds.min_x, p.x);
      f.bounds.min_y = std::min(f.bounds.min_y, p.y);
      f.bounds.max_x = std::max(f.bounds.max_x, p.x);
      f.bounds.max_y = std::max(f.bounds.max_y, p.y);
    }
    raw.points = {};
    ++set.per_layer[static_cast<int>(f.layer)];
    set.features.push_back(std::move(f));
  }
  return set;
}

}  // namespace mapfw::osm
