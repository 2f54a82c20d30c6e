// pogema-toolbox evaluation configs as MAPF-GPT and MAPF-World publish them
// (reference/pogema.md §3): `environment:` holds GridConfig fields, any of which
// may be `{grid_search: [...]}`; the episodes are the Cartesian product. Map
// names are regular expressions anchored ^...$ over the maps of the sibling
// `maps.yaml` (pogema-toolbox's MultiMapWrapper). One config is one family.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

#include "mapfw/core/limits.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/eval/suite_maps.hpp"
#include "suite_yaml.hpp"

namespace mapfw::eval::detail {

namespace {

// Fields that change nothing in our simulator: rendering, the observation the
// policy builds for itself (ours always build the MAPF-GPT observation), the
// registry name.
const std::vector<std::string> kIgnoredFields = {"name", "with_animation", "observation_type", "obs_radius", "use_maps"};
const std::vector<std::string> kGridFields = {"seed", "num_agents", "map_name"};

// The values of a field that is either a scalar or `{grid_search: [...]}`.
std::vector<YAML::Node> grid_values(const YamlContext& ctx, const YAML::Node& node, const std::string& field) {
  if (node.IsMap()) {
    check_keys(ctx, node, field, {"grid_search"});
    const YAML::Node list = node["grid_search"];
    if (!list || !list.IsSequence() || list.size() == 0) fail(ctx, list, field + ".grid_search", "expected a non-empty list");
    if (list.size() > static_cast<size_t>(kMaxListEntries))
      fail(ctx, list, field + ".grid_search", "more than " + std::to_string(kMaxListEntries) + " values");
    std::vector<YAML::Node> out;
    for (const auto& v : list) out.push_back(v);
    return out;
  }
  return {node};
}

bool is_grid_search(const YAML::Node& node) { return node.IsMap() && node["grid_search"]; }

// "04-movingai" -> "movingai": the family the report groups by.
std::string family_from_source(const std::string& source) {
  std::string stem = std::filesystem::path(source).stem().string();
  size_t i = 0;
  while (i < stem.size() && (std::isdigit(static_cast<unsigned char>(stem[i])) || stem[i] == '-' || stem[i] == '_')) ++i;
  return i < stem.size() ? stem.substr(i) : stem;
}

// Our solver for a published algorithm entry, or its alias when we have none.
std::string solver_for(const YamlContext& ctx, const std::string& alias, const YAML::Node& algo) {
  const std::string name = algo && algo.IsMap() && algo["name"] ? get_string(ctx, algo["name"], "algorithms." + alias + ".name") : alias;
  if (name == "MAPF-World") {
    const bool slow = algo["is_slow"] && get_bool(ctx, algo["is_slow"], "algorithms." + alias + ".is_slow");
    return slow ? "mapfw-slow" : "mapfw-fast";
  }
  if (name == "LaCAM" || name == "LaCAM*") return "lacam";
  if (name == "PIBT") return "pibt";
  return alias;
}

// Every map the config may name: the sibling maps.yaml, then the user's files
// and ${maps_dir}, first occurrence of a name wins.
std::vector<MapSpec> candidate_maps(const YamlContext& ctx, std::vector<std::string>& looked) {
  namespace fs = std::filesystem;
  std::vector<MapSpec> all;
  std::set<std::string> seen;
  auto add = [&](std::vector<MapSpec> maps, bool crop) {
    if (crop && ctx.options && ctx.options->crop > 0) {
      std::vector<MapSpec> tiles;
      for (const auto& m : maps) {
        auto t = crop_tiles(m, ctx.options->crop, ctx.options->crop);
        tiles.insert(tiles.end(), t.begin(), t.end());
      }
      maps = std::move(tiles);
    }
    for (auto& m : maps)
      if (seen.insert(m.name).second) all.push_back(std::move(m));
  };
  std::error_code ec;
  const fs::path sibling = fs::path(ctx.base_dir.empty() ? "." : ctx.base_dir) / "maps.yaml";
  looked.push_back(sibling.string());
  if (fs::is_regular_file(sibling, ec)) add(read_maps_yaml(sibling.string()), false);
  if (!ctx.options) return all;
  std::vector<std::string> extra = ctx.options->map_files;
  if (auto it = ctx.options->vars.find("maps_dir"); it != ctx.options->vars.end() && !it->second.empty())
    extra.push_back(it->second);
  for (const auto& path : extra) {
    looked.push_back(path);
    add(fs::is_directory(path, ec) ? load_map_folder(path) : load_maps(path), true);
  }
  return all;
}

}  // namespace

Suite parse_pogema_config(const YamlContext& ctx, const YAML::Node& root) {
  if (root["scenarios"])
    fail(ctx, root["scenarios"], "scenarios", "fixed scenarios are not supported; use seeds (grid_search over seed)");
  const YAML::Node env = root["environment"];
  if (!env || !env.IsMap()) fail(ctx, env, "environment", "expected a mapping of GridConfig fields");
  SuiteFamily fam;
  fam.name = family_from_source(ctx.source);
  std::vector<YAML::Node> seeds = {YAML::Node(0)}, agents, patterns;
  for (const auto& kv : env) {
    const std::string key = kv.first.Scalar();
    const YAML::Node value = kv.second;
    const std::string field = "environment." + key;
    const bool grid_field = std::find(kGridFields.begin(), kGridFields.end(), key) != kGridFields.end();
    if (is_grid_search(value) && !grid_field)
      fail(ctx, value, field, "grid_search is supported on seed, num_agents and map_name only");
    if (key == "seed") {
      seeds = grid_values(ctx, value, field);
    } else if (key == "num_agents") {
      agents = grid_values(ctx, value, field);
    } else if (key == "map_name") {
      patterns = grid_values(ctx, value, field);
    } else if (key == "max_episode_steps") {
      fam.sim.max_steps = get_count(ctx, value, field, kMaxHorizon);
    } else if (key == "on_target") {
      const std::string v = get_string(ctx, value, field);
      if (v == "nothing") fam.sim.on_target = OnTarget::Nothing;
      else if (v == "finish") fam.sim.on_target = OnTarget::Finish;
      else fail(ctx, value, field, "'" + v + "' is not supported (nothing or finish)");
    } else if (key == "collision_system") {
      const std::string v = get_string(ctx, value, field);
      if (v != "soft") fail(ctx, value, field, "'" + v + "' is not supported: the simulator implements POGEMA's soft collisions");
    } else if (std::find(kIgnoredFields.begin(), kIgnoredFields.end(), key) == kIgnoredFields.end()) {
      fail(ctx, kv.first, field, "GridConfig field not supported by mapfw (maps come from map_name)");
    }
  }
  if (agents.empty()) fail(ctx, env, "environment.num_agents", "missing");
  if (patterns.empty()) fail(ctx, env, "environment.map_name", "missing (only map-based configs are supported)");
  for (size_t i = 0; i < agents.size(); ++i) {
    fam.agents.push_back(get_count(ctx, agents[i], "environment.num_agents", kMaxAgents));
  }
  fam.seeds.clear();
  for (const auto& s : seeds) {
    const int v = get_int(ctx, s, "environment.seed");
    if (v < 0) fail(ctx, s, "environment.seed", "must not be negative");
    fam.seeds.push_back(static_cast<uint64_t>(v));
  }
  std::vector<std::string> looked;
  const std::vector<MapSpec> candidates = candidate_maps(ctx, looked);
  std::set<std::string> taken;
  for (const auto& p : patterns) {
    const std::string pattern = get_string(ctx, p, "environment.map_name");
    const auto matched = select_by_name(candidates, pattern, ctx.source);
    if (matched.empty()) {
      std::string where;
      for (const auto& l : looked) where += (where.empty() ? "" : ", ") + l;
      throw MissingInput(ctx.source, line_of(p), "environment.map_name: no map named '" + pattern + "' in " + where +
                                                     " (give the maps with --maps FILE or --maps-dir DIR [--crop N])");
    }
    for (const auto& m : matched)
      if (taken.insert(m.name).second) fam.maps.push_back(m);
  }
  charge_cells(ctx, env, "environment.map_name", fam.maps);
  check_family_size(ctx, env, "environment: episodes", fam);
  Suite suite;
  suite.source = ctx.source;
  suite.families.push_back(std::move(fam));
  if (const YAML::Node algos = root["algorithms"]; algos && algos.IsMap())
    for (const auto& kv : algos) {
      const std::string solver = solver_for(ctx, kv.first.Scalar(), kv.second);
      if (std::find(suite.solvers.begin(), suite.solvers.end(), solver) == suite.solvers.end()) suite.solvers.push_back(solver);
    }
  return suite;
}

}  // namespace mapfw::eval::detail
