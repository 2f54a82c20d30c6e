// Tokens (tokens layer): MAPF-GPT observations of every agent in one call, world-model
// targets, SRE inputs, (o_t, o_{t+1}, a_t) rows of a plan, the readable view.
#include <pybind11/stl.h>

#include "common.hpp"
#include "mapfw/core/plan.hpp"
#include "mapfw/tokens/decoder.hpp"
#include "mapfw/tokens/encoder.hpp"
#include "mapfw/tokens/expert_data.hpp"
#include "mapfw/tokens/sre.hpp"
#include "mapfw/tokens/world_targets.hpp"

namespace mapfw::python {
namespace {

namespace tk = tokens;

// An episode's tokenizer driven from Python: positions and executed actions in, tokens out.
struct Observer {
  Observer(MapPtr map_, const py::handle& positions, const py::handle& goals) : map(std::move(map_)), encoder(map->distances()) {
    reset(positions, goals);
  }
  void reset(const py::handle& positions, const py::handle& goals) {
    const auto p = cells_from_array(map->grid(), positions, "positions");
    const auto g = cells_from_array(map->grid(), goals, "goals");
    if (p.size() != g.size())
      throw py::value_error("positions and goals: " + std::to_string(p.size()) + " positions but " + std::to_string(g.size()) + " goals");
    encoder.reset(p, g);
  }
  MapPtr map;
  tk::ObservationEncoder encoder;
};

py::array_t<int8_t> encode_all(const tk::ObservationEncoder& enc, int threads, py::array_t<int32_t>* slots_out) {
  const size_t n = static_cast<size_t>(enc.num_agents());
  std::vector<uint8_t> tokens(n * tk::kSeqLen);
  std::vector<int32_t> slots(slots_out ? n * tk::kMaxAgents : 0);
  {
    py::gil_scoped_release release;
    enc.encode_all(tokens, slots, threads);
  }
  if (slots_out) *slots_out = to_numpy(std::move(slots), {static_cast<py::ssize_t>(n), tk::kMaxAgents});
  return to_numpy<uint8_t, int8_t>(std::move(tokens), {static_cast<py::ssize_t>(n), tk::kSeqLen});
}

py::object observer_observations(const Observer& self, int threads, bool with_slots) {
  if (!with_slots) return encode_all(self.encoder, threads, nullptr);
  py::array_t<int32_t> slots;
  auto tokens = encode_all(self.encoder, threads, &slots);
  return py::make_tuple(tokens, slots);
}

void observer_step(Observer& self, const py::handle& positions, const py::handle& executed, const py::object& active) {
  const auto p = cells_from_array(self.map->grid(), positions, "positions");
  const auto a = actions_from_array(executed, p.size(), "executed");
  if (static_cast<int>(p.size()) != self.encoder.num_agents())
    throw py::value_error("positions: " + std::to_string(p.size()) + " positions for " +
                          std::to_string(self.encoder.num_agents()) + " agents");
  std::vector<uint8_t> act;
  if (!active.is_none()) {
    auto arr = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(active);
    if (!arr || arr.ndim() != 1 || static_cast<size_t>(arr.shape(0)) != p.size())
      throw py::value_error("active: expected one bool per agent");
    act.assign(arr.data(), arr.data() + p.size());
  }
  self.encoder.step(p, a, act);
}

py::tuple world_targets(const py::handle& obs, const py::handle& next) {
  py::object hold_a, hold_b;
  const auto [a, n] = tokens_view(obs, hold_a, "obs");
  const auto [b, m] = tokens_view(next, hold_b, "next_obs");
  if (n != m) throw py::value_error("obs and next_obs: " + std::to_string(n) + " and " + std::to_string(m) + " rows");
  std::vector<int16_t> target(n * tk::kSeqLen);
  std::vector<uint8_t> region(n * tk::kSeqLen);
  tk::world_targets({a, n * tk::kSeqLen}, {b, n * tk::kSeqLen}, target, region);
  const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(n), tk::kSeqLen};
  return py::make_tuple(to_numpy(std::move(target), shape), to_numpy(std::move(region), shape));
}

tk::SreConvention convention_of(const std::string& name) {
  if (name == "paper") return tk::SreConvention::Paper;
  if (name == "release") return tk::SreConvention::Release;
  throw py::value_error("convention: expected 'paper' or 'release', got '" + name + "'");
}

py::array_t<float> sre(const py::handle& obs, const std::string& convention) {
  py::object hold;
  const auto [a, n] = tokens_view(obs, hold, "tokens");
  const auto conv = convention_of(convention);
  std::vector<float> out(n * tk::kSeqLen * tk::kSreDims);
  for (size_t i = 0; i < n; ++i)
    tk::sre_features({a + i * tk::kSeqLen, static_cast<size_t>(tk::kSeqLen)},
                     std::span(out).subspan(i * tk::kSeqLen * tk::kSreDims, tk::kSeqLen * tk::kSreDims), conv);
  return to_numpy(std::move(out), {static_cast<py::ssize_t>(n), tk::kSeqLen, tk::kSreDims});
}

// Per-agent paths (agents, T+1, 2) -> the solver's configurations.
Solution solution_from_paths(const Grid& grid, const py::handle& paths, int agents) {
  py::array arr = py::array::ensure(paths);
  if (!arr || arr.ndim() != 3 || arr.shape(2) != 2 || arr.shape(0) != agents)
    throw py::value_error("paths: expected shape (" + std::to_string(agents) + ", T+1, 2) of (row, col)");
  std::vector<std::vector<CellId>> per_agent(static_cast<size_t>(agents));
  for (int i = 0; i < agents; ++i)
    per_agent[i] = cells_from_array(grid, arr[py::int_(i)], "paths[" + std::to_string(i) + "]");
  return paths_to_solution(per_agent);
}

py::dict plan_rows(const MapPtr& map, const py::handle& starts, const py::handle& goals, const py::handle& paths,
                   int horizon) {
  const Instance inst = instance_from_arrays(map->grid(), starts, goals, "plan_rows");
  const Solution sol = solution_from_paths(map->grid(), paths, inst.size());
  tk::EpisodeRows rows;
  {
    py::gil_scoped_release release;
    rows = tk::rows_from_plan(map->grid(), inst, sol, horizon, tk::ShardEpisode{}, map->distances());
  }
  if (!rows.ok()) throw py::value_error("paths: " + rows.status);
  const auto n = static_cast<py::ssize_t>(rows.rows.size());
  py::dict d;
  d["obs"] = to_numpy<uint8_t, int8_t>(std::move(rows.rows.obs), {n, tk::kSeqLen});
  d["next_obs"] = to_numpy<uint8_t, int8_t>(std::move(rows.rows.next_obs), {n, tk::kSeqLen});
  d["action"] = to_numpy(std::move(rows.rows.action), {n});
  d["agent"] = to_numpy(std::move(rows.rows.agent), {n});
  d["step"] = to_numpy(std::move(rows.rows.step), {n});
  return d;
}

std::string render(const py::handle& obs) {
  py::object hold;
  const auto [a, n] = tokens_view(obs, hold, "tokens");
  if (n != 1) throw py::value_error("tokens: render takes one observation (256 ids), got " + std::to_string(n));
  return tk::render(tk::decode({a, static_cast<size_t>(tk::kSeqLen)}));
}

}  // namespace

void bind_tokens(py::module_& m) {
  py::class_<Observer>(m, "Observer",
                       "An episode's MAPF-GPT tokenizer: the executed-move histories and greedy bits of every agent, "
                       "advanced step by step; observations of all agents in one call.")
      .def(py::init<MapPtr, const py::handle&, const py::handle&>(), py::arg("map"), py::arg("positions"), py::arg("goals"))
      .def("reset", &Observer::reset, py::arg("positions"), py::arg("goals"), "Back to t = 0 (histories 'n').")
      .def("step", &observer_step, py::arg("positions"), py::arg("executed"), py::arg("active") = py::none(),
           "One step: the positions after it and the actions actually executed (wait where a move was reverted).")
      .def("observations", &observer_observations, py::arg("threads") = 1, py::arg("slots") = false,
           "(agents, 256) int8 token ids; with slots=True also (agents, 13) int32, the agent shown in each block (-1: none).")
      .def_property_readonly("t", [](const Observer& self) { return self.encoder.t(); })
      .def_property_readonly("num_agents", [](const Observer& self) { return self.encoder.num_agents(); });

  m.def(
      "observations",
      [](const MapPtr& map, const py::handle& positions, const py::handle& goals, int threads) {
        const Observer obs(map, positions, goals);
        return encode_all(obs.encoder, threads, nullptr);
      },
      py::arg("map"), py::arg("positions"), py::arg("goals"), py::arg("threads") = 1,
      "Observations of every agent of one state at t = 0 (no history): (agents, 256) int8.");
  m.def("world_targets", &world_targets, py::arg("obs"), py::arg("next_obs"),
        "World-model targets of rows (o_t, o_{t+1}): (target_logit int16 (n, 256), -1 where ignored; region uint8 (n, 256)).");
  m.def("sre", &sre, py::arg("tokens"), py::arg("convention") = "paper",
        "Spatial Relational Encoding inputs (r, sin, cos) of observations: float32 (n, 256, 3).");
  m.def("plan_rows", &plan_rows, py::arg("map"), py::arg("starts"), py::arg("goals"), py::arg("paths"),
        py::arg("horizon") = 128,
        "The (o_t, o_{t+1}, a_t) rows of a plan, as the expert data holds them: dict of obs, next_obs ((rows, 256) "
        "int8), action (uint8), agent, step (uint16). The plan is validated and replayed; ValueError says why one is refused.");
  m.def("render", &render, py::arg("tokens"), "One observation decoded as text (window and agent blocks).");
  m.attr("VOCAB_SIZE") = tk::kVocabSize;
  m.attr("SEQ_LEN") = tk::kSeqLen;
}

}  // namespace mapfw::python
