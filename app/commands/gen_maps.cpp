// mapfw gen-maps: write generated maps as DIR/maps.yaml plus one MovingAI .map per map.
#include <filesystem>
#include <iostream>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/map_io.hpp"

namespace {

struct Options {
  std::string family, out;
  int count = 16;
  uint64_t seed = 0;
};

void run(const Options& o) {
  auto maps = mapfw::app::load_or_generate_maps("", o.family, o.count, o.seed);
  std::filesystem::create_directories(o.out);
  for (const auto& m : maps) mapfw::write_movingai_map(m.grid, (std::filesystem::path(o.out) / (m.name + ".map")).string());
  mapfw::write_maps_yaml(maps, (std::filesystem::path(o.out) / "maps.yaml").string());
  long free = 0, cells = 0;
  for (const auto& m : maps) free += m.grid.free_count(), cells += m.grid.size();
  std::cout << "wrote " << maps.size() << " " << o.family << " map(s) to " << o.out << "/ (maps.yaml and .map files), mean free ratio "
            << (cells ? static_cast<double>(free) / cells : 0.0) << "\n";
}

const bool registered = mapfw::app::register_command({"gen-maps", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand("gen-maps", "Generate maps of a family (random, mazes, warehouse, puzzles, empty)");
  cmd->add_option("--family", opts->family, "map family")->required();
  cmd->add_option("--count", opts->count, "number of maps (seeds seed..seed+count-1)")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", opts->seed, "first seed");
  cmd->add_option("--out", opts->out, "output directory")->required();
  cmd->callback([opts] { run(*opts); });
}, 20});

}  // namespace
