// The eval layer: any solver of the registry (greedy, pibt, lacam, the MAPF-World modes) as a
// step-wise policy in an Env, exactly as evaluations build it; benchmark suites as data.
#include <pybind11/stl.h>

#include "common.hpp"
#include "env.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/eval/suite.hpp"

namespace mapfw::python {

// A solver of the registry with the model cache it was made with (kept alive beside it).
std::unique_ptr<EnvPolicy> registry_policy(const std::string& solver, const std::string& model, int time_limit_ms,
                                           int threads, const std::string& precision) {
  eval::SolverOptions o;
  o.time_limit_ms = time_limit_ms;
  o.model_path = model;
  o.threads = threads;
  try {
    o.precision = model::parse_precision(precision);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("precision: ") + e.what());
  }
  auto models = std::make_shared<eval::ModelCache>();
  auto policy = eval::make_solver(solver, o, *models);
  return std::make_unique<EnvPolicy>(std::move(policy), eval::canonical_solver_name(solver), std::move(models));
}

namespace {

py::dict suite_to_py(const eval::Suite& suite) {
  py::list families;
  for (const auto& f : suite.families) {
    py::dict d;
    d["name"] = f.name;
    std::vector<MapPtr> maps;
    for (const auto& m : f.maps) maps.push_back(std::make_shared<Map>(m));
    d["maps"] = maps;
    d["agents"] = f.agents;
    d["seeds"] = f.seeds;
    d["horizon"] = f.sim.max_steps;
    d["finish"] = f.sim.on_target == OnTarget::Finish;
    families.append(d);
  }
  py::dict d;
  d["name"] = suite.name;
  d["source"] = suite.source;
  d["families"] = families;
  d["solvers"] = suite.solvers;
  d["notes"] = suite.notes;
  return d;
}

}  // namespace

void bind_eval(py::module_& m) {
  m.def("solvers", [] {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& s : eval::list_solvers()) out.emplace_back(s.name, s.description);
    return out;
  }, "The solver registry: (name, description) pairs.");
  m.def(
      "load_suite",
      [](const std::string& name_or_path, const std::vector<std::string>& map_files) {
        eval::SuiteOptions o;
        o.map_files = map_files;
        return suite_to_py(eval::load_suite(name_or_path, o));
      },
      py::arg("suite"), py::arg("map_files") = std::vector<std::string>{},
      "A built-in suite or a suite / pogema-toolbox config file (`mapfw eval --suite`): {name, source, families: "
      "[{name, maps, agents, seeds, horizon, finish}], solvers, notes}.");
}

}  // namespace mapfw::python
