#include "training_set_options.hpp"

#include <filesystem>

#include "cli_util.hpp"
#include "command_registry.hpp"

namespace mapfw::app {

void add_training_set_options(CLI::App* cmd, TrainingSetArgs& a) {
  cmd->add_option("--families", a.families, "generated map families, comma list (random, mazes, warehouse, puzzles)")
      ->capture_default_str();
  cmd->add_option("--maps,--maps-file", a.maps_file,
                  "use the maps of this .map/maps.yaml instead of generated families (--maps-file: older spelling; "
                  "--maps K with a number K and no such file: older spelling of --count K)");
  cmd->add_option("--count", a.count, "maps per family (or the first K of --maps)")->capture_default_str();
  cmd->add_option("--map-seed", a.map_seed, "seed of the first generated map")->capture_default_str();
  cmd->add_option("--seeds", a.seeds, "instance seeds per map and agent count, a list as in eval (0-9, or 0,5,7)")
      ->capture_default_str();
  cmd->add_option("--agents", a.agents, "agent counts, comma list")->capture_default_str();
}

TrainingSet training_set(const TrainingSetArgs& given) {
  TrainingSetArgs a = given;
  std::error_code ec;
  if (const auto k = whole_int(a.maps_file); k && !std::filesystem::exists(a.maps_file, ec)) {
    a.count = *k;  // `--maps K`, the count's older spelling
    a.maps_file.clear();
  }
  if (a.count < 1) throw CommandFailed("--count " + std::to_string(a.count) + ": at least 1 map", 2);
  if (const auto n = whole_int(a.seeds); n && *n > 0)
    throw CommandFailed("--seeds " + a.seeds + ": a list of instance seeds, as in eval (older mapfw read a count here: for its " +
                            a.seeds + " seeds write --seeds 0-" + std::to_string(*n - 1) + "; for seed " + a.seeds +
                            " alone, --seeds " + a.seeds + "-" + a.seeds + ")",
                        2);
  if (!a.maps_file.empty() && !std::filesystem::is_regular_file(a.maps_file, ec))
    throw CommandFailed("--maps " + a.maps_file + ": no such file", 2);
  TrainingSet set;
  set.maps = training_maps(a.maps_file, a.families, a.count, a.map_seed);
  set.agents = parse_int_list(a.agents, "--agents");
  for (int n : set.agents)
    if (n < 1) throw CommandFailed("--agents " + a.agents + ": " + std::to_string(n) + " is not a number of agents (at least 1)", 2);
  for (int s : parse_int_list(a.seeds, "--seeds")) {
    if (s < 0) throw CommandFailed("--seeds " + a.seeds + ": " + std::to_string(s) + " is not an instance seed (at least 0)", 2);
    set.seeds.push_back(static_cast<uint64_t>(s));
  }
  return set;
}

}  // namespace mapfw::app
