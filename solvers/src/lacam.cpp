// LaCAM* driver: distance tables, one worker per thread, result assembly.
// A worker's run has three phases: find_first_plan, restart_with_guidance (some workers),
// improve_until_deadline.
//
// Each worker runs a LaCAM* search until some solution is known. Then it
// alternates short slices of the anytime LaCAM* search (which alone can prove
// optimality, and improves slowly) with slices of LNS refinement on the best
// plan known to all workers (which improves fast). The best plan is shared.
#include <functional>
#include <stdexcept>
#include <thread>

#include "lacam_search.hpp"
#include "lns_refiner.hpp"
#include "mapfw/solvers/guidance.hpp"
#include "mapfw/solvers/solvers.hpp"

namespace mapfw::solvers {
namespace {

// Slice lengths of the anytime phase: 1/5 of the time for the search. With an
// iteration limit (reproducible runs) slices are counted instead of timed.
constexpr double kSearchSliceMs = 10.0;
constexpr double kRefineSliceMs = 40.0;
constexpr double kMaxRefineSliceMs = 320.0;
constexpr long kSearchSliceSteps = 100;
// PIBT samples per successor of the guided search after the first solution (one thread, or
// worker 1 of several): fixed, no caller ever chose another.
constexpr int kSamplesAfterFirst = 10;
constexpr long kRefineSliceRounds = 50;
constexpr long kClockEveryRounds = 4;
// Guide paths may use up to this share of the budget (lacam3 gives SUO half of
// it, which is what makes it miss first solutions on big maps).
constexpr double kGuidanceShare = 0.1;
constexpr int kGuidancePasses = 6;
// Share of the budget a guided search (threads > 1) spends on a plan of its own before it takes others'.
constexpr double kGuidedAloneShare = 0.2;
// Small instances (the paper's training distribution: 16-32 agents on 17-21
// cells a side) with one thread: an unguided and a guided search race for the
// first plan, and the search slices of the anytime phase are short (on these
// instances the LNS makes nearly every gain after the first plans).
constexpr int kSmallMaxAgents = 64;
constexpr long kRaceSliceSteps = 32;  // iterations of each search's first turn (~1 ms)
constexpr double kSmallSearchSliceMs = 2.0;
constexpr double kSmallRefineSliceMs = 80.0;

// How a worker finds its first plan and slices its anytime phase: one value per worker,
// chosen in make_workers from the thread count, the agents and whether guidance is on.
enum class Strategy {
  Plain,          // its own search (guided where it was given guide paths), the normal slices
  GuidedRestart,  // an unguided search for a quick first plan, then a guided one from scratch
  SmallRace,      // one thread, few agents: an unguided and a guided search race; short slices
  Small,          // one thread, few agents, guidance off: its own search; short slices
};

Strategy choose_strategy(int threads, int worker, int agents, bool guidance) {
  // Even workers search with guide paths, odd ones without (diversity). A
  // single worker does both: unguided first (fast), then guided (better).
  // So does worker 1 with threads: its refinement of the quick unguided plan
  // is overtaken by worker 0's guided plan anyway, and the better of two
  // guided plans is a better start (lak303d, 1000 agents, 2 threads: SoC
  // median 278k of 6 runs against 284k of 10).
  // Small instances race the two searches instead.
  const bool small = threads == 1 && agents <= kSmallMaxAgents;
  if (small) return guidance ? Strategy::SmallRace : Strategy::Small;
  return guidance && (threads == 1 || worker == 1) ? Strategy::GuidedRestart : Strategy::Plain;
}

bool short_slices(Strategy s) { return s == Strategy::SmallRace || s == Strategy::Small; }

// A reproducible run (max_iterations set): counted iterations and rounds, never cut by the clock
// except at the deadline.
bool counted(const SolveOptions& options) { return options.max_iterations > 0; }

struct Worker {
  Strategy strategy = Strategy::Plain;
  std::unique_ptr<Guidance> guidance;
  std::unique_ptr<lacam::Search> search;
  std::unique_ptr<lns::Refiner> refiner;
  std::function<std::unique_ptr<Guidance>()> make_guidance;
  std::function<std::unique_ptr<lacam::Search>(const Guidance*, int)> make_search;
  lacam::Outcome outcome = lacam::Outcome::Running;
  long earlier_iterations = 0;   // of a search that was replaced
  long iterations() const { return earlier_iterations + (search ? search->iterations() : 0); }
};

void build_guidance(Guidance& guidance, const SolveOptions& options, const Deadline& deadline) {
  // Counted (reproducible) runs are not cut by the clock, except at the deadline.
  const double until = counted(options)
                           ? deadline.limit_ms()
                           : std::min(deadline.limit_ms(), deadline.elapsed_ms() + deadline.limit_ms() * kGuidanceShare);
  guidance.build(deadline, until, kGuidancePasses);
}

// Small instances, one thread: the unguided and the guided search take turns
// until one of them has a plan (each turn twice as many iterations as the one
// before; counted, so that a run stays reproducible where it was before);
// the winner goes on into the anytime phase and the other is dropped. Neither
// is reliably the faster one: on 32-agent mazes the unguided search needed
// 70-100 ms on one instance where the guided one needed 5 ms, and the guided
// one found nothing in 1 s on a random map that the unguided one solved in 2 ms.
lacam::Outcome race_for_first_plan(Worker& w, const SolveOptions& options, const Deadline& deadline) {
  std::unique_ptr<lacam::Search> guided;
  long slice_steps = kRaceSliceSteps;
  for (bool guided_turn = false;; guided_turn = !guided_turn) {
    if (guided_turn && !guided) {
      w.guidance = w.make_guidance();
      // A small map's passes take well under a millisecond: no clock cut, so first-only runs stay reproducible.
      w.guidance->build(deadline, deadline.limit_ms(), kGuidancePasses);
      guided = w.make_search(w.guidance.get(), 0);
    }
    lacam::Search& search = guided_turn ? *guided : *w.search;
    const lacam::Outcome outcome = search.run(deadline.limit_ms(), true, slice_steps);
    if (outcome != lacam::Outcome::Running) {
      if (guided_turn) {
        w.earlier_iterations += w.search->iterations();
        w.search = std::move(guided);
      } else if (guided) {
        w.earlier_iterations += guided->iterations();
        guided.reset();
        w.guidance.reset();  // only the dropped search used it
      }
      return outcome;
    }
    if (guided_turn) slice_steps *= 2;
  }
}

// The guided search's first turn: a plan of its own, without grafting others', until this time.
double guided_alone_until(const SolveOptions& options, const Deadline& deadline) {
  return counted(options)
             ? deadline.limit_ms()
             : std::min(deadline.limit_ms(), deadline.elapsed_ms() + kGuidedAloneShare * deadline.limit_ms());
}

// A guided search alone until `alone_until`, then with other workers' plans grafted in until the deadline.
lacam::Outcome run_alone_first(lacam::Search& search, double alone_until, const Deadline& deadline) {
  search.set_grafting(false);
  lacam::Outcome outcome = search.run(alone_until, true);
  search.set_grafting(true);
  if (outcome == lacam::Outcome::Running) outcome = search.run(deadline.limit_ms(), true);
  return outcome;
}

// Phase 1: a first plan, a proof that there is none, or the deadline. The worker's guide paths
// (if it has them) are built first; small instances race an unguided and a guided search.
lacam::Outcome find_first_plan(Worker& w, const SolveOptions& options, const Deadline& deadline) {
  if (w.guidance) build_guidance(*w.guidance, options, deadline);
  if (w.strategy == Strategy::SmallRace) return race_for_first_plan(w, options, deadline);
  if (w.guidance && options.anytime && !counted(options)) {
    // With several threads a guided search first looks for a plan of its own
    // for a while: grafting the quick unguided plan would end its first phase
    // before the guide paths pay off (on warehouse-10-20 with 1000 agents, 206k
    // instead of 255k at the start of refinement).
    return run_alone_first(*w.search, guided_alone_until(options, deadline), deadline);
  }
  return w.search->run(deadline.limit_ms(), true);
}

// Phase 2 (one thread, or worker 1 of several): the quick unguided solution is in; now search
// again with guide paths, which gives much better plans on congested maps. False when the
// worker is done (a proof, the deadline, or every worker told to stop).
bool restart_with_guidance(Worker& w, const Instance& inst, const SolveOptions& options, const Deadline& deadline,
                           lacam::SharedIncumbent& shared) {
  w.earlier_iterations += w.search->iterations();
  w.search.reset();
  w.guidance = w.make_guidance();
  build_guidance(*w.guidance, options, deadline);
  // The second search has time to spare: more PIBT samples per successor (up to 2000 agents;
  // 0 = automatic above that).
  w.search = w.make_search(w.guidance.get(), inst.size() <= 2000 ? kSamplesAfterFirst : 0);
  // It looks for a solution of its own first, for a while: some instances it
  // does not solve at all (a 32-agent random map: nothing in 1 s), and then
  // it takes the unguided plan instead of leaving no time to refine it.
  w.outcome = run_alone_first(*w.search, guided_alone_until(options, deadline), deadline);
  if (w.outcome == lacam::Outcome::Exhausted) shared.stop.store(true);
  return w.outcome == lacam::Outcome::Stopped;
}

// The slice lengths of phase 3 for this worker.
struct Slices {
  double search_ms, first_refine_ms;
  double refine_ms;  // the next LNS slice: doubled after every search slice that found nothing better
};

// Phase 3, one search slice. False when the worker is done (a proof, or the deadline).
bool search_slice(Worker& w, const SolveOptions& options, const Deadline& deadline, const Slices& slices,
                  lacam::SharedIncumbent& shared) {
  w.outcome = counted(options) ? w.search->run(deadline.limit_ms(), false, kSearchSliceSteps)
                                         : w.search->run(deadline.elapsed_ms() + slices.search_ms, false);
  if (w.outcome == lacam::Outcome::Exhausted) {
    shared.stop.store(true);  // optimal (for sum-of-loss): nothing left to refine
    return false;
  }
  return w.outcome == lacam::Outcome::Running;
}

// Phase 3, between the slices: a plan from a search that beats the refined one replaces it,
// and a search slice that found nothing better makes the next LNS slice longer (on big
// instances the search stops paying off after its first plans).
void take_search_plan(Worker& w, Slices& slices, uint64_t& seen_search, Solution& plan, lacam::SharedIncumbent& shared,
                      lns::Exchange* exchange) {
  const long best = shared.best_value();
  const bool search_found = shared.fetch_if_newer(seen_search, plan, true);
  slices.refine_ms = search_found ? slices.first_refine_ms : std::min(2 * slices.refine_ms, kMaxRefineSliceMs);
  if (search_found && (!w.refiner->loaded() || best < w.refiner->cost())) {
    if (exchange != nullptr) {
      std::lock_guard lock(exchange->mutex());
      exchange->rebase(plan, best);
    } else {
      w.refiner->load(plan);
    }
  }
}

// Phase 3, one LNS slice on the worker's plan (or the exchange's common plan); an improvement is offered to all.
void refine_slice(Worker& w, const SolveOptions& options, const Deadline& deadline, const Slices& slices,
                  lacam::SharedIncumbent& shared) {
  const bool counted_run = counted(options);
  const double until = counted_run ? deadline.limit_ms() : deadline.elapsed_ms() + slices.refine_ms;
  bool improved = false;
  // The slice's end is read every kClockEveryRounds rounds: with --cpu-clock a
  // read is a system call, and a round on a small map takes only ~20 us. The
  // budget itself is kept by the refiner, whose rounds past it change nothing.
  const double slice_end = std::min(until, deadline.limit_ms());
  for (long round = 0; (round % kClockEveryRounds != 0 || deadline.elapsed_ms() < slice_end) && !shared.stop.load() &&
                       (!counted_run || round < kRefineSliceRounds);
       ++round) {
    improved |= w.refiner->step();
    if (!w.refiner->loaded()) break;  // no common plan yet
  }
  if (improved) shared.offer(w.refiner->solution(), w.refiner->cost(), deadline.elapsed_ms(), false);
}

// Phase 3: short slices of the anytime search alternate with LNS slices, until the deadline,
// a proof, or a stop.
void improve_until_deadline(Worker& w, const SolveOptions& options, const Deadline& deadline,
                            lacam::SharedIncumbent& shared, lns::Exchange* exchange) {
  Slices slices;
  slices.search_ms = short_slices(w.strategy) ? kSmallSearchSliceMs : kSearchSliceMs;
  slices.first_refine_ms = short_slices(w.strategy) ? kSmallRefineSliceMs : kRefineSliceMs;
  slices.refine_ms = slices.first_refine_ms;
  uint64_t seen_search = 0;
  Solution plan;
  while (!shared.stop.load() && !deadline.expired()) {
    if (!search_slice(w, options, deadline, slices, shared)) return;
    take_search_plan(w, slices, seen_search, plan, shared, exchange);
    refine_slice(w, options, deadline, slices, shared);
  }
}

// One worker's whole run: the three phases.
void run_worker(Worker& w, const Instance& inst, const SolveOptions& options, const Deadline& deadline,
                lacam::SharedIncumbent& shared, lns::Exchange* exchange) {
  w.outcome = find_first_plan(w, options, deadline);
  if (w.outcome == lacam::Outcome::Exhausted) shared.stop.store(true);
  if (w.outcome != lacam::Outcome::Stopped || !options.anytime || shared.stop.load()) {
    if (!options.anytime && w.search->found_goal()) shared.stop.store(true);
    return;
  }
  if (w.strategy == Strategy::GuidedRestart && !restart_with_guidance(w, inst, options, deadline, shared)) return;
  improve_until_deadline(w, options, deadline, shared, exchange);
}

// The workers, each with its search (and guide paths where it starts with them) and refiner.
std::vector<Worker> make_workers(const Grid& grid, const Instance& inst, const AgentDistances& dist,
                                 const Adjacency& adjacency, const SolveOptions& options, const Deadline& deadline,
                                 lacam::SharedIncumbent& shared, lns::Exchange& exchange) {
  const int threads = std::max(1, options.threads);
  std::vector<Worker> workers(threads);
  for (int k = 0; k < threads; ++k) {
    // Worker 0 uses the caller's seed, so one thread reproduces a single search.
    const uint64_t seed = k == 0 ? options.seed : Rng::derive(options.seed, 1000 + k);
    Worker& w = workers[k];
    w.make_guidance = [&grid, &inst, &dist, &adjacency, seed] {
      return std::make_unique<Guidance>(grid, inst, dist, adjacency, Rng::derive(seed, 55));
    };
    w.make_search = [&grid, &inst, &dist, &adjacency, &options, &deadline, &shared, seed](const Guidance* g, int samples) {
      return std::make_unique<lacam::Search>(grid, inst, dist, adjacency, options, seed, deadline, shared, g, samples);
    };
    w.strategy = choose_strategy(threads, k, inst.size(), options.guidance);
    if (options.guidance && k % 2 == 0 && threads > 1) w.guidance = w.make_guidance();
    w.search = w.make_search(w.guidance.get(), 0);
    w.refiner = std::make_unique<lns::Refiner>(grid, inst, dist, adjacency, options.objective, Rng::derive(seed, 77));
    w.refiner->set_deadline(&deadline);
    if (threads > 1) w.refiner->attach(&exchange, k);
  }
  return workers;
}

// One thread runs in the caller's; more run side by side.
void run_workers(std::vector<Worker>& workers, const Instance& inst, const SolveOptions& options,
                 const Deadline& deadline, lacam::SharedIncumbent& shared, lns::Exchange& exchange) {
  if (workers.size() == 1) {
    run_worker(workers[0], inst, options, deadline, shared, nullptr);
    return;
  }
  std::vector<std::thread> pool;
  for (Worker& w : workers) {
    pool.emplace_back(run_worker, std::ref(w), std::cref(inst), std::cref(options), std::cref(deadline),
                      std::ref(shared), &exchange);
  }
  for (auto& t : pool) t.join();
}

WorkerStats worker_stats(const Worker& w) {
  WorkerStats s;
  s.iterations = w.iterations();
  s.guidance_passes = w.guidance ? w.guidance->passes() : 0;
  s.guidance_collisions = w.guidance ? w.guidance->collisions() : 0;
  s.refiner = w.refiner->stats();
  s.refiner_cost = w.refiner->cost();
  s.kind_weights = w.refiner->methods().weights();
  s.size_weights = w.refiner->sizes().weights();
  s.cap_weights = w.refiner->caps().weights();
  s.order_weights = w.refiner->orders().weights();
  return s;
}

// The best plan, the status, the iterations and the statistics of every worker.
void collect_result(const std::vector<Worker>& workers, lacam::SharedIncumbent& shared, SolveResult& result) {
  bool exhausted = false;
  for (const Worker& w : workers) {
    result.iterations += w.iterations();
    exhausted = exhausted || w.outcome == lacam::Outcome::Exhausted;
    result.stats.workers.push_back(worker_stats(w));
  }
  result.stats.improvements = shared.improvements();
  result.solution = shared.take();
  if (!result.solution.empty()) {
    result.status = "solved";
    result.optimal = exhausted || shared.reached_lower_bound();
    result.time_first_ms = shared.first_ms();
  } else {
    result.status = exhausted ? "no solution" : "timeout";
  }
}

}  // namespace

SolveResult solve_lacam(const Grid& grid, const Instance& inst, const SolveOptions& options,
                        std::shared_ptr<DistanceCache> distances) {
  const Deadline deadline(options.time_limit_ms, options.cpu_clock, std::max(1, options.threads), options.clock);
  SolveResult result;
  if (distances && (distances->grid().rows() != grid.rows() || distances->grid().cols() != grid.cols()))
    throw std::invalid_argument("solve_lacam: the distance cache is of another map");
  const AgentDistances dist = distances ? AgentDistances(std::move(distances), inst) : AgentDistances(grid, inst);
  const Adjacency adjacency(grid);
  long soc_lb = 0;
  int makespan_lb = 0;
  if (!dist.lower_bounds(inst, deadline, soc_lb, makespan_lb)) {
    finish_result(grid, inst, deadline.elapsed_ms(), 0, 0, result);  // budget spent on distances
    return result;
  }
  lacam::SharedIncumbent shared;
  shared.set_lower_bound(soc_lb);  // Σ dist bounds both objectives from below
  if (options.on_improvement)
    shared.set_listener([&options, soc_lb](long value, double at_ms) { options.on_improvement(value, at_ms, soc_lb); });
  lns::Exchange exchange(std::max(1, options.threads));
  std::vector<Worker> workers = make_workers(grid, inst, dist, adjacency, options, deadline, shared, exchange);
  run_workers(workers, inst, options, deadline, shared, exchange);
  collect_result(workers, shared, result);
  const double elapsed = deadline.elapsed_ms();
  workers.clear();  // free the search graphs before validating
  finish_result(grid, inst, elapsed, soc_lb, makespan_lb, result);
  return result;
}

}  // namespace mapfw::solvers
