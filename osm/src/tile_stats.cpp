#include "mapfw/osm/tile_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace mapfw::osm {
namespace {

std::string below(const char* what, double value, double limit) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "%s %.3f < %.2f", what, value, limit);
  return buffer;
}

}  // namespace

std::vector<int> component_sizes(const Grid& grid) {
  std::vector<int> size;
  for (int l : grid.components()) {
    if (l < 0) continue;
    if (l >= static_cast<int>(size.size())) size.resize(l + 1, 0);
    ++size[l];
  }
  return size;
}

int largest_component(const Grid& grid) {
  const std::vector<int> size = component_sizes(grid);
  if (size.empty()) return -1;
  return static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
}

TileStats measure_tile(const Grid& tile) {
  TileStats s;
  const int n = tile.size();
  if (n == 0) return s;
  s.free_ratio = static_cast<double>(tile.free_count()) / n;
  const std::vector<int> size = component_sizes(tile);
  s.components = static_cast<int>(std::count_if(size.begin(), size.end(), [](int v) { return v > 0; }));
  const int largest = size.empty() ? 0 : *std::max_element(size.begin(), size.end());
  s.lcc_share = tile.free_count() > 0 ? static_cast<double>(largest) / tile.free_count() : 0.0;

  // Coverage over an 8 x 8 arrangement of blocks (32 x 32 cells on a 256 tile).
  constexpr int kBlocks = 8;
  int covered = 0;
  for (int br = 0; br < kBlocks; ++br)
    for (int bc = 0; bc < kBlocks; ++bc) {
      const int r0 = br * tile.rows() / kBlocks, r1 = (br + 1) * tile.rows() / kBlocks;
      const int c0 = bc * tile.cols() / kBlocks, c1 = (bc + 1) * tile.cols() / kBlocks;
      int free = 0;
      for (int r = r0; r < r1; ++r)
        for (int c = c0; c < c1; ++c) free += tile.is_free(r, c) ? 1 : 0;
      const int cells = (r1 - r0) * (c1 - c0);
      if (cells > 0 && free > 0.02 * cells) ++covered;
    }
  s.coverage = static_cast<double>(covered) / (kBlocks * kBlocks);
  s.balance = std::max(0.0, 1.0 - std::abs(s.free_ratio - 0.45) / 0.25);
  s.junctions = count_junctions(tile);
  s.score = 4.0 * s.lcc_share + 3.0 * s.coverage + 2.0 * s.balance + 0.8 * std::log1p(s.junctions) -
            0.05 * std::max(0, s.components - 1);
  return s;
}

std::string reject_reason(const TileStats& s, const TileFilter& f) {
  if (s.free_ratio < f.min_free) return below("free_ratio", s.free_ratio, f.min_free);
  if (s.free_ratio > f.max_free) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "free_ratio %.3f > %.2f", s.free_ratio, f.max_free);
    return buffer;
  }
  if (s.lcc_share < f.min_lcc) return below("largest_component", s.lcc_share, f.min_lcc);
  if (s.coverage < f.min_coverage) return below("coverage", s.coverage, f.min_coverage);
  return {};
}

int count_junctions(const Grid& tile) {
  const int R = tile.rows(), C = tile.cols();
  std::vector<uint8_t> img(static_cast<size_t>(R) * C);
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) img[static_cast<size_t>(r) * C + c] = tile.is_free(r, c) ? 1 : 0;
  const auto px = [&](int r, int c) -> int {
    return (r >= 0 && c >= 0 && r < R && c < C) ? img[static_cast<size_t>(r) * C + c] : 0;
  };
  // Neighbours P2..P9 clockwise from north.
  static constexpr int kDr[8] = {-1, -1, 0, 1, 1, 1, 0, -1};
  static constexpr int kDc[8] = {0, 1, 1, 1, 0, -1, -1, -1};
  // Thinning touches only candidates: free cells next to a blocked cell, and the
  // neighbours of cells removed in the previous sub-step. The rest of the free
  // space cannot change, so a wide open tile costs about its area, not area x width.
  std::vector<size_t> candidates, next, to_clear;
  std::vector<uint8_t> queued(img.size(), 0);
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) {
      if (!px(r, c)) continue;
      bool edge = false;
      for (int k = 0; k < 8 && !edge; ++k) edge = px(r + kDr[k], c + kDc[k]) == 0;
      if (edge) {
        candidates.push_back(static_cast<size_t>(r) * C + c);
        queued[candidates.back()] = 1;
      }
    }
  int idle_steps = 0;
  for (int step = 0; idle_steps < 2; step ^= 1) {
    to_clear.clear();
    for (size_t v : candidates) {
      const int r = static_cast<int>(v / C), c = static_cast<int>(v % C);
      int p[8], b = 0, a = 0;
      for (int k = 0; k < 8; ++k) b += (p[k] = px(r + kDr[k], c + kDc[k]));
      for (int k = 0; k < 8; ++k) a += (p[k] == 0 && p[(k + 1) % 8] == 1) ? 1 : 0;
      if (b < 2 || b > 6 || a != 1) continue;
      // p[0]=N(P2), p[2]=E(P4), p[4]=S(P6), p[6]=W(P8)
      const bool ok = step == 0 ? (p[0] * p[2] * p[4] == 0 && p[2] * p[4] * p[6] == 0)
                                : (p[0] * p[2] * p[6] == 0 && p[0] * p[4] * p[6] == 0);
      if (ok) to_clear.push_back(v);
    }
    idle_steps = to_clear.empty() ? idle_steps + 1 : 0;
    for (size_t v : to_clear) img[v] = 0;
    next.clear();
    for (size_t v : candidates)
      if (img[v]) next.push_back(v);
      else queued[v] = 0;
    for (size_t v : to_clear) {
      const int r = static_cast<int>(v / C), c = static_cast<int>(v % C);
      for (int k = 0; k < 8; ++k) {
        const int rr = r + kDr[k], cc = c + kDc[k];
        if (!px(rr, cc)) continue;
        const size_t u = static_cast<size_t>(rr) * C + cc;
        if (!queued[u]) {
          queued[u] = 1;
          next.push_back(u);
        }
      }
    }
    candidates.swap(next);
  }
  // Branch cells, then their 8-connected groups.
  std::vector<uint8_t> branch(img.size(), 0);
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) {
      if (!px(r, c)) continue;
      int b = 0;
      for (int k = 0; k < 8; ++k) b += px(r + kDr[k], c + kDc[k]);
      if (b >= 3) branch[static_cast<size_t>(r) * C + c] = 1;
    }
  int groups = 0;
  std::vector<size_t> stack;
  for (size_t start = 0; start < branch.size(); ++start) {
    if (branch[start] != 1) continue;
    ++groups;
    branch[start] = 2;
    stack.assign(1, start);
    while (!stack.empty()) {
      const size_t v = stack.back();
      stack.pop_back();
      const int r = static_cast<int>(v / C), c = static_cast<int>(v % C);
      for (int k = 0; k < 8; ++k) {
        const int rr = r + kDr[k], cc = c + kDc[k];
        if (rr < 0 || cc < 0 || rr >= R || cc >= C) continue;
        const size_t u = static_cast<size_t>(rr) * C + cc;
        if (branch[u] == 1) {
          branch[u] = 2;
          stack.push_back(u);
        }
      }
    }
  }
  return groups;
}

}  // namespace mapfw::osm
