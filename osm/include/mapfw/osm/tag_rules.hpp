#pragma once
// Which OSM tags make a cell free or blocked, per preset. docs/osm.md lists the
// same rules in prose; keep the two in step.
#include <optional>
#include <string>

namespace mapfw::osm {

// `paper`: the paper's method (walkable areas and ways free; buildings, water,
// natural barriers, railways, walls and non-navigable land use blocked).
// `roads`: the authors' later release (road centrelines buffered by width,
// everything else blocked).
enum class Preset { Paper, Roads };
Preset parse_preset(const std::string& text);  // throws InputError naming --preset
const char* preset_name(Preset preset);

// Features are drawn in this order; a later layer overwrites an earlier one, so
// a footway bridge stays free over a river and a building hides the residential
// land use it stands on.
enum class Layer : unsigned char { WalkableArea = 0, BlockedArea = 1, BlockedLine = 2, WalkableLine = 3 };
inline constexpr int kNumLayers = 4;
inline bool layer_is_free(Layer layer) { return layer == Layer::WalkableArea || layer == Layer::WalkableLine; }
const char* layer_name(Layer layer);

// Read access to one object's tags, so the rules can be tested without libosmium.
class TagView {
 public:
  virtual ~TagView() = default;
  // The value of `key`, or nullptr when the object has no such tag.
  virtual const char* get(const char* key) const = 0;
  bool has(const char* key, const char* value) const;
};

struct LineRule {
  Layer layer;
  double width_m;  // full width; the line is buffered by half of it
};

// Rule for a closed way or multipolygon relation that libosmium assembled into an area.
std::optional<Layer> classify_area(const TagView& tags, Preset preset);
// Rule for a way drawn as a buffered centreline. `width_scale` multiplies walkable widths.
std::optional<LineRule> classify_way(const TagView& tags, Preset preset, double width_scale = 1.0);

// Width of a highway in metres: the `width` tag (0.5-60 m, feet converted),
// else the class default, raised to lanes x 3.2 m where `lanes` is given.
double highway_width_m(const TagView& tags);
// Parses an OSM width value ("3", "3.5 m", "12 ft", "10'"); nullopt when unusable.
std::optional<double> parse_width_m(const char* text);

}  // namespace mapfw::osm
