#pragma once
// One LaCAM* search (reference/lacam.md §3): depth-first search over
// configurations, successors generated lazily by PIBT under the constraints of
// a breadth-first low-level tree, g-values rewired when a known configuration
// is reached more cheaply, random restarts. Several searches with different
// seeds may run in threads and share their best plans through SharedIncumbent.
#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "mapfw/core/rng.hpp"
#include "mapfw/solvers/deadline.hpp"
#include "mapfw/solvers/pibt.hpp"
#include "mapfw/solvers/priorities.hpp"
#include "mapfw/solvers/solve_types.hpp"

namespace mapfw::solvers::lacam {

// The best plan any search has found, for all searches of one solve call.
class SharedIncumbent {
 public:
  // Offers a plan; kept if it beats the current one under the objective.
  // Plans from searches may be grafted into the other searches' graphs; the
  // refiners' frequent small improvements are not (memory), `from_search` false.
  void offer(const Solution& plan, long objective_value, double elapsed_ms, bool from_search);
  // Copies the best plan if its version is newer than `seen` (and, with
  // only_search, if a search found it); returns whether it did.
  bool fetch_if_newer(uint64_t& seen, Solution& out, bool only_search = false) const;
  uint64_t version() const { return version_.load(std::memory_order_acquire); }
  long best_value() const;
  double first_ms() const;
  // Every plan kept, in order: its value, when, and from a search or not.
  std::vector<Improvement> improvements() const;
  Solution take();

  // A plan whose objective equals this bound is optimal: offering it stops every worker.
  void set_lower_bound(long bound) { lower_bound_ = bound; }
  // Told of every plan kept (its value and time), under the incumbent's lock.
  void set_listener(std::function<void(long value, double at_ms)> listener) { listener_ = std::move(listener); }
  bool reached_lower_bound() const { return reached_lower_bound_.load(); }

  std::atomic<bool> stop{false};  // set when a search proves optimality or infeasibility

 private:
  mutable std::mutex mutex_;
  Solution plan_;
  long value_ = -1;
  bool from_search_ = false;
  double first_ms_ = -1.0;
  std::vector<Improvement> improvements_;
  long lower_bound_ = -1;
  std::function<void(long, double)> listener_;
  std::atomic<bool> reached_lower_bound_{false};
  std::atomic<uint64_t> version_{0};
};

struct LowNode {
  const LowNode* parent;
  int32_t agent;  // the constrained agent (-1 at the root)
  CellId where;
  int32_t depth;  // number of constraints
};

struct HighNode {
  Config config;
  std::vector<int> order;          // agents by decreasing priority
  std::vector<double> priorities;
  HighNode* parent = nullptr;
  std::vector<std::pair<HighNode*, int>> neighbors;  // with edge cost
  long g = 0, h = 0;
  uint64_t hash = 0;
  HighNode* same_hash = nullptr;  // chain in the explored table
  std::vector<const LowNode*> low;  // FIFO of low-level nodes still to try
  size_t low_head = 0;
  long f() const { return g + h; }
};

enum class Outcome { Running, Exhausted, Stopped, Deadline };

class Search {
 public:
  Search(const Grid& grid, const Instance& inst, const AgentDistances& dist, const Adjacency& adjacency,
         const SolveOptions& options, uint64_t seed, const Deadline& deadline, SharedIncumbent& shared,
         const Guidance* guidance = nullptr, int samples = 0);
  Search(const Search&) = delete;
  Search& operator=(const Search&) = delete;
  // Runs until `until_ms` (on the solve deadline's clock) or the deadline, a
  // proof (search space exhausted), or, with stop_at_goal, a known solution.
  // Later calls resume the same search.
  // `max_steps` > 0 also ends the call after that many iterations.
  Outcome run(double until_ms, bool stop_at_goal, long max_steps = 0);
  long iterations() const { return iterations_; }
  // Whether plans of other searches are grafted in (on by default).
  void set_grafting(bool on) { grafting_ = on; }
  bool found_goal() const { return goal_ != nullptr; }

 private:
  HighNode* find(const Config& c, uint64_t hash) const;
  // h < 0: computed here.
  HighNode* create(const Config& c, uint64_t hash, HighNode* parent, long h = -1);
  const LowNode* next_low_node(HighNode& node);
  // The best of the PIBT samples under the low node's constraints; out_h is its
  // h when the samples were scored, else -1.
  bool generate(const HighNode& node, const LowNode& low, Config& out, long& out_h);
  void connect(HighNode* a, HighNode* b);
  void rewire(HighNode* from, HighNode* to);
  void on_goal_cost_changed();
  void graft(const Solution& plan);
  long edge_cost(const Config& a, const Config& b) const;
  long heuristic(const Config& c) const;
  uint64_t hash_config(const Config& c) const;
  Solution extract_plan() const;
  long objective_value(const Solution& plan) const;
  void remove_from_open(size_t index);

  const Grid& grid_;
  const Instance& inst_;
  const AgentDistances& dist_;
  const Adjacency& adj_;
  const SolveOptions& options_;
  const Deadline& deadline_;
  SharedIncumbent& shared_;
  const int n_;
  Rng rng_;
  std::vector<std::unique_ptr<PibtStep>> pibts_;  // one per Monte-Carlo sample
  std::deque<LowNode> low_pool_;
  std::deque<HighNode> high_pool_;
  std::unordered_map<uint64_t, HighNode*> explored_;
  std::vector<HighNode*> open_;  // a stack: the back is the front of lacam3's deque
  HighNode* init_ = nullptr;
  HighNode* goal_ = nullptr;
  long best_goal_g_ = -1;
  long iterations_ = 0;
  uint64_t seen_version_ = 0;
  bool started_ = false;
  bool grafting_ = true;
  // Scratch buffers of generate().
  Config constrained_, candidate_, sample_;
};

}  // namespace mapfw::solvers::lacam
