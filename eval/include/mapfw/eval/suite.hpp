#pragma once
// Benchmark suites (SPEC §7): named groups of maps x agent counts x seeds with a
// horizon, one group per map family. A suite comes from
//   - one of the built-in suites ("random", "mazes-quick", "quick", "paper", ...),
//   - a suite file in our format (docs/suites.md: `families:` list), or
//   - a pogema-toolbox / MAPF-GPT / MAPF-World evaluation config as published
//     (`environment:` with `grid_search` lists and `map_name` patterns, the maps
//     in a sibling `maps.yaml`).
// All three end up as the same Suite, so `mapfw eval`, the service and the
// report see one shape.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/limits.hpp"
#include "mapfw/core/map_spec.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/eval/episode_results.hpp"
#include "mapfw/eval/runner.hpp"

namespace mapfw::eval {

// One family of a suite: its maps and the grid of agent counts and seeds.
struct SuiteFamily {
  std::string name;  // e.g. "random", "warehouse": the report groups plots by it
  std::vector<MapSpec> maps;
  std::vector<int> agents;
  std::vector<uint64_t> seeds = {0};
  SimConfig sim;  // horizon and on_target
  // Episodes this family runs per solver.
  size_t episodes() const { return maps.size() * agents.size() * seeds.size(); }
};

struct Suite {
  std::string name;
  std::string source;                // file it was read from, or "builtin:<name>"
  std::vector<SuiteFamily> families;
  std::vector<std::string> solvers;  // the suite's own solver list (may name solvers we lack)
  std::vector<std::string> notes;    // e.g. families skipped because their maps were not given
};

// What the user supplies besides the suite: values for `${name}` in map paths.
// `maps_dir` (a folder of city .map files, --maps-dir) and `osm` (an OSM extract,
// --osm) are the ones the built-in suites use.
struct SuiteOptions {
  std::map<std::string, std::string> vars;
  // Extra maps.yaml / .map files (or folders of .map files) searched for the
  // map names of a pogema-toolbox config when it has no sibling maps.yaml.
  // ${maps_dir}, when set, is searched the same way.
  std::vector<std::string> map_files;
  // Side of the square tiles the maps of map_files / ${maps_dir} are cut into
  // before matching (0: none). 64 turns Berlin_1_256.map into the tiles
  // Berlin_1_256_00..15 that MAPF-GPT's 04-movingai config names.
  int crop = 0;
  // Cells the maps of the whole suite may hold, every family and entry together
  // (about 25 bytes a cell as Grids: the default 2^24 is ~400 MB). Checked before
  // a generator makes its maps and after each file, folder or OSM entry is read.
  int64_t max_cells = kMaxTotalCells;
};

// Thrown when a family needs an input the user did not give (an unset `${var}`,
// or map names nothing provides). A family marked `optional` is skipped instead.
class MissingInput : public InputError {
 public:
  using InputError::InputError;
};

// `name_or_path` is a built-in suite name or a YAML file of either format.
// Throws InputError (file, line, field) for bad input, MissingInput as above.
Suite load_suite(const std::string& name_or_path, const SuiteOptions& options = {});
// Parses suite YAML text; `source` names it in errors and relative paths resolve
// against `base_dir`.
Suite parse_suite(const std::string& text, const std::string& source, const std::string& base_dir,
                  const SuiteOptions& options = {});

struct BuiltinSuiteInfo {
  std::string name;
  std::string description;
};
const std::vector<BuiltinSuiteInfo>& builtin_suites();
// The YAML text of a built-in suite (our format); throws std::invalid_argument when unknown.
const std::string& builtin_suite_text(const std::string& name);

// Runs one family of `suite` with `base`'s solver, options and threads, in-process.
std::vector<SuiteRecord> run_suite_family(const Suite& suite, const SuiteFamily& family, const EvalConfig& base,
                                          const Progress& progress = {});

}  // namespace mapfw::eval
