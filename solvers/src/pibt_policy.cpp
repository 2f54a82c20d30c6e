#include "mapfw/solvers/pibt_policy.hpp"

#include <algorithm>
#include <optional>

#include "mapfw/solvers/pibt_stepper.hpp"
#include "mapfw/solvers/solvers.hpp"

namespace mapfw::solvers {
namespace {

class PibtPolicy final : public Policy {
 public:
  void reset(const Simulator& sim, uint64_t seed) override { stepper_.emplace(sim, seed, /*swap=*/true); }
  void act(const Simulator& sim, std::vector<Action>& actions) override { stepper_->act(sim, actions); }

 private:
  std::optional<PibtStepper> stepper_;
};

class LacamPolicy final : public Policy {
 public:
  explicit LacamPolicy(SolveOptions options) : options_(options) {}

  void reset(const Simulator& sim, uint64_t seed) override {
    SolveOptions options = options_;
    options.seed = seed;
    // Plan from where the agents stand now (normally the instance's starts).
    Instance inst = sim.instance();
    inst.starts = sim.positions();
    const auto distances = sim.distances_or_new();  // the plan's and the fallback's
    plan_ = solve_lacam(sim.grid(), inst, options, distances).solution;
    start_t_ = sim.t();
    fallback_.emplace(sim, seed, /*swap=*/true, distances);
  }

  void act(const Simulator& sim, std::vector<Action>& actions) override {
    const int n = sim.num_agents();
    const size_t t = static_cast<size_t>(sim.t() - start_t_);
    if (!plan_.empty() && t < plan_.size() && plan_[t] == sim.positions()) {
      const Config& next = plan_[std::min(t + 1, plan_.size() - 1)];
      actions.resize(n);
      for (int i = 0; i < n; ++i) {
        actions[i] = static_cast<Action>(sim.grid().action_between(sim.positions()[i], next[i]));
      }
      return;
    }
    fallback_->act(sim, actions);
  }

 private:
  SolveOptions options_;
  Solution plan_;
  int start_t_ = 0;
  std::optional<PibtStepper> fallback_;
};

}  // namespace

std::unique_ptr<Policy> make_pibt_policy() { return std::make_unique<PibtPolicy>(); }

std::unique_ptr<Policy> make_lacam_policy(const SolveOptions& options) {
  return std::make_unique<LacamPolicy>(options);
}

}  // namespace mapfw::solvers
