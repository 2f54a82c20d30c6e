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
  cmd->add_option("--count", a.count, "maps per family (or the first K of --maps)")
      ->capture_default_str()
      ->check(within(kMapsBound));
  cmd->add_option("--map-seed", a.map_seed, "seed of the first generated map")->capture_default_str();
  cmd->add_option("--seeds", a.seeds,
                  list_help("instance seeds per map and agent count, a list as in eval (0-9, or 0,5,7)", kSeedBound))
      ->capture_default_str();
  cmd->add_option("--agents", a.agents, list_help("agent counts, comma list", kAgentsBound))->capture_default_str();
}

TrainingSet training_set(const TrainingSetArgs& given) {
  TrainingSetArgs a = given;
  std::error_code ec;
  if (const auto k = whole_int64(a.maps_file); k && !std::filesystem::exists(a.maps_file, ec)) {
    if (*k < kMapsBound.lo || *k > kMapsBound.hi)  // held to --count's bound, as --count itself is
      throw CommandFailed("--maps " + a.maps_file + " (the number of maps, older spelling of --count): not in range " +
                              std::to_string(kMapsBound.lo) + " to " + std::to_string(kMapsBound.hi), ExitCode::Usage);
    a.count = static_cast<int>(*k);  // `--maps K`, the count's older spelling
    a.maps_file.clear();
  }
  if (const auto n = whole_int64(a.seeds); n && *n > 0)
    throw CommandFailed("--seeds " + a.seeds + ": a list of instance seeds, as in eval (older mapfw read a count here: for its " +
                            a.seeds + " seeds write --seeds 0-" + std::to_string(*n - 1) + "; for seed " + a.seeds +
                            " alone, --seeds " + a.seeds + "-" + a.seeds + ")", ExitCode::Usage);
  if (!a.maps_file.empty() && !std::filesystem::is_regular_file(a.maps_file, ec))
    throw CommandFailed("--maps " + a.maps_file + ": no such file", ExitCode::Usage);
  TrainingSet set;
  set.count = a.count;
  set.maps = training_maps(a.maps_file, a.families, a.count, a.map_seed);
  set.agents = parse_int_list(a.agents, "--agents", kAgentsBound);
  for (int s : parse_int_list(a.seeds, "--seeds", kSeedBound)) set.seeds.push_back(static_cast<uint64_t>(s));
  return set;
}

}  // namespace mapfw::app
