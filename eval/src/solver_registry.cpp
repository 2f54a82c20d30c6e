#include "mapfw/eval/solver_registry.hpp"

#include <functional>
#include <stdexcept>

#include "mapfw/eval/greedy_policy.hpp"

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
