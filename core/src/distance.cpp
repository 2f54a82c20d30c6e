#include "mapfw/core/distance.hpp"

#include <map>

namespace mapfw {

DistanceTable::DistanceTable(std::shared_ptr<const Grid> grid, CellId goal)
    : grid_(std::move(grid)), goal_(goal), dist_(grid_->size(), kUnknown) {
  if (grid_->is_free(goal_)) {
    dist_[goal_] = 0;
    queue_.reserve(64);
    queue_.push_back(goal_);
  } else {
    finished_ = true;
  }
}

int DistanceTable::expand_until(CellId target) const {
  // BFS with unit weights: a cell's distance is final when it is discovered, so
  // values are published as soon as they are written and readers never lock.
  if (target != kNoCell && !grid_->is_free(target)) return kUnreachable;  // no BFS ever reaches an obstacle
  std::lock_guard lock(mutex_);
  if (target != kNoCell && dist_[target] != kUnknown) return dist_[target];  // settled by another thread
  const Grid& g = *grid_;
  while (head_ < queue_.size()) {
    const CellId u = queue_[head_++];
    const int32_t du = dist_[u];
    bool found = false;
    for (int a = 1; a < kNumActions; ++a) {
      const CellId v = g.move(u, static_cast<Action>(a));
      if (v == kNoCell || dist_[v] != kUnknown) continue;
      std::atomic_ref<int32_t>(dist_[v]).store(du + 1, std::memory_order_release);
      queue_.push_back(v);
      found |= v == target;
    }
    if (found) return du + 1;
  }
  // Exhausted: every cell still unknown is unreachable (get() reads that from finished_).
  std::vector<CellId>().swap(queue_);
  head_ = 0;
  finished_.store(true, std::memory_order_release);
  return target == kNoCell || dist_[target] == kUnknown ? kUnreachable : dist_[target];
}

size_t DistanceTable::settled() const {
  std::lock_guard lock(mutex_);
  if (finished_) return grid_->size();
  return queue_.size();  // every discovered cell is in the queue until the BFS finishes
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
