#include "mapfw/core/grid.hpp"

#include <cstdio>
#include <stdexcept>

#include "mapfw/core/limits.hpp"

namespace mapfw {

namespace {
uint64_t fnv1a(uint64_t h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}
// rows x cols in 64 bits, refused when it cannot be numbered by a CellId.
size_t checked_cells(int rows, int cols) {
  const int64_t cells = static_cast<int64_t>(rows) * cols;
  if (rows < 0 || cols < 0 || cells > kMaxGridCells)
    throw std::invalid_argument("Grid: " + std::to_string(rows) + " x " + std::to_string(cols) + " = " +
                                std::to_string(cells) + " cells, more than the " + std::to_string(kMaxGridCells) +
                                " cell ids");
  return static_cast<size_t>(cells);
}
}  // namespace

Grid::Grid(int rows, int cols, std::vector<uint8_t> free) : rows_(rows), cols_(cols), free_(std::move(free)) {
  if (free_.size() != checked_cells(rows, cols))
    throw std::invalid_argument("Grid: cell mask does not match rows x cols");
  for (auto& f : free_) f = f ? 1 : 0;
  moves_.assign(static_cast<size_t>(size()) * kNumActions, kNoCell);
  for (int r = 0; r < rows_; ++r)
    for (int c = 0; c < cols_; ++c) {
      const CellId v = id(r, c);
      if (!free_[v]) continue;
      ++free_count_;
      for (int a = 0; a < kNumActions; ++a) {
        const int nr = r + kActionDRow[a], nc = c + kActionDCol[a];
        if (is_free(nr, nc)) moves_[static_cast<size_t>(v) * kNumActions + a] = id(nr, nc);
      }
    }
  uint64_t h = 0xcbf29ce484222325ULL;
  h = fnv1a(h, &rows_, sizeof rows_);
  h = fnv1a(h, &cols_, sizeof cols_);
  hash_ = fnv1a(h, free_.data(), free_.size());
  label_components();
}

Grid Grid::empty(int rows, int cols) {
  return Grid(rows, cols, std::vector<uint8_t>(checked_cells(rows, cols), 1));
}

int Grid::action_between(CellId u, CellId v) const {
  for (int a = 0; a < kNumActions; ++a)
    if (move(u, static_cast<Action>(a)) == v) return a;
  return -1;
}

int Grid::neighbors(CellId v, std::array<CellId, 4>& out) const {
  int n = 0;
  for (int a = 1; a < kNumActions; ++a) {
    const CellId u = move(v, static_cast<Action>(a));
    if (u != kNoCell) out[n++] = u;
  }
  return n;
}

void Grid::label_components() {
  std::vector<int> label(size(), -1);
  std::vector<CellId> queue;
  int next = 0;
  for (CellId s = 0; s < size(); ++s) {
    if (!free_[s] || label[s] >= 0) continue;
    label[s] = next;
    queue.assign(1, s);
    for (size_t head = 0; head < queue.size(); ++head) {
      std::array<CellId, 4> nb;
      const int k = neighbors(queue[head], nb);
      for (int i = 0; i < k; ++i)
        if (label[nb[i]] < 0) {
          label[nb[i]] = next;
          queue.push_back(nb[i]);
        }
    }
    ++next;
  }
  components_ = std::move(label);
}

std::string hash_hex(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace mapfw
