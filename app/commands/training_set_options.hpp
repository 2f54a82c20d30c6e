#pragma once
// The instances of `mapfw dataset gen` and `mapfw dataset ddg`: maps (generated families or a
// file), agent counts and instance seeds, in eval's flag language: --maps FILE, --count K,
// --map-seed, --seeds as a list (0-9, or 0,5,7), --agents as a list. Older spellings kept:
// --maps-file FILE, and --maps K where K is a number and no such file exists (then the maps per
// family); --seeds S, a count in older mapfw, is refused for S > 0 with the list to write, so
// that it never silently means another set of seeds.
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mapfw/core/map_spec.hpp"

namespace mapfw::app {

struct TrainingSetArgs {
  std::string families = "random,mazes", maps_file, agents = "16,24,32", seeds = "0";
  int count = 8;
  uint64_t map_seed = 0;
};

void add_training_set_options(CLI::App* cmd, TrainingSetArgs& args);

struct TrainingSet {
  int count = 0;  // maps per family (or the first of the file), as given (--count, or the older --maps K)
  std::vector<MapSpec> maps;
  std::vector<int> agents;
  std::vector<uint64_t> seeds;
};
// Throws CommandFailed (exit 2) naming the option for a bad value.
TrainingSet training_set(const TrainingSetArgs& args);

}  // namespace mapfw::app
