#pragma once
// Exact BFS distances to one goal, computed lazily: a query expands the BFS
// only until the asked cell is reached, and later queries resume it. Tables are
// shared per (map, goal) through DistanceCache by every user in the process:
// the simulator's metrics, the solvers and the tokenizer.
#include <atomic>
#include <cstdint>
#include <cstdlib>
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
    const uint32_t stored = load(v);
    if (stored != kUnknown) return static_cast<int>(stored) - 1;
    if (finished_.load(std::memory_order_acquire)) return kUnreachable;
    return expand_until(v);
  }
  // Finishes the BFS (e.g. before timing-sensitive work).
  void complete() const { expand_until(kNoCell); }
  // Number of cells whose distance is known so far.
  size_t settled() const;
  // Bytes of storage per cell: 2 on maps with fewer than 65,535 free cells, else 4.
  int bytes_per_cell() const { return narrow_ ? 2 : 4; }

 private:
  // A cell stores distance + 1, and 0 while unknown: storage comes zeroed from
  // calloc, whose large blocks are fresh pages the kernel maps only when a BFS
  // first writes them, so parts of the map no query reached cost no memory.
  static constexpr uint32_t kUnknown = 0;
  struct FreeDeleter {
    void operator()(void* p) const { std::free(p); }
  };
  uint32_t load(CellId v) const {
    if (narrow_) return std::atomic_ref<uint16_t>(narrow_dist_[v]).load(std::memory_order_acquire);
    return std::atomic_ref<uint32_t>(wide_dist_[v]).load(std::memory_order_acquire);
  }
  void store(CellId v, uint32_t stored) const;
  int expand_until(CellId target) const;

  std::shared_ptr<const Grid> grid_;
  CellId goal_;
  // Written under mutex_, read lock-free through std::atomic_ref: a cell's entry
  // changes once, from kUnknown to its final value. One of the two is allocated:
  // 16-bit entries whenever every distance fits (10,000 tables on a 164x340
  // warehouse: 1.1 GB instead of 2.2 GB).
  bool narrow_;
  std::unique_ptr<uint16_t[], FreeDeleter> narrow_dist_;
  std::unique_ptr<uint32_t[], FreeDeleter> wide_dist_;
  // BFS frontier: queue_[head_..] is still to expand; the expanded prefix is
  // dropped now and then, so the queue holds about one frontier, not the map.
  mutable std::vector<CellId> queue_;
  mutable size_t head_ = 0;
  mutable size_t discovered_ = 0;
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
