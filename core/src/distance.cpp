#include "mapfw/core/distance.hpp"

#include <map>
#include <new>

namespace mapfw {

namespace {
template <typename T>
T* zeroed_array(size_t n) {
  void* p = std::calloc(n == 0 ? 1 : n, sizeof(T));
  if (p == nullptr) throw std::bad_alloc();
  return static_cast<T*>(p);
}
}  // namespace

DistanceTable::DistanceTable(std::shared_ptr<const Grid> grid, CellId goal)
    : grid_(std::move(grid)), goal_(goal), narrow_(grid_->free_count() < 0xFFFF) {
  // Every distance is below the number of free cells, so the narrow form holds d + 1.
  const size_t cells = static_cast<size_t>(grid_->size());
  if (narrow_) {
    narrow_dist_.reset(zeroed_array<uint16_t>(cells));
  } else {
    wide_dist_.reset(zeroed_array<uint32_t>(cells));
  }
  if (grid_->is_free(goal_)) {
    store(goal_, 1);
    discovered_ = 1;
    queue_.reserve(64);
    queue_.push_back(goal_);
  } else {
    finished_ = true;
  }
}

void DistanceTable::store(CellId v, uint32_t stored) const {
  if (narrow_) {
    std::atomic_ref<uint16_t>(narrow_dist_[v]).store(static_cast<uint16_t>(stored), std::memory_order_release);
  } else {
    std::atomic_ref<uint32_t>(wide_dist_[v]).store(stored, std::memory_order_release);
  }
}

int DistanceTable::expand_until(CellId target) const {
  // BFS with unit weights: a cell's distance is final when it is discovered, so
  // values are published as soon as they are written and readers never lock.
  if (target != kNoCell && !grid_->is_free(target)) return kUnreachable;  // no BFS ever reaches an obstacle
  std::lock_guard lock(mutex_);
  if (target != kNoCell && load(target) != kUnknown) return static_cast<int>(load(target)) - 1;  // by another thread
  const Grid& g = *grid_;
  while (head_ < queue_.size()) {
    if (head_ >= 1024 && 2 * head_ >= queue_.size()) {
      // More than half of the queue is expanded: drop that part (amortised O(1)).
      queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(head_));
      head_ = 0;
    }
    const CellId u = queue_[head_++];
    const uint32_t next = load(u) + 1;
    bool found = false;
    for (int a = 1; a < kNumActions; ++a) {
      const CellId v = g.move(u, static_cast<Action>(a));
      if (v == kNoCell || load(v) != kUnknown) continue;
      store(v, next);
      queue_.push_back(v);
      ++discovered_;
      found |= v == target;
    }
    if (found) return static_cast<int>(next) - 1;
  }
  // Exhausted: every cell still unknown is unreachable (get() reads that from finished_).
  std::vector<CellId>().swap(queue_);
  head_ = 0;
  finished_.store(true, std::memory_order_release);
  return target == kNoCell || load(target) == kUnknown ? kUnreachable : static_cast<int>(load(target)) - 1;
}

size_t DistanceTable::settled() const {
  std::lock_guard lock(mutex_);
  if (finished_) return grid_->size();
  return discovered_;
}

const DistanceTable& DistanceCache::table(CellId goal) {
  std::lock_guard lock(mutex_);
  auto& slot = tables_[goal];
  if (!slot) slot = std::make_unique<DistanceTable>(grid_, goal);
  return *slot;
}

size_t DistanceCache::tables() const {
  std::lock_guard lock(mutex_);
  return tables_.size();
}

std::shared_ptr<DistanceCache> DistanceCache::for_grid(const Grid& grid) {
  static std::mutex registry_mutex;
  static std::multimap<uint64_t, std::weak_ptr<DistanceCache>> registry;
  std::lock_guard lock(registry_mutex);
  auto [lo, hi] = registry.equal_range(grid.hash());
  for (auto it = lo; it != hi;) {
    if (auto cache = it->second.lock()) {
      const Grid& g = cache->grid();
      if (g.rows() == grid.rows() && g.cols() == grid.cols() && g.free_mask() == grid.free_mask()) return cache;
      ++it;
    } else {
      it = registry.erase(it);
    }
  }
  auto cache = std::make_shared<DistanceCache>(std::make_shared<const Grid>(grid));
  registry.emplace(grid.hash(), cache);
  return cache;
}

}  // namespace mapfw
