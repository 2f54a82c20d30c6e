#pragma once
// Exact BFS distances to one goal, computed lazily: a query expands the BFS
// only until the asked cell is reached, and later queries resume it. Tables are
// shared per (map, goal) through DistanceCache by every user in the process:
// the simulator's metrics, the solvers and the tokenizer.
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "mapfw/core/grid.hpp"

namespace mapfw {

inline constexpr int kUnreachable = std::numeric_limits<int>::max();

class DistanceTable {
 public:
  DistanceTable(std::shared_ptr<const Grid> grid, CellId goal);
  DistanceTable(const DistanceTable&) = delete;
  DistanceTable& operator=(const DistanceTable&) = delete;

  CellId goal() const { return goal_; }
  // Distance from v to the goal (kUnreachable for obstacles and other components).
  // Thread-safe: settled cells are read without a lock.
  int get(CellId v) const {
    const int32_t d = std::atomic_ref<int32_t>(dist_[v]).load(std::memory_order_acquire);
    if (d != kUnknown) return d;
    if (finished_.load(std::memory_order_acquire)) return kUnreachable;
    return expand_until(v);
  }
  // Finishes the BFS (e.g. before timing-sensitive work).
  void complete() const { expand_until(kNoCell); }
  // Number of cells whose distance is known so far.
  size_t settled() const;

 private:
  static constexpr int32_t kUnknown = -1;
  int expand_until(CellId target) const;

  std::shared_ptr<const Grid> grid_;
  CellId goal_;
  // Written under mutex_, read lock-free through std::atomic_ref: a cell's entry
  // changes once, from kUnknown to its final distance.
  mutable std::vector<int32_t> dist_;
  mutable std::vector<CellId> queue_;
  mutable size_t head_ = 0;
  mutable std::atomic<bool> finished_{false};
  mutable std::mutex mutex_;
};

// All distance tables of one map. Thread-safe.
class DistanceCache {
 public:
  explicit DistanceCache(std::shared_ptr<const Grid> grid) : grid_(std::move(grid)) {}
  const Grid& grid() const { return *grid_; }
  const std::shared_ptr<const Grid>& grid_ptr() const { return grid_; }
  const DistanceTable& table(CellId goal);
  size_t tables() const;

  // The process-wide cache of a map: every caller with an equal grid (same
  // hash and cells) shares one cache while any of them holds it.
  static std::shared_ptr<DistanceCache> for_grid(const Grid& grid);

 private:
  std::shared_ptr<const Grid> grid_;
  mutable std::mutex mutex_;
  std::unordered_map<CellId, std::unique_ptr<DistanceTable>> tables_;
};

}  // namespace mapfw
