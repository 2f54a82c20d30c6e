#include "lacam_search.hpp"

#include <algorithm>
#include <array>

namespace mapfw::solvers::lacam {

// ---- SharedIncumbent ------------------------------------------------------

void SharedIncumbent::offer(const Solution& plan, long objective_value, double elapsed_ms, bool from_search) {
  std::lock_guard lock(mutex_);
  if (first_ms_ < 0) first_ms_ = elapsed_ms;
  if (value_ >= 0 && objective_value >= value_) return;
  improvements_.push_back({objective_value, elapsed_ms, from_search});
  plan_ = plan;
  value_ = objective_value;
  from_search_ = from_search;
  version_.fetch_add(1, std::memory_order_acq_rel);
  if (listener_) listener_(objective_value, elapsed_ms);
  if (objective_value <= lower_bound_) {
    // Small instances often reach the bound within milliseconds; the rest of
    // the budget could not improve anything (data generation spends it otherwise).
    reached_lower_bound_.store(true);
    stop.store(true);
  }
}

bool SharedIncumbent::fetch_if_newer(uint64_t& seen, Solution& out, bool only_search) const {
  std::lock_guard lock(mutex_);
  const uint64_t now = version_.load(std::memory_order_acquire);
  if (now == seen) return false;
  seen = now;
  if (only_search && !from_search_) return false;
  out = plan_;
  return true;
}

long SharedIncumbent::best_value() const {
  std::lock_guard lock(mutex_);
  return value_;
}

double SharedIncumbent::first_ms() const {
  std::lock_guard lock(mutex_);
  return first_ms_;
}

std::vector<Improvement> SharedIncumbent::improvements() const {
  std::lock_guard lock(mutex_);
  return improvements_;
}

Solution SharedIncumbent::take() {
  std::lock_guard lock(mutex_);
  return std::move(plan_);
}

// ---- Search ---------------------------------------------------------------

namespace {
// lacam3's probabilities: a random OPEN node is expanded instead of the front
// one, and a revisit restarts from the initial configuration.
constexpr double kRandomPick = 0.01;
constexpr double kRestart = 0.001;

int automatic_samples(int agents) {
  // Best-of-K successors improve quality, but cost K PIBT runs per iteration:
  // many agents get fewer samples so that first solutions stay fast.
  if (agents <= 100) return 10;
  if (agents <= 500) return 4;
  if (agents <= 2000) return 2;
  return 1;
}
}  // namespace

Search::Search(const Grid& grid, const Instance& inst, const AgentDistances& dist, const Adjacency& adjacency,
               const SolveOptions& options, uint64_t seed, const Deadline& deadline, SharedIncumbent& shared,
               const Guidance* guidance, int samples_override)
    : grid_(grid),
      inst_(inst),
      dist_(dist),
      adj_(adjacency),
      options_(options),
      deadline_(deadline),
      shared_(shared),
      n_(inst.size()),
      rng_(seed) {
  const int samples = options.pibt_samples > 0 ? options.pibt_samples
                      : samples_override > 0     ? samples_override
                                                 : automatic_samples(n_);
  for (int k = 0; k < samples; ++k) {
    pibts_.push_back(std::make_unique<PibtStep>(grid, adjacency, inst.goals, dist, Rng::derive(seed, k + 1),
                                                /*swap=*/true));
    pibts_.back()->set_guidance(guidance);
  }
}

uint64_t Search::hash_config(const Config& c) const {
  uint64_t h = 0x9E3779B97F4A7C15ull ^ static_cast<uint64_t>(c.size());
  for (CellId v : c) {
    h = (h ^ static_cast<uint32_t>(v)) * 0x100000001B3ull;
    h ^= h >> 29;
  }
  return h;
}

long Search::edge_cost(const Config& a, const Config& b) const {
  // Sum-of-loss: every agent costs 1 per step unless it rests on its goal.
  long cost = 0;
  for (int i = 0; i < n_; ++i) cost += !(a[i] == inst_.goals[i] && b[i] == inst_.goals[i]);
  return cost;
}

long Search::heuristic(const Config& c) const {
  // One table per agent: a cache miss each on big instances, so prefetch ahead.
  constexpr int kAhead = 8;
  long h = 0;
  for (int i = 0; i < n_; ++i) {
    if (i + kAhead < n_) dist_.prefetch(i + kAhead, c[i + kAhead]);
    h += dist_.get(i, c[i]);
  }
  return h;
}

HighNode* Search::find(const Config& c, uint64_t hash) const {
  const auto it = explored_.find(hash);
  if (it == explored_.end()) return nullptr;
  for (HighNode* node = it->second; node != nullptr; node = node->same_hash) {
    if (node->config == c) return node;
  }
  return nullptr;
}

HighNode* Search::create(const Config& c, uint64_t hash, HighNode* parent, long h) {
  static const LowNode kRoot{nullptr, -1, kNoCell, 0};
  HighNode& node = high_pool_.emplace_back();
  node.config = c;
  node.hash = hash;
  node.h = h >= 0 ? h : heuristic(c);
  if (parent == nullptr) {
    Priorities priorities(grid_, inst_, dist_);
    priorities.sorted_order(node.order);
    node.priorities = std::move(priorities.values());
  } else {
    // The parent's order is nearly the child's: a merge, not a sort.
    Priorities priorities;
    priorities.values() = parent->priorities;
    node.order = parent->order;
    priorities.advance(c, inst_.goals, node.order);
    node.priorities = std::move(priorities.values());
  }
  node.low.push_back(&kRoot);
  if (parent != nullptr) {
    node.parent = parent;
    const int cost = static_cast<int>(edge_cost(parent->config, c));
    node.g = parent->g + cost;
    // A new node has no neighbours yet: no duplicate check (connect()).
    parent->neighbors.emplace_back(&node, cost);
    node.neighbors.emplace_back(parent, cost);
  }
  HighNode*& head = explored_[hash];
  node.same_hash = head;
  head = &node;
  return &node;
}

const LowNode* Search::next_low_node(HighNode& node) {
  if (node.low_head >= node.low.size()) return nullptr;
  const LowNode* low = node.low[node.low_head++];
  if (low->depth < n_) {
    // Constrain the next agent in priority order to each of its moves, in random order.
    const int agent = node.order[low->depth];
    const CellId v = node.config[agent];
    std::array<CellId, 5> moves;
    int count = 0;
    for (const CellId* u = adj_.begin(v); u != adj_.end(v); ++u) moves[count++] = *u;
    moves[count++] = v;
    for (int k = count - 1; k > 0; --k) std::swap(moves[k], moves[rng_.below(k + 1)]);
    for (int k = 0; k < count; ++k) {
      node.low.push_back(&low_pool_.emplace_back(LowNode{low, agent, moves[k], low->depth + 1}));
    }
  }
  if (node.low_head == node.low.size() && node.low_head > 0) {
    // Everything consumed: release the pointer list early (memory on big instances).
    node.low.clear();
    node.low.shrink_to_fit();
    node.low_head = 0;
  }
  return low;
}

bool Search::generate(const HighNode& node, const LowNode& low, Config& out, long& out_h) {
  constrained_.assign(n_, kNoCell);
  for (const LowNode* l = &low; l != nullptr && l->agent >= 0; l = l->parent) constrained_[l->agent] = l->where;
  out_h = -1;
  if (pibts_.size() == 1) {
    // One sample: nothing to compare; h is computed only if the successor is new.
    out = constrained_;
    return pibts_.front()->generate(node.config, out, node.order);
  }
  long best = -1;
  for (auto& pibt : pibts_) {
    sample_ = constrained_;
    if (!pibt->generate(node.config, sample_, node.order)) continue;
    const long h = heuristic(sample_);
    const long score = edge_cost(node.config, sample_) + h;
    if (best < 0 || score < best) {
      best = score;
      out_h = h;
      out.swap(sample_);
    }
  }
  return best >= 0;
}

void Search::connect(HighNode* a, HighNode* b) {
  if (a == b) return;
  for (const auto& [m, cost] : a->neighbors) {
    if (m == b) return;
  }
  const int cost = static_cast<int>(edge_cost(a->config, b->config));
  a->neighbors.emplace_back(b, cost);
  b->neighbors.emplace_back(a, cost);
}

void Search::rewire(HighNode* from, HighNode* to) {
  if (from == to) return;
  connect(from, to);
  // Label-correcting pass over the explored graph (all edge costs >= 1, so the
  // parent pointers stay a tree rooted at the initial configuration).
  std::deque<HighNode*> queue{from, to};
  while (!queue.empty()) {
    HighNode* n = queue.front();
    queue.pop_front();
    for (const auto& [m, cost] : n->neighbors) {
      if (n->g + cost >= m->g) continue;
      m->g = n->g + cost;
      m->parent = n;
      queue.push_back(m);
      if (goal_ != nullptr && m->f() < goal_->f()) open_.push_back(m);
    }
  }
  on_goal_cost_changed();
}

Solution Search::extract_plan() const {
  Solution plan;
  for (const HighNode* node = goal_; node != nullptr; node = node->parent) plan.push_back(node->config);
  std::reverse(plan.begin(), plan.end());
  return plan;
}

long Search::objective_value(const Solution& plan) const {
  const PlanCost cost = plan_cost(inst_, plan);
  return options_.objective == Objective::SumOfLoss ? cost.sum_of_loss : cost.soc;
}

void Search::on_goal_cost_changed() {
  if (goal_ == nullptr || (best_goal_g_ >= 0 && goal_->g >= best_goal_g_)) return;
  best_goal_g_ = goal_->g;
  const Solution plan = extract_plan();
  shared_.offer(plan, objective_value(plan), deadline_.elapsed_ms(), true);
  seen_version_ = std::max(seen_version_, shared_.version());
}

void Search::graft(const Solution& plan) {
  // Fold a plan found elsewhere into this search graph (lacam3's
  // apply_new_solution): known configurations are rewired, new ones created.
  if (plan.empty() || plan.front() != init_->config) return;
  HighNode* prev = init_;
  for (size_t t = 1; t < plan.size(); ++t) {
    const uint64_t hash = hash_config(plan[t]);
    HighNode* node = find(plan[t], hash);
    if (node != nullptr) {
      rewire(prev, node);
    } else {
      node = create(plan[t], hash, prev);
      open_.push_back(node);
    }
    prev = node;
  }
  if (goal_ == nullptr && prev->h == 0) goal_ = prev;
  on_goal_cost_changed();
}

void Search::remove_from_open(size_t index) {
  if (index + 1 == open_.size()) {
    open_.pop_back();
  } else {
    open_.erase(open_.begin() + static_cast<std::ptrdiff_t>(index));
  }
}

Outcome Search::run(double until_ms, bool stop_at_goal, long max_steps) {
  const long stop_after = max_steps > 0 ? iterations_ + max_steps : -1;
  if (!started_) {
    started_ = true;
    init_ = create(inst_.starts, hash_config(inst_.starts), nullptr);
    open_.push_back(init_);
  }
  Solution incoming;
  while (!open_.empty()) {
    const double now = deadline_.elapsed_ms();
    if (now >= deadline_.limit_ms()) return Outcome::Deadline;
    if (now >= until_ms || iterations_ == stop_after) return Outcome::Running;
    if (shared_.stop.load(std::memory_order_relaxed)) return Outcome::Stopped;
    if (options_.max_iterations > 0 && iterations_ >= options_.max_iterations) return Outcome::Stopped;
    ++iterations_;
    if (grafting_ && shared_.version() != seen_version_ && shared_.fetch_if_newer(seen_version_, incoming, true)) {
      graft(incoming);
    }
    if (stop_at_goal && goal_ != nullptr) return Outcome::Stopped;

    size_t index = open_.size() - 1;
    if (goal_ != nullptr && rng_.uniform() < kRandomPick) index = rng_.below(open_.size());
    HighNode* node = open_[index];
    if (goal_ != nullptr && node->f() >= goal_->f()) {
      remove_from_open(index);  // cannot lead to a cheaper plan
      continue;
    }
    if (goal_ == nullptr && node->h == 0) {
      goal_ = node;
      on_goal_cost_changed();
      if (stop_at_goal) return Outcome::Stopped;
      continue;
    }
    const LowNode* low = next_low_node(*node);
    if (low == nullptr) {
      remove_from_open(index);  // every successor has been generated
      continue;
    }
    long candidate_h = -1;
    if (!generate(*node, *low, candidate_, candidate_h)) continue;
    const uint64_t hash = hash_config(candidate_);
    if (HighNode* known = find(candidate_, hash)) {
      rewire(node, known);
      open_.push_back(goal_ != nullptr && rng_.uniform() < kRestart ? init_ : known);
    } else {
      open_.push_back(create(candidate_, hash, node, candidate_h));
    }
  }
  return Outcome::Exhausted;
}

}  // namespace mapfw::solvers::lacam
