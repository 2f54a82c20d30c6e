#include "mapfw/core/instance.hpp"

#include <algorithm>
#include <string>
#include <unordered_set>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/numpy_random.hpp"

namespace mapfw {

namespace {
std::string where(const Grid& g, CellId v) {
  const Cell c = g.cell(v);
  return "(row " + std::to_string(c.row) + ", col " + std::to_string(c.col) + ")";
}
}  // namespace

Instance sample_instance(const Grid& grid, int agents, uint64_t seed, const std::string& map_name) {
  // POGEMA's generate_positions_and_targets_fast and placing, draw for draw:
  // the free cells in row-major order, shuffled once by numpy's
  // default_rng(seed); one pass over them. A cell becomes the goal of the open
  // agent of its component if there is one, otherwise a new start while fewer
  // than `agents` starts exist and the component still has two unreserved
  // cells. The first k agents depend only on a prefix of the walk, which makes
  // instances nested by seed. Component labels only group cells, so ours need
  // not be numbered as POGEMA's are.
  if (agents < 0) throw std::invalid_argument("sample_instance: negative agent count");
  const auto& comp = grid.components();
  int num_comp = 0;
  for (int c : comp) num_comp = std::max(num_comp, c + 1);
  std::vector<int> unreserved(num_comp, 0);
  std::vector<CellId> cells;
  cells.reserve(grid.free_count());
  for (CellId v = 0; v < grid.size(); ++v)
    if (grid.is_free(v)) {
      cells.push_back(v);
      ++unreserved[comp[v]];
    }
  numpy::Generator rng(seed);
  rng.shuffle(cells);
  std::vector<int> open_agent(num_comp, -1);
  Instance inst;
  // An agent takes two cells: reserving for more would size memory from the request alone.
  inst.starts.reserve(std::min<size_t>(static_cast<size_t>(agents), cells.size() / 2));
  inst.goals.reserve(std::min<size_t>(static_cast<size_t>(agents), cells.size() / 2));
  int goals_done = 0;
  for (CellId v : cells) {
    if (goals_done == agents) break;
    const int c = comp[v];
    if (open_agent[c] >= 0) {
      inst.goals[open_agent[c]] = v;
      open_agent[c] = -1;
      ++goals_done;
    } else if (inst.size() < agents && unreserved[c] >= 2) {
      open_agent[c] = inst.size();
      inst.starts.push_back(v);
      inst.goals.push_back(kNoCell);
      unreserved[c] -= 2;
    }
  }
  if (goals_done < agents)
    throw std::invalid_argument("map '" + map_name + "': POGEMA's placement cannot put " + std::to_string(agents) +
                                " agents on it with seed " + std::to_string(seed) + " (its components have room for " +
                                std::to_string(goals_done) + ")");
  return inst;
}

Instance sample_from_pools(const MapSpec& map, int agents, uint64_t seed) {
  // POGEMA's generate_from_possible_positions: one default_rng(seed) shuffles
  // the start pool, then the target pool (both in row-major order), and the
  // first `agents` of each are taken. No connectivity check, as in POGEMA.
  std::vector<CellId> starts = map.start_pool, targets = map.target_pool;
  if (agents < 0) throw std::invalid_argument("sample_from_pools: negative agent count");
  if (static_cast<int>(starts.size()) < agents || static_cast<int>(targets.size()) < agents)
    throw std::invalid_argument("map '" + map.name + "': POGEMA cannot place " + std::to_string(agents) +
                                " agents on it with seed " + std::to_string(seed) + ": it has " +
                                std::to_string(starts.size()) + " start and " + std::to_string(targets.size()) +
                                " target cells");
  numpy::Generator rng(seed);
  rng.shuffle(starts);
  rng.shuffle(targets);
  Instance inst;
  inst.starts.assign(starts.begin(), starts.begin() + agents);
  inst.goals.assign(targets.begin(), targets.begin() + agents);
  return inst;
}

Instance make_instance(const MapSpec& map, int agents, uint64_t seed) {
  if (!map.fixed_starts.empty()) {
    // POGEMA keeps the first num_agents of agents_xy/targets_xy; no draw.
    if (agents > static_cast<int>(map.fixed_starts.size()))
      throw std::invalid_argument("map '" + map.name + "' fixes " + std::to_string(map.fixed_starts.size()) + " agents, " +
                                  std::to_string(agents) + " requested");
    Instance inst;
    inst.starts.assign(map.fixed_starts.begin(), map.fixed_starts.begin() + agents);
    inst.goals.assign(map.fixed_targets.begin(), map.fixed_targets.begin() + agents);
    return inst;
  }
  if (map.has_pools) return sample_from_pools(map, agents, seed);
  return sample_instance(map.grid, agents, seed, map.name);
}

Instance instance_from_scen(const Grid& grid, const std::vector<ScenEntry>& scen, int agents, const std::string& source) {
  if (agents > static_cast<int>(scen.size()))
    throw InputError(source, 0, "scenario has " + std::to_string(scen.size()) + " agents, " + std::to_string(agents) + " requested");
  Instance inst;
  for (int i = 0; i < agents; ++i) {
    const auto& e = scen[i];
    const int line = i + 2;  // after the version line
    if (e.width != grid.cols() || e.height != grid.rows())
      throw InputError(source, line, "scenario map size " + std::to_string(e.width) + "x" + std::to_string(e.height) +
                                         " does not match the map (" + std::to_string(grid.cols()) + "x" + std::to_string(grid.rows()) + ")");
    if (!grid.is_free(e.start.row, e.start.col))
      throw InputError(source, line, "start (x " + std::to_string(e.start.col) + ", y " + std::to_string(e.start.row) + ") is not a free cell");
    if (!grid.is_free(e.goal.row, e.goal.col))
      throw InputError(source, line, "goal (x " + std::to_string(e.goal.col) + ", y " + std::to_string(e.goal.row) + ") is not a free cell");
    inst.starts.push_back(grid.id(e.start));
    inst.goals.push_back(grid.id(e.goal));
  }
  check_instance(grid, inst, source);
  return inst;
}

void check_instance(const Grid& grid, const Instance& inst, const std::string& source) {
  if (inst.starts.size() != inst.goals.size()) throw InputError(source, 0, "starts and goals differ in number");
  std::unordered_set<CellId> starts, goals;
  for (int i = 0; i < inst.size(); ++i) {
    const CellId s = inst.starts[i], g = inst.goals[i];
    const std::string agent = "agent " + std::to_string(i);
    if (!grid.is_free(s)) throw InputError(source, 0, agent + ": start is not a free cell");
    if (!grid.is_free(g)) throw InputError(source, 0, agent + ": goal is not a free cell");
    if (!starts.insert(s).second) throw InputError(source, 0, agent + ": start " + where(grid, s) + " is shared with another agent");
    if (!goals.insert(g).second) throw InputError(source, 0, agent + ": goal " + where(grid, g) + " is shared with another agent");
    if (grid.component(s) != grid.component(g))
      throw InputError(source, 0, agent + ": goal " + where(grid, g) + " is unreachable from start " + where(grid, s));
  }
}

std::vector<ScenEntry> instance_to_scen(const Grid& grid, const Instance& inst, const std::string& map_file) {
  DistanceCache cache(grid);
  std::vector<ScenEntry> out;
  for (int i = 0; i < inst.size(); ++i) {
    ScenEntry e;
    e.map_file = map_file;
    e.width = grid.cols();
    e.height = grid.rows();
    e.start = grid.cell(inst.starts[i]);
    e.goal = grid.cell(inst.goals[i]);
    e.optimal_length = cache.table(inst.goals[i]).get(inst.starts[i]);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace mapfw
