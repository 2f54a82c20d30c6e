#include "suite_yaml.hpp"

#include <algorithm>
#include <filesystem>

#include "mapfw/core/limits.hpp"

namespace mapfw::eval::detail {

namespace {

// Where to set a variable, for the message when it is missing.
std::string how_to_set(const std::string& var) {
  if (var == "maps_dir") return "give --maps-dir DIR (a folder of .map files)";
  if (var == "osm") return "give --osm FILE (an .osm, .osm.bz2 or .osm.pbf extract)";
  return "give --set " + var + "=VALUE";
}

}  // namespace

int64_t YamlContext::cell_budget() const { return options ? options->max_cells : kMaxTotalCells; }

void require_cells_left(const YamlContext& ctx, const YAML::Node& node, const std::string& field, const std::string& what,
                        int64_t cells) {
  const int64_t left = ctx.cell_budget() - ctx.cells_used;
  if (cells > left)
    fail(ctx, node, field,
         what + " are more than the " + std::to_string(std::max<int64_t>(left, 0)) + " cells left of the " +
             std::to_string(ctx.cell_budget()) + " one suite may hold");
}

void charge_cells(const YamlContext& ctx, const YAML::Node& node, const std::string& field,
                  const std::vector<MapSpec>& maps) {
  for (const auto& m : maps) ctx.cells_used += m.grid.size();
  if (ctx.cells_used > ctx.cell_budget())
    fail(ctx, node, field,
         "the suite's maps reach " + std::to_string(ctx.cells_used) + " cells here, more than the " +
             std::to_string(ctx.cell_budget()) + " cells one suite may hold");
}

int line_of(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

void fail(const YamlContext& ctx, const YAML::Node& node, const std::string& field, const std::string& message) {
  throw InputError(ctx.source, line_of(node), field + ": " + message);
}

std::string get_string(const YamlContext& ctx, const YAML::Node& node, const std::string& field) {
  if (!node || !node.IsScalar()) fail(ctx, node, field, "expected a string");
  return node.Scalar();
}

int get_int(const YamlContext& ctx, const YAML::Node& node, const std::string& field) {
  if (!node || !node.IsScalar()) fail(ctx, node, field, "expected an integer");
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    fail(ctx, node, field, "'" + node.Scalar() + "' is not an integer");
  }
}

double get_double(const YamlContext& ctx, const YAML::Node& node, const std::string& field) {
  if (!node || !node.IsScalar()) fail(ctx, node, field, "expected a number");
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    fail(ctx, node, field, "'" + node.Scalar() + "' is not a number");
  }
}

bool get_bool(const YamlContext& ctx, const YAML::Node& node, const std::string& field) {
  if (!node || !node.IsScalar()) fail(ctx, node, field, "expected true or false");
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    fail(ctx, node, field, "'" + node.Scalar() + "' is not true or false");
  }
}

std::vector<int> get_int_list(const YamlContext& ctx, const YAML::Node& node, const std::string& field) {
  std::vector<int> out;
  if (!node) fail(ctx, node, field, "missing");
  const std::string too_long = "more than " + std::to_string(kMaxListEntries) + " entries";
  if (node.IsSequence()) {
    if (node.size() > static_cast<size_t>(kMaxListEntries)) fail(ctx, node, field, too_long);
    for (size_t i = 0; i < node.size(); ++i) out.push_back(get_int(ctx, node[i], field + "[" + std::to_string(i) + "]"));
  } else if (node.IsMap()) {  // {from: 0, to: 127}: an inclusive range
    check_keys(ctx, node, field, {"from", "to"});
    if (!node["from"] || !node["to"]) fail(ctx, node, field, "a range needs both 'from' and 'to'");
    const int lo = get_int(ctx, node["from"], field + ".from"), hi = get_int(ctx, node["to"], field + ".to");
    if (hi < lo) fail(ctx, node, field, "'to' is smaller than 'from'");
    // Sized and counted in 64 bits: a range may end at INT_MAX.
    if (int64_t{hi} - lo + 1 > kMaxListEntries) fail(ctx, node, field, "the range has " + too_long);
    for (int64_t v = lo; v <= hi; ++v) out.push_back(static_cast<int>(v));
  } else {
    out.push_back(get_int(ctx, node, field));
  }
  if (out.empty()) fail(ctx, node, field, "empty list");
  return out;
}

int get_count(const YamlContext& ctx, const YAML::Node& node, const std::string& field, int max) {
  const int v = get_int(ctx, node, field);
  if (v < 1 || v > max) fail(ctx, node, field, "must be in [1, " + std::to_string(max) + "], got " + std::to_string(v));
  return v;
}

void check_family_size(const YamlContext& ctx, const YAML::Node& node, const std::string& field, const SuiteFamily& family) {
  // Each factor is at most kMaxListEntries (or the maps' count): the product fits in 64 bits.
  const int64_t episodes = static_cast<int64_t>(family.maps.size()) * static_cast<int64_t>(family.agents.size()) *
                           static_cast<int64_t>(std::max<size_t>(family.seeds.size(), 1));
  if (episodes > kMaxEpisodes)
    fail(ctx, node, field, std::to_string(family.maps.size()) + " maps x " + std::to_string(family.agents.size()) +
                               " agent counts x " + std::to_string(family.seeds.size()) + " seeds = " +
                               std::to_string(episodes) + " episodes, more than " + std::to_string(kMaxEpisodes));
}

void check_keys(const YamlContext& ctx, const YAML::Node& map, const std::string& where,
                const std::vector<std::string>& known) {
  if (!map || !map.IsMap()) fail(ctx, map, where, "expected a mapping");
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      fail(ctx, kv.first, where, "unknown key '" + key + "' (known: " + list + ")");
    }
  }
}

std::string expand_vars(const YamlContext& ctx, const YAML::Node& node, const std::string& field, const std::string& text) {
  std::string out;
  size_t pos = 0;
  while (true) {
    const size_t open = text.find("${", pos);
    if (open == std::string::npos) break;
    const size_t close = text.find('}', open);
    if (close == std::string::npos) fail(ctx, node, field, "unterminated ${ in '" + text + "'");
    const std::string var = text.substr(open + 2, close - open - 2);
    out += text.substr(pos, open - pos);
    const std::string* value = nullptr;
    if (ctx.options) {
      const auto it = ctx.options->vars.find(var);
      if (it != ctx.options->vars.end() && !it->second.empty()) value = &it->second;
    }
    if (!value) throw MissingInput(ctx.source, line_of(node), field + ": needs ${" + var + "}: " + how_to_set(var));
    out += *value;
    pos = close + 1;
  }
  return out + text.substr(pos);
}

std::string resolve_path(const YamlContext& ctx, const YAML::Node& node, const std::string& field) {
  const std::filesystem::path p(expand_vars(ctx, node, field, get_string(ctx, node, field)));
  if (p.is_absolute() || ctx.base_dir.empty()) return p.string();
  return (std::filesystem::path(ctx.base_dir) / p).string();
}

}  // namespace mapfw::eval::detail
