#pragma once
// Grid map: free/obstacle cells, 4-neighbourhood, (row, col) coordinates with
// row 0 on top (SPEC §3). Immutable after construction so it can be shared by
// every thread and every episode that uses the same map.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace mapfw {

using CellId = int32_t;  // row * cols + col
inline constexpr CellId kNoCell = -1;

struct Cell {
  int row = 0;
  int col = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

// Actions in POGEMA's order: 0 wait, 1 up (row-1), 2 down (row+1), 3 left (col-1), 4 right (col+1).
using Action = uint8_t;
inline constexpr int kNumActions = 5;
inline constexpr Action kWait = 0, kUp = 1, kDown = 2, kLeft = 3, kRight = 4;
inline constexpr std::array<int, kNumActions> kActionDRow = {0, -1, 1, 0, 0};
inline constexpr std::array<int, kNumActions> kActionDCol = {0, 0, 0, -1, 1};

class Grid {
 public:
  Grid() = default;
  // `free` holds rows*cols entries, row-major, non-zero for a free cell.
  Grid(int rows, int cols, std::vector<uint8_t> free);
  static Grid empty(int rows, int cols);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int size() const { return rows_ * cols_; }
  int free_count() const { return free_count_; }

  bool in_bounds(int row, int col) const { return row >= 0 && col >= 0 && row < rows_ && col < cols_; }
  bool is_free(int row, int col) const { return in_bounds(row, col) && free_[id(row, col)] != 0; }
  bool is_free(CellId v) const { return v >= 0 && v < size() && free_[v] != 0; }
  CellId id(int row, int col) const { return row * cols_ + col; }
  CellId id(Cell c) const { return id(c.row, c.col); }
  Cell cell(CellId v) const { return {v / cols_, v % cols_}; }

  // The cell reached from free cell v by action a, or kNoCell when it is an
  // obstacle or off the map. Wait returns v.
  CellId move(CellId v, Action a) const { return moves_[static_cast<size_t>(v) * kNumActions + a]; }
  // The action that moves from u to the adjacent cell v (or wait if u == v); -1 if not adjacent.
  int action_between(CellId u, CellId v) const;
  // Free 4-neighbours of v (excluding v), in action order up, down, left, right.
  int neighbors(CellId v, std::array<CellId, 4>& out) const;

  const std::vector<uint8_t>& free_mask() const { return free_; }
  // 4-connected component label of every cell (-1 for obstacles), computed at construction.
  const std::vector<int>& components() const { return components_; }
  int component(CellId v) const { return components_[v]; }
  // Content hash of size and obstacles (FNV-1a 64): identifies a map in results.
  uint64_t hash() const { return hash_; }

 private:
  int rows_ = 0, cols_ = 0, free_count_ = 0;
  uint64_t hash_ = 0;
  std::vector<uint8_t> free_;
  void label_components();
  std::vector<CellId> moves_;
  std::vector<int> components_;
};

std::string hash_hex(uint64_t h);

}  // namespace mapfw
