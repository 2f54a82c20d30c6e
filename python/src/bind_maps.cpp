// Maps and instances (core): loading .map / maps.yaml / .scen, the generators, POGEMA's
// seeded starts and goals, distance tables.
#include <pybind11/stl.h>

#include "common.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/scen_io.hpp"

namespace mapfw::python {
namespace {

MapPtr wrap(MapSpec spec) { return std::make_shared<Map>(std::move(spec)); }

std::vector<MapPtr> wrap_all(std::vector<MapSpec> specs) {
  std::vector<MapPtr> out;
  out.reserve(specs.size());
  for (auto& s : specs) out.push_back(wrap(std::move(s)));
  return out;
}

// Nonzero = obstacle, POGEMA's `global_obstacles` convention.
MapPtr map_from_obstacles(const py::array& obstacles, const std::string& name) {
  if (obstacles.ndim() != 2) throw py::value_error("obstacles: expected a 2-d array (rows, cols)");
  const char kind = obstacles.dtype().kind();
  if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f')
    throw py::value_error("obstacles: expected a numeric or bool array, got dtype " + py::str(obstacles.dtype()).cast<std::string>());
  auto blocked = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(obstacles.attr("astype")("bool"));
  const int rows = static_cast<int>(blocked.shape(0)), cols = static_cast<int>(blocked.shape(1));
  if (rows <= 0 || cols <= 0) throw py::value_error("obstacles: the map is empty");
  std::vector<uint8_t> free(static_cast<size_t>(rows) * cols);
  for (size_t i = 0; i < free.size(); ++i) free[i] = blocked.data()[i] ? 0 : 1;
  MapSpec spec;
  spec.name = name;
  spec.grid = Grid(rows, cols, std::move(free));
  return wrap(std::move(spec));
}

py::array_t<int32_t> distance_array(const Map& map, const py::handle& goal) {
  const Grid& g = map.grid();
  const std::vector<CellId> cells = cells_from_array(g, py::array::ensure(goal).attr("reshape")(1, 2), "goal");
  if (!g.is_free(cells[0])) throw py::value_error("goal: the cell is an obstacle");
  const DistanceTable& table = map.distances()->table(cells[0]);
  std::vector<int32_t> out(static_cast<size_t>(g.size()));
  {
    py::gil_scoped_release release;
    table.complete();
    for (CellId v = 0; v < g.size(); ++v) {
      const int d = table.get(v);
      out[v] = d == kUnreachable ? -1 : d;
    }
  }
  return to_numpy(std::move(out), {g.rows(), g.cols()});
}

}  // namespace

void bind_maps(py::module_& m) {
  py::class_<Map, MapPtr>(m, "Map", "A grid map (row 0 on top) with POGEMA's optional start/target pools.")
      .def_static("from_obstacles", &map_from_obstacles, py::arg("obstacles"), py::arg("name") = "array",
                  "A map from a 2-d array whose nonzero entries are obstacles (POGEMA's global_obstacles).")
      .def_static(
          "from_ascii",
          [](const std::string& text, const std::string& name) { return wrap(parse_pogema_ascii(text, name, name)); },
          py::arg("text"), py::arg("name") = "ascii",
          "A map from POGEMA's ASCII format ('.' free, '#' obstacle, '@' start-only, '$' target-only, '!' neither).")
      .def_property_readonly("name", [](const Map& self) { return self.spec().name; })
      .def_property_readonly("rows", [](const Map& self) { return self.grid().rows(); })
      .def_property_readonly("cols", [](const Map& self) { return self.grid().cols(); })
      .def_property_readonly("shape", [](const Map& self) { return py::make_tuple(self.grid().rows(), self.grid().cols()); })
      .def_property_readonly("free_count", [](const Map& self) { return self.grid().free_count(); })
      .def_property_readonly("hash", [](const Map& self) { return hash_hex(self.grid().hash()); },
                             "The map's content hash (16 hex digits), as result rows name it.")
      .def_property_readonly(
          "obstacles",
          [](const Map& self) {
            const Grid& g = self.grid();
            std::vector<uint8_t> blocked(g.free_mask().size());
            for (size_t i = 0; i < blocked.size(); ++i) blocked[i] = g.free_mask()[i] ? 0 : 1;
            return to_numpy<uint8_t, bool>(std::move(blocked), {g.rows(), g.cols()});
          },
          "(rows, cols) bool array, True on obstacles.")
      .def_property_readonly("ascii", [](const Map& self) { return to_pogema_ascii(self.spec()); })
      .def_property_readonly("has_pools", [](const Map& self) { return self.spec().has_pools; })
      .def_property_readonly("start_pool", [](const Map& self) { return cells_to_array(self.grid(), self.spec().start_pool); })
      .def_property_readonly("target_pool", [](const Map& self) { return cells_to_array(self.grid(), self.spec().target_pool); })
      .def_property_readonly("fixed_starts", [](const Map& self) { return cells_to_array(self.grid(), self.spec().fixed_starts); })
      .def_property_readonly("fixed_targets", [](const Map& self) { return cells_to_array(self.grid(), self.spec().fixed_targets); })
      .def("distances", &distance_array, py::arg("goal"),
           "BFS distance of every cell to `goal` (row, col) as a (rows, cols) int32 array; -1 for obstacles and "
           "cells that cannot reach it.")
      .def("save", [](const Map& self, const std::string& path) { write_movingai_map(self.grid(), path); }, py::arg("path"),
           "Write as a MovingAI .map file.")
      .def("__repr__", [](const Map& self) {
        return "<mapfw.Map '" + self.spec().name + "' " + std::to_string(self.grid().rows()) + "x" +
               std::to_string(self.grid().cols()) + ", " + std::to_string(self.grid().free_count()) + " free cells>";
      });

  m.def("load_maps", [](const std::string& path) { return wrap_all(load_maps(path)); }, py::arg("path"),
        "Every map of a MovingAI .map file (one map, named after the file) or a POGEMA maps.yaml.");
  m.def(
      "load_map",
      [](const std::string& path, const std::string& name) {
        // The CLI's --map / --map-name rule and wording (app/cli_util.cpp:pick_map).
        auto maps = load_maps(path);
        if (maps.empty()) throw py::value_error("--map: '" + path + "' holds no map");
        if (name.empty()) return wrap(std::move(maps.front()));
        for (auto& spec : maps)
          if (spec.name == name) return wrap(std::move(spec));
        throw py::value_error("--map-name: no map '" + name + "' in " + path);
      },
      py::arg("path"), py::arg("name") = "", "One map of a .map or maps.yaml file: the one called `name`, else the first.");
  m.def(
      "save_maps_yaml",
      [](const std::vector<MapPtr>& maps, const std::string& path) {
        std::vector<MapSpec> specs;
        for (const auto& p : maps) specs.push_back(p->spec());
        write_maps_yaml(specs, path);
      },
      py::arg("maps"), py::arg("path"), "Write maps as one POGEMA maps.yaml.");
  m.def(
      "generate",
      [](const std::string& family, int count, uint64_t seed) { return wrap_all(generate_family(family, count, seed)); },
      py::arg("family"), py::arg("count") = 1, py::arg("seed") = 0,
      "`count` maps of a generated family (random, mazes, warehouse, puzzles, empty) for seeds seed, seed+1, ...");
  m.def("generator_families", &generator_families);
  m.def(
      "instance",
      [](const MapPtr& map, int agents, uint64_t seed) {
        if (agents <= 0) throw py::value_error("--agents: must be a positive number of agents");
        const Instance inst = make_instance(map->spec(), agents, seed);
        return py::make_tuple(cells_to_array(map->grid(), inst.starts), cells_to_array(map->grid(), inst.goals));
      },
      py::arg("map"), py::arg("agents"), py::arg("seed"),
      "POGEMA's seeded starts and goals for `agents` agents: (starts, goals), each (agents, 2) int32 (row, col). "
      "The same instance as `mapfw instance` and every evaluation.");
  m.def(
      "instance_from_scen",
      [](const MapPtr& map, const std::string& scen, int agents) {
        const Instance inst = instance_from_scen(map->grid(), read_scen(scen), agents, scen);
        check_instance(map->grid(), inst, scen);
        return py::make_tuple(cells_to_array(map->grid(), inst.starts), cells_to_array(map->grid(), inst.goals));
      },
      py::arg("map"), py::arg("scen"), py::arg("agents"), "The first `agents` rows of a MovingAI .scen file.");
  m.attr("INSTANCE_SCHEME") = kInstanceScheme;
}

}  // namespace mapfw::python
