#include "lns_refiner.hpp"

#include <algorithm>

namespace mapfw::solvers::lns {

namespace {
// Neighbourhood sizes by class, and SIPP expansion caps (options of the adaptive choices).
constexpr int kSizeFrom[] = {2, 5, 9, 17};
constexpr int kSizeTo[] = {4, 8, 16, 32};
constexpr long kCaps[] = {2000, 6000, 20000};
constexpr double kWorkPerPlan = 50.0;  // a SIPP call's set-up, in expansions
constexpr size_t kSnapshotEvery = 512;  // deltas between snapshots of the common plan
}  // namespace

Refiner::Refiner(const Grid& grid, const Instance& inst, const AgentDistances& dist, const Adjacency& adjacency,
                 Objective objective, uint64_t seed)
    : inst_(inst),
      dist_(dist),
      adj_(adjacency),
      objective_(objective),
      rng_(seed),
      n_(inst.size()),
      res_(grid),
      planner_(adjacency, grid.size()),
      layered_(grid),
      in_set_(inst.size(), 0),
      bfs_seen_(grid.size(), 0),
      methods_(kMethods),
      sizes_(static_cast<int>(std::size(kSizeFrom))),
      caps_(static_cast<int>(std::size(kCaps))),
      orders_(2) {
  for (CellId v = 0; v < grid.size(); ++v) {
    if (grid.is_free(v) && adjacency.degree(v) >= 3) intersections_.push_back(v);
  }
  lower_bounds_.resize(n_);
  for (int i = 0; i < n_; ++i) lower_bounds_[i] = dist.get(i, inst.starts[i]);
}

long Refiner::path_cost(int agent, const Path& p) const {
  if (objective_ == Objective::SumOfCosts) return static_cast<long>(p.size()) - 1;
  const CellId g = inst_.goals[agent];
  long loss = 0;
  for (size_t t = 0; t + 1 < p.size(); ++t) loss += !(p[t] == g && p[t + 1] == g);
  return loss;
}

void Refiner::load(const Solution& plan) {
  for (int i = 0; i < static_cast<int>(paths_.size()); ++i) res_.remove(i, paths_[i]);
  paths_.assign(n_, {});
  costs_.assign(n_, 0);
  total_ = 0;
  res_.reserve(static_cast<int>(plan.size()));
  for (int i = 0; i < n_; ++i) {
    // The agent's path up to its last arrival; afterwards it rests on the goal.
    size_t arrive = plan.size() - 1;
    while (arrive > 0 && plan[arrive - 1][i] == inst_.goals[i]) --arrive;
    Path& p = paths_[i];
    p.resize(arrive + 1);
    for (size_t t = 0; t <= arrive; ++t) p[t] = plan[t][i];
    res_.add(i, p);
    costs_[i] = path_cost(i, p);
    total_ += costs_[i];
  }
}

Solution Refiner::solution() const { return paths_to_solution(paths_); }

Path Refiner::plan_agent(int agent, int max_arrival, long cap, long& work, bool& timed_out) {
  // Small maps: the layered planner (same arrival, no expansion cap; its time
  // steps count as the work), else SIPP.
  Path path;
  if (res_.layered()) {
    path = layered_.plan(agent, inst_.starts[agent], inst_.goals[agent], dist_, res_, max_arrival, deadline_);
    work = layered_.last_steps();
    timed_out = layered_.timed_out();
  } else {
    path = planner_.plan(agent, inst_.starts[agent], inst_.goals[agent], dist_, res_, max_arrival, cap, deadline_);
    work = planner_.last_expansions();
    timed_out = planner_.timed_out();
  }
  ++stats_.plans;
  stats_.expansions += work;
  return path;
}

bool Refiner::replace(const std::vector<int>& agents, const std::vector<Path>& paths, bool only_if_not_worse) {
  long old_cost = 0, new_cost = 0;
  for (int a : agents) {
    old_cost += costs_[a];
    res_.remove(a, paths_[a]);
  }
  size_t placed = 0;
  for (; placed < agents.size(); ++placed) {
    const Path& p = paths[placed];
    if (!res_.fits(p)) break;
    res_.add(agents[placed], p);
    new_cost += path_cost(agents[placed], p);
  }
  if (placed == agents.size() && (!only_if_not_worse || new_cost <= old_cost)) {
    for (size_t i = 0; i < placed; ++i) {
      paths_[agents[i]] = paths[i];
      costs_[agents[i]] = path_cost(agents[i], paths[i]);
    }
    total_ += new_cost - old_cost;
    return true;
  }
  for (size_t i = 0; i < placed; ++i) res_.remove(agents[i], paths[i]);
  for (int a : agents) res_.add(a, paths_[a]);
  return false;
}

void Refiner::apply_others_locked(size_t until) {
  for (size_t seq = seen_; seq < until; ++seq) {
    const Delta& delta = exchange_->at(seq);
    if (delta.author == id_) continue;  // applied when committed
    ++stats_.offered;
    // Fits: this copy equals the common plan just before this delta.
    stats_.adopted += replace(delta.agents, delta.paths, false);
  }
  seen_ = until;
  exchange_->seen(id_, seen_);
}

void Refiner::sync_locked() {
  if (!exchange_->has_plan()) return;
  if (epoch_ != exchange_->epoch()) {
    load(exchange_->base());
    epoch_ = exchange_->epoch();
    seen_ = exchange_->base_seq();
    ++stats_.rejoins;
  }
  apply_others_locked(exchange_->head());
}

bool Refiner::commit(const std::vector<int>& set, const std::vector<Path>& old_paths, long cost_change) {
  if (exchange_ == nullptr) return true;
  std::lock_guard lock(exchange_->mutex());
  if (epoch_ != exchange_->epoch()) {
    replace(set, old_paths, false);  // made on a plan that was replaced meanwhile
    ++stats_.lost_races;
    return false;
  }
  Delta mine{id_, set, {}, cost_change};
  for (int a : set) mine.paths.push_back(paths_[a]);
  if (seen_ < exchange_->head()) {
    // Others committed during our round: back to the common plan, take
    // theirs, then ours again if it still fits and is not worse.
    replace(set, old_paths, false);
    apply_others_locked(exchange_->head());
    const long base = total_;
    if (!replace(set, mine.paths, true)) {
      ++stats_.lost_races;
      return false;
    }
    mine.cost_change = total_ - base;
  }
  exchange_->publish(std::move(mine));
  seen_ = exchange_->head();
  exchange_->seen(id_, seen_);
  if (exchange_->head() - exchange_->base_seq() >= kSnapshotEvery) exchange_->snapshot(solution());
  return true;
}

void Refiner::sync() {
  if (exchange_ == nullptr) return;
  std::lock_guard lock(exchange_->mutex());
  sync_locked();
}

bool Refiner::step() {
  if (n_ == 0) return false;
  sync();
  if (paths_.empty()) return false;
  const long start_total = total_;
  const int method = methods_.choose(rng_);
  const int size_class = sizes_.choose(rng_);
  const int cap_class = caps_.choose(rng_);
  const int order = orders_.choose(rng_);
  const int k = std::min(n_, kSizeFrom[size_class] + static_cast<int>(rng_.below(kSizeTo[size_class] - kSizeFrom[size_class] + 1)));
  std::vector<int> set;
  if (method == kAroundDelayed) {
    pick_around_delayed(k, set);
  } else if (method == kAtIntersection) {
    pick_at_intersection(k, set);
  } else if (method == kGoalBlockers) {
    pick_goal_blockers(k, set);
  }
  pick_random(k, set);  // the random kind, and filling up the others
  for (int a : set) in_set_[a] = 0;
  // Random order, or the most delayed first (ties in random order): it has the
  // most to gain and is replanned with the whole neighbourhood out of its way.
  // Which pays depends on the map (adaptive): on lak303d delay order (302k
  // against 296-301k, 8 s on one thread from the same plan), on
  // random-32-32-10 with 400 agents and one thread random order (11.2-11.3k
  // against 11.8-11.9k after 10 s: a fixed order repeats itself).
  rng_.shuffle(set);
  if (order == kMostDelayedFirst) {
    std::stable_sort(set.begin(), set.end(), [&](int x, int y) { return delay(x) > delay(y); });
  }

  const long expansions_before = stats_.expansions, plans_before = stats_.plans;
  long old_cost = 0, lb_rest = 0;
  for (int a : set) {
    old_cost += costs_[a];
    lb_rest += lower_bounds_[a];
    res_.remove(a, paths_[a]);
  }
  std::vector<Path> fresh(set.size());
  long new_cost = 0;
  bool ok = true;
  bool timed_out = false;
  // The deadline is read here once, and inside SIPP every few hundred expansions.
  if (deadline_ != nullptr && deadline_->expired()) {
    timed_out = true;
    ok = false;
  }
  for (size_t s = 0; s < set.size() && ok; ++s) {
    const int a = set[s];
    lb_rest -= lower_bounds_[a];
    // Sum of costs: the arrival time is the cost, so the remaining budget bounds the search.
    const long budget = old_cost - new_cost - lb_rest;
    const int max_arrival = objective_ == Objective::SumOfCosts
                                ? static_cast<int>(std::min<long>(budget, Reservations::kNever - 1))
                                : res_.horizon() + static_cast<int>(paths_[a].size()) + 64;
    long work = 0;
    bool out_of_time = false;
    fresh[s] = plan_agent(a, max_arrival, kCaps[cap_class], work, out_of_time);
    if (out_of_time) {
      timed_out = true;
      ok = false;
      break;
    }
    if (fresh[s].empty()) {
      ++stats_.failed_plans;
      stats_.failed_expansions += work;
      // The first agent (the most delayed one in delay order) had the whole
      // neighbourhood out of its way: if even it finds nothing within the cap,
      // the round is given up before the others' calls (on lak303d 296k
      // against 298k, 8 s on one thread from the same plan, mean of 4 seeds).
      if (s == 0) {
        ok = false;
        ++stats_.cut_short;
        break;
      }
      // No better path within the bound: the agent may keep its old one if the
      // paths replanned so far left it free (often they do), and the rest of
      // the neighbourhood can still gain.
      if (!res_.fits(paths_[a])) {
        ok = false;
        break;
      }
      fresh[s] = paths_[a];
      ++stats_.kept_old;
    }
    res_.add(a, fresh[s]);
    new_cost += path_cost(a, fresh[s]);
    if (old_cost - new_cost - lb_rest < 0) {
      // Even at their lower bounds the rest could not make up for it.
      ok = false;
      ++stats_.cut_short;
      break;
    }
  }
  ++stats_.rounds;
  stats_.timed_out += timed_out;
  const bool accepted = ok && new_cost <= old_cost;
  if (accepted) {
    ++stats_.accepted;
    std::vector<Path> old_paths(set.size());
    for (size_t s = 0; s < set.size(); ++s) {
      old_paths[s] = std::move(paths_[set[s]]);
      paths_[set[s]] = std::move(fresh[s]);
      costs_[set[s]] = path_cost(set[s], paths_[set[s]]);
    }
    total_ += new_cost - old_cost;
    commit(set, old_paths, new_cost - old_cost);
  } else {
    for (size_t s = 0; s < set.size(); ++s) {
      if (!fresh[s].empty()) res_.remove(set[s], fresh[s]);
    }
    for (int a : set) res_.add(a, paths_[a]);
  }
  const double gain = accepted && new_cost < old_cost ? static_cast<double>(old_cost - new_cost) : 0.0;
  // Improvement per unit of work: search expansions plus a fixed share per call.
  const double work = static_cast<double>(stats_.expansions - expansions_before) +
                      kWorkPerPlan * static_cast<double>(stats_.plans - plans_before);
  const double reward = 1000.0 * gain / std::max(work, 1.0);
  methods_.reward(method, reward);
  sizes_.reward(size_class, reward);
  caps_.reward(cap_class, reward);
  orders_.reward(order, reward);
  stats_.improved += gain > 0;
  return total_ < start_total;
}

}  // namespace mapfw::solvers::lns
