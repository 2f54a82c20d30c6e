#pragma once
// The common plan that the LNS refiners of one solve call (one per thread)
// refine together. It is a base plan plus the log of rounds accepted since
// ("deltas": agents and their new paths), in commit order. Each refiner keeps
// its own copy (paths and reservations): before a round it applies the
// others' new deltas, so its copy equals the common plan, and it commits its
// own accepted round under the lock, re-checking it against whatever others
// committed meanwhile (Refiner::commit). A plan from a search that beats the
// common plan starts a new epoch with it as the base; refiners on an older
// epoch rejoin by loading the base and the deltas after it. Every path is
// checked against a copy's reservations before it is added there, so each copy
// stays conflict-free whatever happens. Without this, two refiners would be
// two independent chains of which only the better one counts.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <vector>

#include "reservations.hpp"

namespace mapfw::solvers::lns {

struct Delta {
  int author = -1;
  std::vector<int> agents;
  std::vector<Path> paths;  // paths[i] for agents[i]
  long cost_change = 0;     // new minus old objective of these agents (<= 0)
};

// Every member but mutex() expects the caller to hold mutex().
class Exchange {
 public:
  explicit Exchange(int readers) : seen_(readers, 0) {}
  std::mutex& mutex() { return mutex_; }

  bool has_plan() const { return cost_ >= 0; }
  long cost() const { return cost_; }  // objective value of the common plan
  uint64_t epoch() const { return epoch_; }
  // Starts a new epoch from `plan` if it is cheaper than the common plan.
  bool rebase(const Solution& plan, long cost);
  // The base plan of this epoch and the sequence number of the first delta after it.
  const Solution& base() const { return base_; }
  size_t base_seq() const { return base_seq_; }
  size_t head() const { return first_seq_ + log_.size(); }  // sequence number of the next delta
  const Delta& at(size_t seq) const { return log_[seq - first_seq_]; }
  void publish(Delta delta);
  // The common plan up to head(), from a refiner whose copy equals it: the
  // base moves there, so rejoining needs fewer deltas and the log can shrink.
  void snapshot(Solution plan) {
    base_ = std::move(plan);
    base_seq_ = head();
    trim();
  }
  // `reader` has applied everything before `seq`.
  void seen(int reader, size_t seq) {
    seen_[reader] = seq;
    trim();
  }

 private:
  void trim();  // drops deltas every reader has seen and the base does not need

  std::mutex mutex_;
  Solution base_;
  long cost_ = -1;
  uint64_t epoch_ = 0;
  size_t base_seq_ = 0;
  std::deque<Delta> log_;
  size_t first_seq_ = 0;      // sequence number of log_.front()
  std::vector<size_t> seen_;  // per reader
};

}  // namespace mapfw::solvers::lns
