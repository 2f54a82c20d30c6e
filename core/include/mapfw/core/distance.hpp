#pragma once
// Exact BFS distances to one goal, computed lazily: a query expands the BFS
// only until the asked cell is reached, and later queries resume it. A map's
// tables live in one DistanceCache, which its users share by passing it on: an
// episode's simulator carries it (Simulator::distances) to the solvers, the
// tokenizer and the model's shield; who runs many episodes at once owns a
// DistanceCaches, which hands the episodes of one map the same cache.
#include <atomic>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "mapfw/core/free_cells.hpp"
#include "mapfw/core/grid.hpp"

namespace mapfw {

inline constexpr int kUnreachable = std::numeric_limits<int>::max();

class TableArena;

class DistanceTable {
 public:
  // A table with its own storage (tests, one-off queries).
  DistanceTable(std::shared_ptr<const Grid> grid, CellId goal);
  // A table in `storage`: zeroed, storage_bytes(cells) long, outliving the table (DistanceCache's arena).
  DistanceTable(std::shared_ptr<const FreeCells> cells, CellId goal, void* storage);
  ~DistanceTable();
  DistanceTable(const DistanceTable&) = delete;
  DistanceTable& operator=(const DistanceTable&) = delete;

  CellId goal() const { return goal_; }
  // Distance from v (a cell of the grid) to the goal (kUnreachable for
  // obstacles and other components). Thread-safe: settled cells are read without a lock.
  int get(CellId v) const {
    const int32_t d = cells_->index(v);
    if (d < 0) return kUnreachable;
    const uint32_t stored = load(d);
    if (stored != kUnknown) return static_cast<int>(stored) - 1;
    if (finished_.load(std::memory_order_acquire)) {
      // The BFS may have reached v between the two loads: look again.
      const uint32_t last = load(d);
      return last != kUnknown ? static_cast<int>(last) - 1 : kUnreachable;
    }
    return expand_until(d);
  }
  // A hint that get(v) comes soon: starts loading v's entry (hot loops over many
  // agents' tables prefetch a few agents ahead).
  void prefetch(CellId v) const {
    const int32_t d = cells_->index(v);
    if (d >= 0) __builtin_prefetch(narrow_ ? static_cast<const void*>(narrow_dist_ + d) : static_cast<const void*>(wide_dist_ + d));
  }
  // Finishes the BFS (e.g. before timing-sensitive work).
  void complete() const { expand_until(-1); }
  // Number of cells whose distance is known so far.
  size_t settled() const;
  // Bytes of storage per free cell: 2 on maps with fewer than 65,535 free cells, else 4.
  int bytes_per_cell() const { return narrow_ ? 2 : 4; }
  static size_t storage_bytes(const FreeCells& cells);

 private:
  // An entry holds distance + 1, and 0 while unknown, so storage starts as
  // zeroed memory whose pages the kernel maps only when a BFS first writes them.
  static constexpr uint32_t kUnknown = 0;
  // Relaxed: an entry publishes nothing but itself.
  uint32_t load(int32_t d) const {
    if (narrow_) return std::atomic_ref<uint16_t>(narrow_dist_[d]).load(std::memory_order_relaxed);
    return std::atomic_ref<uint32_t>(wide_dist_[d]).load(std::memory_order_relaxed);
  }
  void init(void* storage);
  // Expands until dense cell `target` is reached (-1: to the end); returns its distance.
  int expand_until(int32_t target) const;
  template <typename T>
  int expand(T* dist, int32_t target) const;

  std::shared_ptr<const FreeCells> cells_;
  CellId goal_;
  // Indexed by dense free-cell id (FreeCells). Written under mutex_, read
  // lock-free through std::atomic_ref: an entry changes once, from kUnknown to
  // its final value. 16-bit entries whenever every distance fits.
  bool narrow_;
  bool owns_storage_ = false;
  uint16_t* narrow_dist_ = nullptr;
  uint32_t* wide_dist_ = nullptr;
  // BFS frontier (dense ids): queue_[head_..] is still to expand; the expanded
  // prefix is dropped now and then, so the queue holds about one frontier, not the map.
  mutable std::vector<int32_t> queue_;
  mutable size_t head_ = 0;
  mutable size_t discovered_ = 0;
  mutable std::atomic<bool> finished_{false};
  mutable std::mutex mutex_;
};

// All distance tables of one map. Thread-safe.
class DistanceCache {
 public:
  explicit DistanceCache(std::shared_ptr<const Grid> grid);
  explicit DistanceCache(const Grid& grid);  // of a copy of `grid`
  ~DistanceCache();
  const Grid& grid() const { return *grid_; }
  const std::shared_ptr<const Grid>& grid_ptr() const { return grid_; }
  const FreeCells& free_cells() const { return *cells_; }
  const DistanceTable& table(CellId goal);
  size_t tables() const;

 private:
  std::shared_ptr<const Grid> grid_;
  std::shared_ptr<const FreeCells> cells_;
  mutable std::mutex mutex_;
  std::unique_ptr<TableArena> arena_;  // the tables' storage; declared first, destroyed last
  std::unordered_map<CellId, std::unique_ptr<DistanceTable>> tables_;
};

// The distance caches of the maps that one owner's episodes run on (an evaluation's runner, dataset
// generation): every caller with an equal grid (same hash and cells) gets the same cache while any
// of them holds it; a cache nobody holds is dropped, so its tables never outlive their episodes.
// Thread-safe.
class DistanceCaches {
 public:
  std::shared_ptr<DistanceCache> of(const Grid& grid);

 private:
  std::mutex mutex_;
  std::multimap<uint64_t, std::weak_ptr<DistanceCache>> caches_;  // by grid hash
};

}  // namespace mapfw
