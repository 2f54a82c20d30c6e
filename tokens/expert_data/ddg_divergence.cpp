// Where a rollout goes wrong: jumps of the projected makespan between probes.
#include <algorithm>
#include <cstdlib>

#include "mapfw/tokens/ddg.hpp"

namespace mapfw::tokens {

std::vector<Divergence> find_divergences(const std::vector<int>& probe_t, const std::vector<int>& probe_makespan,
                                         bool model_solved, int min_jump, int max_divergences, int min_gap) {
  // Projected makespan at probe k: t_k + the expert's remaining makespan. A probe
  // without a plan is passed over: the segment runs to the next known probe.
  std::vector<Divergence> all;
  int last = -1;
  for (size_t k = 0; k < probe_t.size(); ++k) {
    if (probe_makespan[k] < 0) continue;
    if (last >= 0) {
      const int jump = (probe_t[k] + probe_makespan[k]) - (probe_t[last] + probe_makespan[last]);
      all.push_back({last, jump});
    }
    last = static_cast<int>(k);
  }
  std::stable_sort(all.begin(), all.end(), [](const Divergence& a, const Divergence& b) { return a.jump > b.jump; });
  std::vector<Divergence> out;
  for (const Divergence& d : all) {
    if (static_cast<int>(out.size()) >= max_divergences || d.jump <= min_jump) break;  // sorted: no larger jump follows
    const bool apart = std::all_of(out.begin(), out.end(), [&](const Divergence& o) {
      return std::abs(probe_t[o.probe] - probe_t[d.probe]) >= min_gap;
    });
    if (apart) out.push_back(d);
  }
  // A failed episode went wrong somewhere: its worst segment, even below the threshold.
  if (out.empty() && !model_solved && !all.empty() && max_divergences > 0) out.push_back(all.front());
  return out;
}

}  // namespace mapfw::tokens
