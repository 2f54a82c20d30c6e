#include "mapfw/core/distance.hpp"

#include <algorithm>
#include <cstdlib>
#include <new>

#include "table_arena.hpp"

namespace mapfw {

size_t DistanceTable::storage_bytes(const FreeCells& cells) {
  // Every distance is below the number of free cells, so the narrow form holds d + 1.
  const size_t n = static_cast<size_t>(cells.count()) + 1;  // + the sentinel entry
  return n * (cells.count() < 0xFFFF ? sizeof(uint16_t) : sizeof(uint32_t));
}

DistanceTable::DistanceTable(std::shared_ptr<const Grid> grid, CellId goal)
    : cells_(std::make_shared<const FreeCells>(*grid)), goal_(goal), narrow_(cells_->count() < 0xFFFF) {
  void* storage = std::calloc(std::max<size_t>(1, storage_bytes(*cells_)), 1);
  if (storage == nullptr) throw std::bad_alloc();
  owns_storage_ = true;
  init(storage);
}

DistanceTable::DistanceTable(std::shared_ptr<const FreeCells> cells, CellId goal, void* storage)
    : cells_(std::move(cells)), goal_(goal), narrow_(cells_->count() < 0xFFFF) {
  init(storage);
}

DistanceTable::~DistanceTable() {
  if (owns_storage_) std::free(narrow_ ? static_cast<void*>(narrow_dist_) : static_cast<void*>(wide_dist_));
}

void DistanceTable::init(void* storage) {
  // The sentinel entry reads as known: the BFS never queues it.
  if (narrow_) {
    narrow_dist_ = static_cast<uint16_t*>(storage);
    narrow_dist_[cells_->sentinel()] = 0xFFFF;
  } else {
    wide_dist_ = static_cast<uint32_t*>(storage);
    wide_dist_[cells_->sentinel()] = 0xFFFFFFFF;
  }
  const int32_t g = goal_ >= 0 && goal_ < cells_->grid_size() ? cells_->index(goal_) : -1;
  if (g < 0) {
    finished_ = true;  // an obstacle: nothing is reachable
    return;
  }
  if (narrow_) {
    narrow_dist_[g] = 1;
  } else {
    wide_dist_[g] = 1;
  }
  discovered_ = 1;
  queue_.reserve(64);
  queue_.push_back(g);
}

int DistanceTable::expand_until(int32_t target) const {
  std::lock_guard lock(mutex_);
  if (target >= 0 && load(target) != kUnknown) return static_cast<int>(load(target)) - 1;  // by another thread
  if (finished_.load(std::memory_order_relaxed)) return kUnreachable;
  return narrow_ ? expand(narrow_dist_, target) : expand(wide_dist_, target);
}

namespace {
constexpr size_t kPrefetchAhead = 8;  // queue entries
}  // namespace

template <typename T>
int DistanceTable::expand(T* dist, int32_t target) const {
  // BFS with unit weights: a cell's distance is final when it is discovered, so
  // it is published at once and readers never lock. An entry is the only thing
  // it publishes, so relaxed stores suffice (and leave the loop to the
  // optimiser); finished_ is released after all of them.
  const auto entry = [dist](int32_t v) { return std::atomic_ref<T>(dist[v]); };
  const FreeCells& cells = *cells_;
  // The frontier in locals (written back below), so that it lives in registers.
  std::vector<int32_t> queue;
  queue.swap(queue_);
  size_t head = head_;
  size_t discovered = discovered_;
  int found = -1;
  while (head < queue.size()) {
    if (head >= 1024 && 2 * head >= queue.size()) {
      // More than half of the queue is expanded: drop that part (amortised O(1)).
      queue.erase(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(head));
      head = 0;
    }
    if (head + kPrefetchAhead < queue.size()) {
      // A table is fresh memory the BFS wave touches line by line: without
      // this, most of the loop waits for neighbours' entries.
      const int32_t* ahead = cells.neighbors(queue[head + kPrefetchAhead]);
      for (int k = 0; k < 4; ++k) __builtin_prefetch(dist + ahead[k], 1);
    }
    const int32_t u = queue[head++];
    const T next = static_cast<T>(entry(u).load(std::memory_order_relaxed) + 1);
    const int32_t* nb = cells.neighbors(u);
    for (int k = 0; k < 4; ++k) {
      const int32_t v = nb[k];
      if (entry(v).load(std::memory_order_relaxed) != kUnknown) continue;
      entry(v).store(next, std::memory_order_relaxed);
      queue.push_back(v);
      ++discovered;
      if (v == target) found = static_cast<int>(next) - 1;
    }
    if (found >= 0) break;
  }
  discovered_ = discovered;
  if (found >= 0) {
    queue.swap(queue_);
    head_ = head;
    return found;
  }
  // Exhausted: every cell still unknown is unreachable (get() reads that from finished_).
  head_ = 0;
  finished_.store(true, std::memory_order_release);
  return target < 0 || load(target) == kUnknown ? kUnreachable : static_cast<int>(load(target)) - 1;
}

size_t DistanceTable::settled() const {
  std::lock_guard lock(mutex_);
  if (finished_) return static_cast<size_t>(cells_->grid_size());
  return discovered_;
}

DistanceCache::DistanceCache(std::shared_ptr<const Grid> grid)
    : grid_(std::move(grid)), cells_(std::make_shared<const FreeCells>(*grid_)), arena_(std::make_unique<TableArena>()) {}

DistanceCache::DistanceCache(const Grid& grid) : DistanceCache(std::make_shared<const Grid>(grid)) {}

DistanceCache::~DistanceCache() = default;

const DistanceTable& DistanceCache::table(CellId goal) {
  std::lock_guard lock(mutex_);
  auto& slot = tables_[goal];
  if (!slot) {
    void* storage = arena_->allocate(DistanceTable::storage_bytes(*cells_));
    slot = std::make_unique<DistanceTable>(cells_, goal, storage);
  }
  return *slot;
}

size_t DistanceCache::tables() const {
  std::lock_guard lock(mutex_);
  return tables_.size();
}

std::shared_ptr<DistanceCache> DistanceCaches::of(const Grid& grid) {
  std::lock_guard lock(mutex_);
  auto [lo, hi] = caches_.equal_range(grid.hash());
  for (auto it = lo; it != hi;) {
    if (auto cache = it->second.lock()) {
      const Grid& g = cache->grid();
      if (g.rows() == grid.rows() && g.cols() == grid.cols() && g.free_mask() == grid.free_mask()) return cache;
      ++it;
    } else {
      it = caches_.erase(it);
    }
  }
  auto cache = std::make_shared<DistanceCache>(grid);
  caches_.emplace(grid.hash(), cache);
  return cache;
}

}  // namespace mapfw
