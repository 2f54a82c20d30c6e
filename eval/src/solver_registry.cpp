#include "mapfw/eval/solver_registry.hpp"

#include <functional>
#include <stdexcept>

#include "mapfw/eval/greedy_policy.hpp"
#if MAPFW_SOLVERS_AVAILABLE
#include "mapfw/solvers/pibt_policy.hpp"
#endif

namespace mapfw::eval {

namespace {

struct Entry {
  SolverInfo info;
  std::function<std::unique_ptr<BatchPolicy>(const SolverOptions&)> make;
};

std::unique_ptr<BatchPolicy> per_episode(PolicyFactory f) { return std::make_unique<PerEpisodeBatch>(std::move(f)); }

const std::vector<Entry>& entries() {
  static const std::vector<Entry> all = [] {
    std::vector<Entry> e;
    e.push_back({{"greedy", "each agent steps along its own shortest path, ignoring the others"},
                 [](const SolverOptions&) { return per_episode([] { return std::make_unique<GreedyPolicy>(); }); }});
#if MAPFW_SOLVERS_AVAILABLE
    e.push_back({{"pibt", "PIBT with swap, one step per simulator step (priorities carried over)"},
                 [](const SolverOptions&) { return per_episode([] { return make_pibt_policy(); }); }});
    e.push_back({{"lacam", "LaCAM* plans once per episode within the time limit, then the agents follow the plan"},
                 [](const SolverOptions& o) {
                   SolveOptions so;
                   so.time_limit_ms = o.time_limit_ms;
                   so.threads = o.threads;
                   return per_episode([so] { return make_lacam_policy(so); });
                 }});
#endif
    return e;
  }();
  return all;
}

}  // namespace

std::vector<SolverInfo> list_solvers() {
  std::vector<SolverInfo> out;
  for (const auto& e : entries()) out.push_back(e.info);
  return out;
}

bool solver_exists(const std::string& name) {
  for (const auto& e : entries())
    if (e.info.name == name) return true;
  return false;
}

std::unique_ptr<BatchPolicy> make_solver(const std::string& name, const SolverOptions& options) {
  for (const auto& e : entries())
    if (e.info.name == name) return e.make(options);
  std::string known;
  for (const auto& e : entries()) known += (known.empty() ? "" : ", ") + e.info.name;
  throw std::invalid_argument("unknown solver '" + name + "' (known: " + known + ")");
}

}  // namespace mapfw::eval
