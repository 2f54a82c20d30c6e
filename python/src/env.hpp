#pragma once
// The simulator as Python's Env: one episode with POGEMA's soft collisions (core's
// Simulator), and the episode's tokenizer (the tokens layer's ObservationEncoder)
// kept at the same step, so that the observations of any step are one call away.
// Both read the map's one distance cache.
#include <memory>

#include "common.hpp"
#include "mapfw/core/simulator.hpp"
#include "mapfw/tokens/encoder.hpp"

namespace mapfw::python {

struct Env {
  Env(MapPtr map_, Instance inst, SimConfig config)
      : map(std::move(map_)), sim(map->grid(), std::move(inst), config, map->distances()), encoder(map->distances()) {
    encoder.reset(sim);
  }
  void step(const std::vector<Action>& actions) {
    sim.step(actions);
    encoder.step(sim);
  }

  MapPtr map;
  Simulator sim;
  tokens::ObservationEncoder encoder;
  // Bumped by every new episode state that policies attached to this env must not carry over.
  uint64_t episode = 0;
};
using EnvPtr = std::shared_ptr<Env>;

// The metrics of the episode so far as a dict (csr, isr, soc, makespan, steps).
py::dict metrics_dict(const EpisodeMetrics& m);
// (agents, 256) int8 observations of every agent of the env's current step.
py::array_t<int8_t> observations_of(const Env& env, int threads);

}  // namespace mapfw::python
