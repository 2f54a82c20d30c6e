#pragma once
// Internal helpers of the suite readers: typed access to yaml-cpp nodes with
// errors that name the file, the line and the field, and `${var}` expansion.
#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "mapfw/core/map_spec.hpp"
#include "mapfw/eval/suite.hpp"

namespace mapfw::eval::detail {

struct YamlContext {
  std::string source;    // file name (or builtin:<name>) for errors
  std::string base_dir;  // relative paths resolve against it
  const SuiteOptions* options = nullptr;
  // Cells of every map the suite has loaded or generated so far, across all its
  // families and map entries: one budget for the whole file (SuiteOptions::max_cells),
  // so a 64 KB suite cannot list its way past it one family at a time.
  mutable int64_t cells_used = 0;
  int64_t cell_budget() const;
};

int line_of(const YAML::Node& node);  // 1-based, 0 when unknown
[[noreturn]] void fail(const YamlContext& ctx, const YAML::Node& node, const std::string& field, const std::string& message);

std::string get_string(const YamlContext& ctx, const YAML::Node& node, const std::string& field);
int get_int(const YamlContext& ctx, const YAML::Node& node, const std::string& field);
double get_double(const YamlContext& ctx, const YAML::Node& node, const std::string& field);
bool get_bool(const YamlContext& ctx, const YAML::Node& node, const std::string& field);
// A list of integers: a YAML sequence, a single integer, or a string such as "0-9,12".
std::vector<int> get_int_list(const YamlContext& ctx, const YAML::Node& node, const std::string& field);
// An agent count or a horizon: an integer in [1, max].
int get_count(const YamlContext& ctx, const YAML::Node& node, const std::string& field, int max);
// maps x agents x seeds of a family, refused above kMaxEpisodes (its tasks are enumerated in memory).
void check_family_size(const YamlContext& ctx, const YAML::Node& node, const std::string& field, const SuiteFamily& family);
// Refuses, before anything is made, `what` (e.g. "3 maps of up to 400 cells") of `cells` cells
// when they do not fit what is left of the suite's cell budget: an InputError naming `field`.
void require_cells_left(const YamlContext& ctx, const YAML::Node& node, const std::string& field, const std::string& what,
                        int64_t cells);
// Charges `maps` to the suite's cell budget; an InputError naming `field` once it is spent.
void charge_cells(const YamlContext& ctx, const YAML::Node& node, const std::string& field,
                  const std::vector<MapSpec>& maps);
// Rejects keys of a mapping that are not in `known`, naming the first unknown one.
void check_keys(const YamlContext& ctx, const YAML::Node& map, const std::string& where,
                const std::vector<std::string>& known);

// Replaces `${name}` with options.vars[name]; throws MissingInput when unset.
std::string expand_vars(const YamlContext& ctx, const YAML::Node& node, const std::string& field, const std::string& text);
// A path from the suite: variables expanded, relative paths joined to base_dir.
std::string resolve_path(const YamlContext& ctx, const YAML::Node& node, const std::string& field);

// The maps one `maps:` entry describes (generator, file, folder or osm source).
std::vector<MapSpec> load_map_source(const YamlContext& ctx, const YAML::Node& source, const std::string& field);

// Our format (`families:` list) and the pogema-toolbox format (`environment:`).
Suite parse_native_suite(const YamlContext& ctx, const YAML::Node& root);
Suite parse_pogema_config(const YamlContext& ctx, const YAML::Node& root);

}  // namespace mapfw::eval::detail
