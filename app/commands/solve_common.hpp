#pragma once
// Shared by `mapfw solve` and `mapfw bench solve`: building an instance from
// the command line's map/scenario/family options, and the result as JSON.
#include <memory>
#include <ostream>
#include <optional>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/generators.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/core/scen_io.hpp"
#include "mapfw/solvers/solvers.hpp"

namespace mapfw::app {

struct ProblemSource {
  std::string map, map_name, scen, family;
  int agents = 0;
  uint64_t seed = 0;
  // --map-seed: the generated map's seed, when it is not --seed (the map seed's name in eval,
  // submit, dataset and gen-maps).
  std::optional<uint64_t> map_seed;
};

struct Problem {
  MapSpec map;
  Instance inst;
  std::string map_label;  // file or generated name, for plan headers and tables
};

// A map from --map (a .map file or a maps.yaml, --map-name picks one) or
// --family/--seed; the instance from --scen (first N rows) or sampled by seed.
inline Problem load_problem(const ProblemSource& src) {
  Problem p;
  if (!src.map.empty()) {
    auto maps = load_maps(src.map);
    if (maps.empty()) throw InputError(src.map, 0, "no map in file");
    if (src.map_name.empty()) {
      p.map = std::move(maps.front());
    } else {
      bool found = false;
      for (auto& m : maps) {
        if (m.name == src.map_name) {
          p.map = std::move(m);
          found = true;
          break;
        }
      }
      if (!found) throw InputError(src.map, 0, "no map named '" + src.map_name + "'");
    }
    p.map_label = src.map;
  } else if (!src.family.empty()) {
    try {
      p.map = generate_family(src.family, 1, src.map_seed.value_or(src.seed)).front();
    } catch (const std::invalid_argument& e) {
      throw InputError("--family", 0, e.what());
    }
    p.map_label = p.map.name;
  } else {
    throw CommandFailed("give --map FILE or --family NAME", ExitCode::Usage);
  }
  if (src.agents <= 0) throw InputError("--agents", 0, "must be a positive number of agents");
  if (!src.scen.empty()) {
    p.inst = instance_from_scen(p.map.grid, read_scen(src.scen), src.agents, src.scen);
    check_instance(p.map.grid, p.inst, src.scen);
  } else {
    p.inst = make_instance(p.map, src.agents, src.seed);
  }
  return p;
}

inline void add_problem_options(CLI::App* cmd, ProblemSource& src) {
  cmd->add_option("--map", src.map, "MovingAI .map file or maps.yaml");
  cmd->add_option("--map-name", src.map_name, "map to use from a maps.yaml (default: the first)");
  cmd->add_option("--scen", src.scen, "MovingAI .scen file (first --agents rows); default: sample by --seed")
      ->check(CLI::ExistingFile);
  auto* family = cmd->add_option("--family", src.family, "generate the map instead: random, mazes, warehouse, puzzles, empty");
  cmd->add_option("--map-seed", src.map_seed, "with --family: seed of the generated map (default: --seed)")->needs(family);
  cmd->add_option("--agents", src.agents, "number of agents")->required()->check(mapfw::app::within(mapfw::app::kAgentsBound));
}

inline nlohmann::json result_json(const solvers::SolveResult& r) {
  return nlohmann::json{{"solved", r.solved()},
                        {"soc", r.cost.soc},
                        {"makespan", r.cost.makespan},
                        {"sum_of_loss", r.cost.sum_of_loss},
                        {"soc_lb", r.soc_lb},
                        {"makespan_lb", r.makespan_lb},
                        {"time_first_ms", r.time_first_ms},
                        {"time_total_ms", r.time_total_ms},
                        {"iterations", r.iterations}};
}

// LaCAM*'s search statistics (SolveResult::stats) as JSON: one object per worker, and the
// improvements of the best plan as [value, ms, "search" | "lns"] triples.
inline nlohmann::json stats_json(const solvers::SearchStats& stats) {
  nlohmann::json workers = nlohmann::json::array();
  for (const solvers::WorkerStats& w : stats.workers) {
    const solvers::RefinerStats& r = w.refiner;
    workers.push_back({{"iterations", w.iterations},
                       {"guidance_passes", w.guidance_passes},
                       {"guidance_collisions", w.guidance_collisions},
                       {"refine_rounds", r.rounds},
                       {"refine_accepted", r.accepted},
                       {"refine_improved", r.improved},
                       {"refiner_cost", w.refiner_cost},
                       {"planner_calls", r.plans},
                       {"planner_failed", r.failed_plans},
                       {"planner_expansions", r.expansions},
                       {"planner_failed_expansions", r.failed_expansions},
                       {"kept_old_path", r.kept_old},
                       {"rounds_adopted", r.adopted},
                       {"rounds_offered", r.offered},
                       {"rounds_lost", r.lost_races},
                       {"rejoins", r.rejoins},
                       {"rounds_timed_out", r.timed_out},
                       {"rounds_cut_short", r.cut_short},
                       {"weights", {{"kinds", w.kind_weights}, {"sizes", w.size_weights}, {"caps", w.cap_weights},
                                    {"orders", w.order_weights}}}});
  }
  nlohmann::json improvements = nlohmann::json::array();
  for (const solvers::Improvement& i : stats.improvements)
    improvements.push_back(nlohmann::json::array({i.value, i.at_ms, i.from_search ? "search" : "lns"}));
  return {{"workers", workers}, {"improvements", improvements}};
}

// The same as lines for a person: one per worker, then how the best plan improved.
inline void print_stats(std::ostream& out, const solvers::SearchStats& stats) {
  for (size_t k = 0; k < stats.workers.size(); ++k) {
    const solvers::WorkerStats& w = stats.workers[k];
    const solvers::RefinerStats& r = w.refiner;
    out << "lacam worker " << k << ": guidance " << w.guidance_passes << " passes, " << w.guidance_collisions
        << " collisions; " << w.iterations << " search iterations, " << r.rounds << " refine rounds (" << r.accepted
        << " accepted, " << r.improved << " improving), refiner cost " << w.refiner_cost << "; planner " << r.plans
        << " calls, " << r.failed_plans << " failed, " << r.expansions << " expansions (" << r.failed_expansions
        << " in failed calls, " << r.kept_old << " kept the old path); applied " << r.adopted << " of " << r.offered
        << " others' rounds, " << r.lost_races << " own lost, " << r.rejoins << " rejoins, " << r.timed_out
        << " cut at the deadline, " << r.cut_short << " given up early\n";
    out << "  weights:";
    for (const auto& [name, weights] : {std::pair{" kinds", &w.kind_weights}, {"; sizes", &w.size_weights},
                                        {"; caps", &w.cap_weights}, {"; orders", &w.order_weights}}) {
      out << name;
      for (double x : *weights) out << " " << x;
    }
    out << "\n";
  }
  if (stats.improvements.empty()) return;
  const solvers::Improvement& first = stats.improvements.front();
  const solvers::Improvement& last = stats.improvements.back();
  long by_search = 0;
  for (const solvers::Improvement& i : stats.improvements) by_search += i.from_search ? 1 : 0;
  out << "best plan: " << stats.improvements.size() << " improvements (" << by_search << " by a search, "
      << stats.improvements.size() - by_search << " by the LNS), " << first.value << " at " << first.at_ms << " ms to "
      << last.value << " at " << last.at_ms << " ms\n";
}

inline solvers::Objective parse_objective(const std::string& name) {
  if (name == "soc") return solvers::Objective::SumOfCosts;
  if (name == "sum-of-loss" || name == "sol") return solvers::Objective::SumOfLoss;
  throw InputError("--objective", 0, "expected soc or sum-of-loss, got '" + name + "'");
}

}  // namespace mapfw::app
