#include "mapfw/osm/morphology.hpp"

#include "mapfw/core/grid.hpp"

namespace mapfw::osm {

void open_free(Mask& mask, int k) {
  if (k <= 1 || mask.rows < k || mask.cols < k) return;
  const int R = mask.rows, C = mask.cols, W = C + 1;
  // Summed-area table of free cells, then a 2-D difference array marking every
  // cell covered by some all-free k x k square: O(cells) for any k.
  std::vector<int> sum(static_cast<size_t>(R + 1) * W, 0);
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c)
      sum[(r + 1) * W + c + 1] = (mask.at(r, c) ? 1 : 0) + sum[r * W + c + 1] + sum[(r + 1) * W + c] - sum[r * W + c];
  std::vector<int> cover(static_cast<size_t>(R + 1) * W, 0);
  const int full = k * k;
  for (int r = 0; r + k <= R; ++r)
    for (int c = 0; c + k <= C; ++c) {
      const int s = sum[(r + k) * W + c + k] - sum[r * W + c + k] - sum[(r + k) * W + c] + sum[r * W + c];
      if (s != full) continue;
      cover[r * W + c] += 1;
      cover[r * W + c + k] -= 1;
      cover[(r + k) * W + c] -= 1;
      cover[(r + k) * W + c + k] += 1;
    }
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) {
      int& v = cover[r * W + c];
      if (r > 0) v += cover[(r - 1) * W + c];
      if (c > 0) v += cover[r * W + c - 1];
      if (r > 0 && c > 0) v -= cover[(r - 1) * W + c - 1];
      if (v <= 0) mask.at(r, c) = 0;
    }
}

void open_blocked(Mask& mask, int k) {
  if (k <= 1) return;
  for (auto& v : mask.cells) v = v ? 0 : 1;
  open_free(mask, k);
  for (auto& v : mask.cells) v = v ? 0 : 1;
}

void remove_small_components(Mask& mask, uint8_t value, int min_cells) {
  if (min_cells <= 1) return;
  std::vector<uint8_t> is_value(mask.cells.size());
  for (size_t i = 0; i < mask.cells.size(); ++i) is_value[i] = (mask.cells[i] != 0) == (value != 0) ? 1 : 0;
  const Grid grid(mask.rows, mask.cols, std::move(is_value));
  const std::vector<int>& label = grid.components();
  int labels = 0;
  for (int l : label) labels = std::max(labels, l + 1);
  std::vector<int> size(labels, 0);
  std::vector<uint8_t> on_border(labels, 0);
  for (int r = 0; r < mask.rows; ++r)
    for (int c = 0; c < mask.cols; ++c) {
      const int l = label[grid.id(r, c)];
      if (l < 0) continue;
      ++size[l];
      if (r == 0 || c == 0 || r == mask.rows - 1 || c == mask.cols - 1) on_border[l] = 1;
    }
  const uint8_t flipped = value ? 0 : 1;
  for (size_t i = 0; i < mask.cells.size(); ++i) {
    const int l = label[i];
    if (l >= 0 && !on_border[l] && size[l] < min_cells) mask.cells[i] = flipped;
  }
}

void majority_smooth(Mask& mask, int passes) {
  std::vector<uint8_t> next(mask.cells.size());
  for (int pass = 0; pass < passes; ++pass) {
    for (int r = 0; r < mask.rows; ++r)
      for (int c = 0; c < mask.cols; ++c) {
        int free = 0, seen = 0;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if (rr < 0 || cc < 0 || rr >= mask.rows || cc >= mask.cols) continue;
            ++seen;
            free += mask.at(rr, cc) ? 1 : 0;
          }
        next[static_cast<size_t>(r) * mask.cols + c] = 2 * free > seen ? 1 : 0;
      }
    mask.cells.swap(next);
  }
}

}  // namespace mapfw::osm
