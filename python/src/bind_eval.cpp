// The eval layer: any solver of the registry (greedy, pibt, lacam, the MAPF-World modes) as a
// step-wise policy in an Env, exactly as evaluations build it; benchmark suites as data.
#include <pybind11/stl.h>

#include "common.hpp"
#include "env.hpp"
#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/eval/suite.hpp"

namespace mapfw::python {
namespace {

class SolverPolicy {
 public:
  SolverPolicy(const std::string& solver, const std::string& model, int time_limit_ms, int threads) : name_(solver) {
    eval::SolverOptions o;
    o.time_limit_ms = time_limit_ms;
    o.model_path = model;
    o.threads = threads;
    policy_ = eval::make_solver(solver, o, models_);
  }
  void reset(const EnvPtr& env, uint64_t seed) {
    const Simulator* sims[] = {&env->sim};
    const uint64_t seeds[] = {seed};
    {
      py::gil_scoped_release release;  // LaCAM* plans the whole episode here
      policy_->reset(sims, seeds);
    }
    env_ = env;
    last_t_ = -1;
  }
  py::array_t<uint8_t> act(const EnvPtr& env) {
    if (env_.lock() != env) throw py::value_error("act: reset(env) first (this policy was reset with another env)");
    if (env->sim.done()) throw py::value_error("act: the episode is over");
    if (env->sim.t() == last_t_) throw py::value_error("act: one act per step (step the env first)");
    std::vector<std::vector<Action>> actions(1);
    actions[0].resize(static_cast<size_t>(env->sim.num_agents()));
    {
      py::gil_scoped_release release;
      const Simulator* sims[] = {&env->sim};
      const int slots[] = {0};
      policy_->act(sims, slots, actions);
    }
    last_t_ = env->sim.t();
    std::vector<uint8_t> out(actions[0].begin(), actions[0].end());
    return to_numpy(std::move(out), {static_cast<py::ssize_t>(out.size())});
  }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  eval::ModelCache models_;
  std::unique_ptr<BatchPolicy> policy_;
  std::weak_ptr<Env> env_;
  int last_t_ = -1;
};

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
  py::class_<SolverPolicy>(m, "Policy",
                           "A solver of the registry (`mapfw eval --list-solvers`) acting step by step in an Env, as "
                           "evaluations run it: pibt, lacam (plans at reset, then follows its plan), greedy, mapfw-*.")
      .def(py::init<const std::string&, const std::string&, int, int>(), py::arg("solver"), py::arg("model") = "",
           py::arg("time_limit_ms") = 1000, py::arg("threads") = 1)
      .def("reset", &SolverPolicy::reset, py::arg("env"), py::arg("seed") = 0,
           "Starts on env's current state (an evaluation passes the instance seed).")
      .def("act", &SolverPolicy::act, py::arg("env"), "One action per agent (uint8) for env's current step.")
      .def_property_readonly("solver", &SolverPolicy::name);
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
