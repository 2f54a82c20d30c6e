#include "mapfw/core/distance.hpp"

#include <map>

namespace mapfw {

DistanceTable::DistanceTable(std::shared_ptr<const Grid> grid, CellId goal)
    : grid_(std::move(grid)), goal_(goal), dist_(new std::atomic<int32_t>[grid_->size()]) {
  const int n = grid_->size();
  for (int i = 0; i < n; ++i) dist_[i].store(kUnknown, std::memory_order_relaxed);
  if (grid_->is_free(goal_)) {
    dist_[goal_].store(0, std::memory_order_relaxed);
    queue_.reserve(64);
    queue_.push_back(goal_);
  } else {
    finished_ = true;
  }
}

int DistanceTable::expand_until(CellId target) const {
  // BFS with unit weights: a cell's distance is final when it is discovered, so
  // values are published as soon as they are written and readers never lock.
  std::lock_guard lock(mutex_);
  if (target != kNoCell) {
    const int32_t d = dist_[target].load(std::memory_order_relaxed);
    if (d != kUnknown) return d;
  }
  const Grid& g = *grid_;
  while (head_ < queue_.size()) {
    const CellId u = queue_[head_++];
    const int32_t du = dist_[u].load(std::memory_order_relaxed);
    bool found = false;
    for (int a = 1; a < kNumActions; ++a) {
      const CellId v = g.move(u, static_cast<Action>(a));
      if (v == kNoCell || dist_[v].load(std::memory_order_relaxed) != kUnknown) continue;
      dist_[v].store(du + 1, std::memory_order_release);
      queue_.push_back(v);
      found |= v == target;
    }
    if (found) return du + 1;
  }
  if (!finished_) {
    finished_ = true;
    // Everything not reached is unreachable: mark it so later reads need no lock.
    for (int i = 0; i < g.size(); ++i)
      if (dist_[i].load(std::memory_order_relaxed) == kUnknown) dist_[i].store(kUnreachable, std::memory_order_release);
    std::vector<CellId>().swap(queue_);
    head_ = 0;
  }
  return target == kNoCell ? 0 : dist_[target].load(std::memory_order_relaxed);
}

size_t DistanceTable::settled() const {
  std::lock_guard lock(mutex_);
  if (finished_) return grid_->size();
  return queue_.size();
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
