// Reading suites: built-in names, our suite files (`families:`) and, through
// suite_pogema.cpp, published pogema-toolbox configs (`environment:`).
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mapfw/core/limits.hpp"
#include "mapfw/eval/suite.hpp"
#include "suite_yaml.hpp"

namespace mapfw::eval {

namespace detail {

namespace {

OnTarget parse_on_target(const YamlContext& ctx, const YAML::Node& node, const std::string& field) {
  const std::string v = get_string(ctx, node, field);
  if (v == "nothing") return OnTarget::Nothing;
  if (v == "finish") return OnTarget::Finish;
  fail(ctx, node, field, "'" + v + "' is not supported (nothing or finish; lifelong 'restart' is not part of MAPF)");
}

SuiteFamily parse_family(const YamlContext& ctx, const YAML::Node& node, const std::string& field, const SimConfig& defaults) {
  check_keys(ctx, node, field, {"name", "maps", "agents", "seeds", "horizon", "on_target", "optional"});
  SuiteFamily fam;
  if (!node["name"]) fail(ctx, node, field, "needs a 'name'");
  fam.name = get_string(ctx, node["name"], field + ".name");
  const std::string where = field + " (" + fam.name + ")";
  if (!node["maps"]) fail(ctx, node, where, "needs 'maps'");
  if (!node["agents"]) fail(ctx, node, where, "needs 'agents'");
  const YAML::Node maps = node["maps"];
  if (maps.IsSequence()) {
    if (maps.size() == 0) fail(ctx, maps, where + ".maps", "empty list");
    for (size_t i = 0; i < maps.size(); ++i) {
      auto part = load_map_source(ctx, maps[i], where + ".maps[" + std::to_string(i) + "]");
      fam.maps.insert(fam.maps.end(), part.begin(), part.end());
    }
  } else {
    fam.maps = load_map_source(ctx, maps, where + ".maps");
  }
  fam.agents = get_int_list(ctx, node["agents"], where + ".agents");
  for (int n : fam.agents)
    if (n < 1 || n > kMaxAgents)
      fail(ctx, node["agents"], where + ".agents", "agent counts must be in [1, " + std::to_string(kMaxAgents) + "]");
  if (node["seeds"]) {
    fam.seeds.clear();
    for (int s : get_int_list(ctx, node["seeds"], where + ".seeds")) {
      if (s < 0) fail(ctx, node["seeds"], where + ".seeds", "seeds must not be negative");
      fam.seeds.push_back(static_cast<uint64_t>(s));
    }
  }
  fam.sim = defaults;
  if (node["horizon"]) fam.sim.max_steps = get_count(ctx, node["horizon"], where + ".horizon", kMaxHorizon);
  if (node["on_target"]) fam.sim.on_target = parse_on_target(ctx, node["on_target"], where + ".on_target");
  if (fam.sim.max_steps < 1) fail(ctx, node["horizon"], where + ".horizon", "must be at least 1");
  check_family_size(ctx, node, where + ": episodes", fam);
  return fam;
}

std::vector<std::string> parse_solvers(const YamlContext& ctx, const YAML::Node& node) {
  std::vector<std::string> out;
  if (node.IsSequence())
    for (size_t i = 0; i < node.size(); ++i) out.push_back(get_string(ctx, node[i], "solvers[" + std::to_string(i) + "]"));
  else
    out.push_back(get_string(ctx, node, "solvers"));
  return out;
}

}  // namespace

Suite parse_native_suite(const YamlContext& ctx, const YAML::Node& root) {
  check_keys(ctx, root, "suite file", {"suite", "description", "solvers", "horizon", "on_target", "families"});
  Suite suite;
  suite.source = ctx.source;
  if (root["suite"]) suite.name = get_string(ctx, root["suite"], "suite");
  if (root["solvers"]) suite.solvers = parse_solvers(ctx, root["solvers"]);
  SimConfig defaults;
  if (root["horizon"]) defaults.max_steps = get_count(ctx, root["horizon"], "horizon", kMaxHorizon);
  if (root["on_target"]) defaults.on_target = parse_on_target(ctx, root["on_target"], "on_target");
  const YAML::Node families = root["families"];
  if (!families || !families.IsSequence() || families.size() == 0) fail(ctx, families, "families", "expected a non-empty list");
  for (size_t i = 0; i < families.size(); ++i) {
    const std::string field = "families[" + std::to_string(i) + "]";
    const YAML::Node node = families[i];
    const bool optional = node && node.IsMap() && node["optional"] && get_bool(ctx, node["optional"], field + ".optional");
    try {
      suite.families.push_back(parse_family(ctx, node, field, defaults));
    } catch (const MissingInput& e) {
      if (!optional) throw;
      const std::string name = node["name"] ? node["name"].Scalar() : field;
      suite.notes.push_back("skipped family '" + name + "': " + e.what());
    }
  }
  if (suite.families.empty())
    throw MissingInput(ctx.source, 0, "every family was skipped: " + suite.notes.front());
  return suite;
}

}  // namespace detail

Suite parse_suite(const std::string& text, const std::string& source, const std::string& base_dir,
                  const SuiteOptions& options) {
  detail::YamlContext ctx{source, base_dir, &options};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(source, 0, "a suite file is a YAML mapping (with 'families:' or 'environment:')");
  try {
    if (root["environment"]) return detail::parse_pogema_config(ctx, root);
    if (root["families"]) return detail::parse_native_suite(ctx, root);
  } catch (const YAML::Exception& e) {  // e.g. a duplicate key met while reading
    throw InputError(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
  }
  throw InputError(source, 0, "not a suite: expected a 'families:' list (docs/suites.md) or a pogema-toolbox 'environment:'");
}

Suite load_suite(const std::string& name_or_path, const SuiteOptions& options) {
  for (const auto& b : builtin_suites())
    if (b.name == name_or_path) {
      Suite s = parse_suite(builtin_suite_text(b.name), "builtin:" + b.name, "", options);
      if (s.name.empty()) s.name = b.name;
      return s;
    }
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(name_or_path, ec)) {
    std::string known;
    for (const auto& b : builtin_suites()) known += (known.empty() ? "" : ", ") + b.name;
    throw InputError(name_or_path, 0, "neither a suite file nor a built-in suite (built-in: " + known + ")");
  }
  std::ifstream in(name_or_path);
  std::stringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) throw InputError(name_or_path, 0, "cannot read the file");
  const fs::path path(name_or_path);
  Suite s = parse_suite(text.str(), name_or_path, path.parent_path().string(), options);
  if (s.name.empty()) s.name = path.stem().string();
  return s;
}

}  // namespace mapfw::eval
