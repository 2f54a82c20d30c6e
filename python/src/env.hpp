#pragma once
// The simulator as Python's Env: one episode with POGEMA's soft collisions (core's
// Simulator), and the episode's tokenizer (the tokens layer's ObservationEncoder)
// kept at the same step, so that the observations of any step are one call away.
// Both read the map's one distance cache.
#include <memory>
#include <string>

#include "common.hpp"
#include "mapfw/core/policy.hpp"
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
};
using EnvPtr = std::shared_ptr<Env>;

// A step-wise batch policy (core's BatchPolicy: a solver of the registry, a MAPF-World mode) acting
// in one Env at a time, reset with it: Python's mapfw.Policy. `keep` holds what the policy needs to
// outlive it (the registry's model cache).
class EnvPolicy {
 public:
  EnvPolicy(std::unique_ptr<BatchPolicy> policy, std::string solver, std::shared_ptr<void> keep = nullptr)
      : keep_(std::move(keep)), policy_(std::move(policy)), solver_(std::move(solver)) {}
  // Starts on env's current state (histories from here; LaCAM* plans the episode here).
  void reset(const EnvPtr& env, uint64_t seed);
  // One action per agent for env's current step; once per step.
  py::array_t<uint8_t> act(const EnvPtr& env);
  // Whether this policy continues the episode of `env` at its current step.
  bool continues(const EnvPtr& env) const { return env_.lock() == env && env->sim.t() == last_t_ + 1; }
  const std::string& solver() const { return solver_; }

 private:
  std::shared_ptr<void> keep_;  // declared first: destroyed after the policy
  std::unique_ptr<BatchPolicy> policy_;
  std::string solver_;
  std::weak_ptr<Env> env_;
  int last_t_ = -1;
};

// mapfw.Policy(solver, model, time_limit_ms, threads, precision): a solver of the eval layer's registry, as
// evaluations build it (bind_eval.cpp; the service build only).
std::unique_ptr<EnvPolicy> registry_policy(const std::string& solver, const std::string& model, int time_limit_ms,
                                           int threads, const std::string& precision);

// The metrics of the episode so far as a dict (csr, isr, soc, makespan, steps).
py::dict metrics_dict(const EpisodeMetrics& m);
// (agents, 256) int8 observations of every agent of the env's current step.
py::array_t<int8_t> observations_of(const Env& env, int threads);

}  // namespace mapfw::python
