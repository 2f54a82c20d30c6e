// mapfw gen-maps: write generated maps as DIR/maps.yaml plus one MovingAI .map per map, POGEMA-style
// warehouses of other sizes (`--warehouse-layout R,B,L,F`, repeatable) the same way, or one MovingAI
// warehouse map (`--movingai-warehouse C,R,L,H,W`) as DIR/warehouse-C-R-L-H-W.map.
#include <filesystem>
#include <iostream>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/movingai_warehouse.hpp"

namespace {

struct Options {
  std::string family, movingai_warehouse, out;
  std::vector<std::string> warehouse_layouts;
  int count = 16;
  uint64_t seed = 0;
};

void write_maps(const std::vector<mapfw::MapSpec>& maps, const std::string& out) {
  std::filesystem::create_directories(out);
  for (const auto& m : maps) mapfw::write_movingai_map(m.grid, (std::filesystem::path(out) / (m.name + ".map")).string());
  mapfw::write_maps_yaml(maps, (std::filesystem::path(out) / "maps.yaml").string());
}

void write_family(const Options& o) {
  auto maps = mapfw::app::load_or_generate_maps("", o.family, o.count, o.seed);
  write_maps(maps, o.out);
  long free = 0, cells = 0;
  for (const auto& m : maps) free += m.grid.free_count(), cells += m.grid.size();
  std::cout << "wrote " << maps.size() << " " << o.family << " map(s) to " << o.out << "/ (maps.yaml and .map files), mean free ratio "
            << (cells ? static_cast<double>(free) / cells : 0.0) << "\n";
}

// The layout of `--family warehouse` with other numbers, for training maps in the style of the
// benchmark's warehouse that are not the benchmark's own map (its defaults are 8,3,10,7).
void write_warehouse_layouts(const Options& o) {
  std::vector<mapfw::MapSpec> maps;
  for (const auto& layout : o.warehouse_layouts) {
    const std::vector<int> n = mapfw::app::parse_int_list(layout, "--warehouse-layout");
    if (n.size() != 4)
      throw mapfw::InputError("--warehouse-layout", 0,
                              "expected R,B,L,F (shelf rows, blocks per row, block length, flank columns), got '" +
                                  layout + "'");
    mapfw::MapSpec m;
    try {
      m = mapfw::generate_warehouse({n[0], n[1], n[2], n[3]}, 0);
    } catch (const std::invalid_argument& e) {
      throw mapfw::InputError("--warehouse-layout", 0, "'" + layout + "': " + e.what());
    }
    m.name = "warehouse-" + std::to_string(n[0]) + "-" + std::to_string(n[1]) + "-" + std::to_string(n[2]) + "-" +
             std::to_string(n[3]);
    for (const auto& earlier : maps)
      if (earlier.name == m.name) throw mapfw::InputError("--warehouse-layout", 0, "'" + layout + "' is given twice");
    maps.push_back(std::move(m));
  }
  write_maps(maps, o.out);
  std::cout << "wrote " << maps.size() << " warehouse layout(s) to " << o.out << "/ (maps.yaml and .map files):";
  for (const auto& m : maps) std::cout << " " << m.name << " (" << m.grid.rows() << " x " << m.grid.cols() << ")";
  std::cout << "\n";
}

void write_movingai_warehouse(const Options& o) {
  const std::vector<int> n = mapfw::app::parse_int_list(o.movingai_warehouse, "--movingai-warehouse");
  if (n.size() != 5)
    throw mapfw::InputError("--movingai-warehouse", 0,
                            "expected C,R,L,H,W (shelf columns, shelf rows, shelf length, shelf height, corridor "
                            "width), got '" + o.movingai_warehouse + "'");
  const mapfw::MovingAIWarehouseParams params{n[0], n[1], n[2], n[3], n[4]};
  mapfw::Grid grid;
  try {
    grid = mapfw::generate_movingai_warehouse(params);
  } catch (const std::invalid_argument& e) {
    throw mapfw::InputError("--movingai-warehouse", 0, e.what());
  }
  std::filesystem::create_directories(o.out);
  const std::string path = (std::filesystem::path(o.out) / (mapfw::movingai_warehouse_name(params) + ".map")).string();
  mapfw::write_movingai_map(grid, path, 'T');  // MovingAI's warehouse files mark shelves and border with T
  std::cout << "wrote " << path << " (" << grid.rows() << " x " << grid.cols() << ", " << grid.free_count()
            << " free cells)\n";
}

const bool registered = mapfw::app::register_command({"gen-maps", [](CLI::App& root) {
  auto opts = std::make_shared<Options>();
  auto* cmd = root.add_subcommand(
      "gen-maps", "Generate maps of a family (random, mazes, warehouse, puzzles, empty), warehouse layouts, or one MovingAI warehouse map");
  auto* family = cmd->add_option("--family", opts->family, "map family");
  auto* warehouse = cmd->add_option(
      "--movingai-warehouse", opts->movingai_warehouse,
      "C,R,L,H,W: write MovingAI's warehouse-C-R-L-H-W.map (e.g. 20,40,10,2,2; not the POGEMA-style "
      "`--family warehouse`)");
  auto* layouts = cmd->add_option("--warehouse-layout", opts->warehouse_layouts,
                                  "R,B,L,F: a POGEMA-style warehouse with R shelf rows, B blocks per row, blocks "
                                  "of L cells, F flank columns (F = 3k+1; `--family warehouse` is 8,3,10,7); "
                                  "repeat for several maps in one maps.yaml");
  family->excludes(warehouse);
  layouts->excludes(family);
  layouts->excludes(warehouse);
  // A MovingAI warehouse or a warehouse layout is one map per set of numbers and has no seed.
  auto* count = cmd->add_option("--count", opts->count, "number of maps (map seeds S..S+count-1)")
                    ->capture_default_str()
                    ->check(mapfw::app::within(mapfw::app::kMapsBound));
  // --map-seed as in eval, submit, dataset and solve; --seed stays for older scripts.
  auto* seed = cmd->add_option("--map-seed,--seed", opts->seed, "S, the seed of the first map (--seed: older spelling)")
                   ->capture_default_str();
  for (auto* fixed : {warehouse, layouts}) fixed->excludes(count), fixed->excludes(seed);
  cmd->add_option("--out", opts->out, "output directory")->required();
  cmd->callback([opts, family, warehouse, layouts] {
    if (family->count() == 0 && warehouse->count() == 0 && layouts->count() == 0)
      throw mapfw::app::CommandFailed(
          "give --family NAME or --movingai-warehouse C,R,L,H,W or --warehouse-layout R,B,L,F", mapfw::ExitCode::Usage);
    if (warehouse->count() > 0) write_movingai_warehouse(*opts);
    else if (layouts->count() > 0) write_warehouse_layouts(*opts);
    else write_family(*opts);
  });
}, 20});

}  // namespace
