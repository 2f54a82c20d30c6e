#include "mapfw/osm/downsample.hpp"
#include "mapfw/osm/tile_stats.hpp"

#include <algorithm>
#include <deque>
#include <stdexcept>
#include <vector>

namespace mapfw::osm {

Grid downsample_connected(const Grid& source, int rows, int cols, double min_free_share) {
  if (rows <= 0 || cols <= 0 || rows > source.rows() || cols > source.cols())
    throw std::invalid_argument("downsample_connected: target size must be 1.." + std::to_string(source.rows()) +
                                " x 1.." + std::to_string(source.cols()));
  const std::vector<int>& label = source.components();
  const int lcc = largest_component(source);
  if (lcc < 0) return Grid(rows, cols, std::vector<uint8_t>(static_cast<size_t>(rows) * cols, 0));

  // Cells of the largest component per block. Block i spans source rows
  // [i*R/rows, (i+1)*R/rows): adjacent source cells fall into the same or
  // 4-adjacent blocks, so the blocks the component touches are 4-connected.
  const int n = rows * cols;
  std::vector<int> lcc_cells(n, 0), block_cells(n, 0);
  for (int r = 0; r < source.rows(); ++r) {
    const int br = static_cast<int>(static_cast<long long>(r) * rows / source.rows());
    for (int c = 0; c < source.cols(); ++c) {
      const int bc = static_cast<int>(static_cast<long long>(c) * cols / source.cols());
      ++block_cells[br * cols + bc];
      if (label[source.id(r, c)] == lcc) ++lcc_cells[br * cols + bc];
    }
  }
  std::vector<uint8_t> touched(n), free(n);
  for (int v = 0; v < n; ++v) {
    touched[v] = lcc_cells[v] > 0;
    free[v] = lcc_cells[v] > 0 && lcc_cells[v] >= min_free_share * block_cells[v];
  }
  if (std::find(free.begin(), free.end(), 1) == free.end()) {
    // A thin component fills no block enough: start from its densest block.
    free[std::max_element(lcc_cells.begin(), lcc_cells.end()) - lcc_cells.begin()] = 1;
  }

  // Grow one joined piece: breadth-first search from it through touched blocks;
  // the first free block of another piece found is linked by the shortest path
  // (those blocks are opened), then the search restarts from the larger piece.
  const auto neighbours = [&](int v, auto&& visit) {
    const int r = v / cols, c = v % cols;
    if (r > 0) visit(v - cols);
    if (r + 1 < rows) visit(v + cols);
    if (c > 0) visit(v - 1);
    if (c + 1 < cols) visit(v + 1);
  };
  std::vector<uint8_t> joined(n, 0);
  std::vector<int> parent(n);
  std::deque<int> queue;
  const auto absorb_piece = [&](int seed) {  // flood the free piece containing seed into `joined`
    std::vector<int> stack{seed};
    joined[seed] = 1;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      neighbours(v, [&](int u) {
        if (free[u] && !joined[u]) {
          joined[u] = 1;
          stack.push_back(u);
        }
      });
    }
  };
  absorb_piece(static_cast<int>(std::find(free.begin(), free.end(), 1) - free.begin()));
  for (;;) {
    std::fill(parent.begin(), parent.end(), -2);
    queue.clear();
    for (int v = 0; v < n; ++v)
      if (joined[v]) {
        parent[v] = -1;
        queue.push_back(v);
      }
    int found = -1;
    while (!queue.empty() && found < 0) {
      const int v = queue.front();
      queue.pop_front();
      neighbours(v, [&](int u) {
        if (found >= 0 || parent[u] != -2 || !touched[u]) return;
        parent[u] = v;
        if (free[u]) found = u;
        else queue.push_back(u);
      });
    }
    if (found < 0) break;  // every free piece is joined (touched blocks are connected)
    for (int v = parent[found]; v >= 0 && !joined[v]; v = parent[v]) {
      free[v] = 1;
      joined[v] = 1;
    }
    absorb_piece(found);
  }
  // Free blocks not joined cannot exist (see above), but keep the guarantee explicit.
  for (int v = 0; v < n; ++v) free[v] = joined[v];
  return Grid(rows, cols, std::move(free));
}

}  // namespace mapfw::osm
