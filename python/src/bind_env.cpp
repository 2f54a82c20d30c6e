// The simulator (core's Simulator, POGEMA's soft collision system) as mapfw.Env.
#include <pybind11/stl.h>

#include "env.hpp"
#include "mapfw/tokens/vocab.hpp"

namespace mapfw::python {

py::dict metrics_dict(const EpisodeMetrics& m) {
  py::dict d;
  d["csr"] = m.csr;
  d["isr"] = m.isr;
  d["soc"] = m.soc;
  d["makespan"] = m.makespan;
  d["steps"] = m.steps;
  return d;
}

py::array_t<int8_t> observations_of(const Env& env, int threads) {
  const size_t n = static_cast<size_t>(env.sim.num_agents());
  std::vector<uint8_t> tokens(n * tokens::kSeqLen);
  {
    py::gil_scoped_release release;
    env.encoder.encode_all(tokens, {}, threads);
  }
  return to_numpy<uint8_t, int8_t>(std::move(tokens), {static_cast<py::ssize_t>(n), tokens::kSeqLen});
}

void EnvPolicy::reset(const EnvPtr& env, uint64_t seed) {
  const Simulator* sims[] = {&env->sim};
  const uint64_t seeds[] = {seed};
  {
    py::gil_scoped_release release;
    policy_->reset(sims, seeds);
  }
  env_ = env;
  last_t_ = -1;
}

py::array_t<uint8_t> EnvPolicy::act(const EnvPtr& env) {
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

namespace {

py::array_t<bool> on_goal_array(const Simulator& sim) {
  std::vector<uint8_t> on(static_cast<size_t>(sim.num_agents()));
  for (int i = 0; i < sim.num_agents(); ++i) on[i] = sim.on_goal(i) ? 1 : 0;
  return to_numpy<uint8_t, bool>(std::move(on), {sim.num_agents()});
}

OnTarget on_target_of(const std::string& name) {
  if (name == "nothing") return OnTarget::Nothing;
  if (name == "finish") return OnTarget::Finish;
  throw py::value_error("on_target: expected 'nothing' or 'finish', got '" + name + "'");
}

}  // namespace

void bind_env(py::module_& m) {
  py::class_<EnvPolicy>(m, "Policy",
                        "A step-wise policy acting in one Env: a solver of the registry (`mapfw.Policy(solver, ...)`, "
                        "where the service is built) or a MAPF-World mode (`Model.policy(...)`).")
#ifdef MAPFW_PYTHON_SERVICE
      .def(py::init(&registry_policy), py::arg("solver"), py::arg("model") = "", py::arg("time_limit_ms") = 1000,
           py::arg("threads") = 1, py::arg("precision") = "fp32",
           "A solver of the registry (`solvers()`, `mapfw eval --list-solvers`); precision: a model's, as `mapfw eval "
           "--precision`.")
#endif
      .def("reset", &EnvPolicy::reset, py::arg("env"), py::arg("seed") = 0,
           "Starts on env's current state (histories from here; LaCAM* plans the episode here). seed: an "
           "evaluation passes the instance seed.")
      .def("act", &EnvPolicy::act, py::arg("env"), "One action per agent (uint8) for env's current step.")
      .def_property_readonly("solver", &EnvPolicy::solver, "The name results record.");

  py::class_<Env, EnvPtr>(m, "Env",
                          "One episode of the step simulator with POGEMA's soft collision system (swaps cancelled, "
                          "contested or blocked moves reverted to wait, the lowest index winning a contested free cell).")
      .def(py::init([](const MapPtr& map, const py::handle& starts, const py::handle& goals, int horizon,
                       const std::string& on_target) {
             if (horizon <= 0) throw py::value_error("horizon: must be positive, got " + std::to_string(horizon));
             Instance inst = instance_from_arrays(map->grid(), starts, goals, "Env");
             return std::make_shared<Env>(map, std::move(inst), SimConfig{on_target_of(on_target), horizon});
           }),
           py::arg("map"), py::arg("starts"), py::arg("goals"), py::arg("horizon") = 128, py::arg("on_target") = "nothing",
           "starts, goals: (agents, 2) integer arrays of (row, col); horizon: POGEMA's max_episode_steps.")
      .def(
          "step",
          [](Env& self, const py::handle& actions) {
            self.step(actions_from_array(actions, static_cast<size_t>(self.sim.num_agents()), "actions"));
            return py::make_tuple(cells_to_array(self.sim.grid(), self.sim.positions()), on_goal_array(self.sim),
                                  self.sim.done(), metrics_dict(self.sim.metrics()));
          },
          py::arg("actions"),
          "Applies one joint action (0 wait, 1 up, 2 down, 3 left, 4 right per agent). Returns (positions, on_goal, "
          "done, metrics): (agents, 2) int32, (agents,) bool, bool, dict of csr, isr, soc, makespan, steps.")
      .def("observations", &observations_of, py::arg("threads") = 1,
           "MAPF-GPT observations of every agent at this step: (agents, 256) int8 token ids.")
      .def("metrics", [](const Env& self) { return metrics_dict(self.sim.metrics()); })
      .def_property_readonly("map", [](const Env& self) { return self.map; })
      .def_property_readonly("positions", [](const Env& self) { return cells_to_array(self.sim.grid(), self.sim.positions()); })
      .def_property_readonly("starts", [](const Env& self) { return cells_to_array(self.sim.grid(), self.sim.instance().starts); })
      .def_property_readonly("goals", [](const Env& self) { return cells_to_array(self.sim.grid(), self.sim.goals()); })
      .def_property_readonly("on_goal", [](const Env& self) { return on_goal_array(self.sim); })
      .def_property_readonly(
          "executed",
          [](const Env& self) {
            std::vector<uint8_t> a(self.sim.executed().begin(), self.sim.executed().end());
            return to_numpy(std::move(a), {self.sim.num_agents()});
          },
          "The actions the last step executed (wait where a move was reverted), uint8.")
      .def_property_readonly("t", [](const Env& self) { return self.sim.t(); })
      .def_property_readonly("done", [](const Env& self) { return self.sim.done(); })
      .def_property_readonly("horizon", [](const Env& self) { return self.sim.config().max_steps; })
      .def_property_readonly("num_agents", [](const Env& self) { return self.sim.num_agents(); })
      .def("__repr__", [](const Env& self) {
        return "<mapfw.Env " + std::to_string(self.sim.num_agents()) + " agents on '" + self.map->spec().name + "', t=" +
               std::to_string(self.sim.t()) + "/" + std::to_string(self.sim.config().max_steps) + ">";
      });
}

}  // namespace mapfw::python
