#include "mapfw/core/generators.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "mapfw/core/limits.hpp"
#include "mapfw/core/rng.hpp"

namespace mapfw {

namespace {

std::string seeded_name(const std::string& family, uint64_t seed) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s-seed-%03llu", family.c_str(), static_cast<unsigned long long>(seed));
  return buf;
}

MapSpec from_mask(std::string name, int rows, int cols, std::vector<uint8_t> free) {
  MapSpec m;
  m.name = std::move(name);
  m.grid = Grid(rows, cols, std::move(free));
  return m;
}

// Parameters come from suite files: refused (std::invalid_argument, naming them) unless the
// map they describe is one that can be built.
void check_sides(const char* what, int min_side, int max_side) {
  if (min_side < 1 || max_side < min_side || max_side > kMaxGeneratedSide)
    throw std::invalid_argument(std::string(what) + ": need 1 <= min_side <= max_side <= " +
                                std::to_string(kMaxGeneratedSide) + ", got min_side " + std::to_string(min_side) +
                                ", max_side " + std::to_string(max_side));
}

}  // namespace

MapSpec generate_random_map(const RandomMapParams& p, uint64_t seed) {
  check_sides("random", p.min_side, p.max_side);
  // Negated so that NaN fails too.
  if (!(p.min_density >= 0 && p.min_density <= p.max_density && p.max_density <= 1))
    throw std::invalid_argument("random: need 0 <= min_density <= max_density <= 1, got " +
                                std::to_string(p.min_density) + " and " + std::to_string(p.max_density));
  Rng rng(seed);
  const int rows = static_cast<int>(rng.range(p.min_side, p.max_side));
  const int cols = static_cast<int>(rng.range(p.min_side, p.max_side));
  const double density = p.min_density + (p.max_density - p.min_density) * rng.uniform();
  const int cells = rows * cols;
  const int obstacles = static_cast<int>(std::floor(cells * density));
  std::vector<int> order(cells);
  for (int i = 0; i < cells; ++i) order[i] = i;
  rng.shuffle(order);
  std::vector<uint8_t> free(cells, 1);
  for (int i = 0; i < obstacles; ++i) free[order[i]] = 0;
  return from_mask(seeded_name("random", seed), rows, cols, std::move(free));
}

MapSpec generate_maze(const MazeParams& p, uint64_t seed) {
  // PRIMAL2-style growth on a grid of odd size with a solid border: wall seeds
  // start on even cells and extend in 2-cell steps, preferring to go straight.
  check_sides("mazes", p.min_side, p.max_side);
  Rng rng(seed);
  const int want_rows = static_cast<int>(rng.range(p.min_side, p.max_side));
  const int want_cols = static_cast<int>(rng.range(p.min_side, p.max_side));
  const double density = rng.uniform();
  const int components = static_cast<int>(rng.range(1, 8));
  const double go_straight = 0.75 + 0.10 * rng.uniform();
  const int H = 2 * (want_rows / 2) + 3, W = 2 * (want_cols / 2) + 3;
  std::vector<uint8_t> wall(static_cast<size_t>(H) * W, 0);
  auto at = [&](int r, int c) -> uint8_t& { return wall[static_cast<size_t>(r) * W + c]; };
  for (int r = 0; r < H; ++r) at(r, 0) = at(r, W - 1) = 1;
  for (int c = 0; c < W; ++c) at(0, c) = at(H - 1, c) = 1;
  const int seeds = static_cast<int>(H * W * density / components);
  constexpr std::array<int, 4> dr = {-1, 1, 0, 0}, dc = {0, 0, -1, 1};
  for (int s = 0; s < seeds; ++s) {
    int r = 2 * static_cast<int>(rng.range(0, H / 2)), c = 2 * static_cast<int>(rng.range(0, W / 2));
    if (r >= H || c >= W) continue;
    at(r, c) = 1;
    int last = -1;
    for (int k = 0; k < components; ++k) {
      std::array<double, 4> w{};
      double total = 0;
      for (int d = 0; d < 4; ++d) total += w[d] = last < 0 ? 1.0 : (d == last ? go_straight : 1.0 - go_straight);
      double x = rng.uniform() * total;
      int d = 0;
      while (d < 3 && x >= w[d]) x -= w[d++];
      const int nr = r + 2 * dr[d], nc = c + 2 * dc[d];
      if (nr < 0 || nc < 0 || nr >= H || nc >= W || at(nr, nc)) continue;
      at(r + dr[d], c + dc[d]) = 1;
      at(nr, nc) = 1;
      r = nr;
      c = nc;
      last = d;
    }
  }
  const int rows = H - 2, cols = W - 2;
  std::vector<uint8_t> free(static_cast<size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) free[static_cast<size_t>(r) * cols + c] = !at(r + 1, c + 1);
  return from_mask(seeded_name("mazes", seed), rows, cols, std::move(free));
}

// Period-4 rows: a corridor row, then endpoint / shelf / endpoint rows. Shelf
// blocks are separated by one corridor column; each flank repeats
// "corridor, station, station" and ends with a corridor column.
std::pair<int64_t, int64_t> warehouse_shape(const WarehouseParams& p) {
  return {4 * int64_t{p.shelf_rows} + 1,
          2 * int64_t{p.flank} + int64_t{p.blocks_per_row} * p.block_length + (int64_t{p.blocks_per_row} - 1)};
}

MapSpec generate_warehouse(const WarehouseParams& p, uint64_t /*seed: the layout is fixed by its parameters*/) {
  if (p.shelf_rows < 1 || p.blocks_per_row < 1 || p.block_length < 1 || p.flank < 1 || p.flank % 3 != 1)
    throw std::invalid_argument("warehouse: shelf_rows, blocks_per_row, block_length >= 1 and flank = 3k+1 required");
  const auto [want_rows, want_cols] = warehouse_shape(p);
  if (want_rows > kMaxGeneratedSide || want_cols > kMaxGeneratedSide)
    throw std::invalid_argument("warehouse: the layout would be " + std::to_string(want_rows) + " x " +
                                std::to_string(want_cols) + ", sides are at most " + std::to_string(kMaxGeneratedSide));
  const int rows = 4 * p.shelf_rows + 1;
  const int middle = p.blocks_per_row * p.block_length + (p.blocks_per_row - 1);
  const int cols = 2 * p.flank + middle;
  enum Kind : uint8_t { Corridor, Station, Endpoint, Shelf };
  std::vector<uint8_t> kind(static_cast<size_t>(rows) * cols, Corridor);
  for (int r = 0; r < rows; ++r) {
    const int phase = r % 4;
    if (phase == 0) continue;
    for (int c = 0; c < cols; ++c) {
      Kind k = Corridor;
      if (c < p.flank || c >= cols - p.flank) {
        const int fc = c < p.flank ? c : cols - 1 - c;
        k = fc % 3 == 0 ? Corridor : Station;
      } else {
        const int mc = c - p.flank;
        const bool in_block = mc % (p.block_length + 1) != p.block_length;
        if (in_block) k = phase == 2 ? Shelf : Endpoint;
      }
      kind[static_cast<size_t>(r) * cols + c] = k;
    }
  }
  MapSpec m;
  m.name = "warehouse";
  std::vector<uint8_t> free(kind.size());
  for (size_t v = 0; v < kind.size(); ++v) {
    free[v] = kind[v] != Shelf;
    if (kind[v] == Station) m.start_pool.push_back(static_cast<CellId>(v));
    if (kind[v] == Endpoint) m.target_pool.push_back(static_cast<CellId>(v));
  }
  m.has_pools = true;
  m.grid = Grid(rows, cols, std::move(free));
  return m;
}

MapSpec generate_puzzle(uint64_t seed) {
  // A 5x5 cooperation test: one connected free region of 12-18 cells that has a
  // cut cell (a corridor or a dead end through which agents must take turns).
  Rng rng(seed);
  constexpr int N = 5;
  for (int attempt = 0;; ++attempt) {
    std::vector<uint8_t> free(N * N, 1);
    const int blocked = static_cast<int>(rng.range(7, 13));
    std::vector<int> order(N * N);
    for (int i = 0; i < N * N; ++i) order[i] = i;
    rng.shuffle(order);
    for (int i = 0; i < blocked; ++i) free[order[i]] = 0;
    Grid g(N, N, free);
    const auto& comp = g.components();
    int first = -1;
    bool connected = true;
    for (CellId v = 0; v < g.size(); ++v)
      if (g.is_free(v)) {
        if (first < 0) first = comp[v];
        connected &= comp[v] == first;
      }
    if (!connected) continue;
    bool has_cut = false;
    for (CellId v = 0; v < g.size() && !has_cut; ++v) {
      if (!g.is_free(v)) continue;
      std::vector<uint8_t> without = free;
      without[v] = 0;
      Grid h(N, N, without);
      int label = -1;
      for (CellId u = 0; u < h.size(); ++u)
        if (h.is_free(u)) {
          if (label < 0) label = h.component(u);
          if (h.component(u) != label) has_cut = true;
        }
    }
    if (!has_cut && attempt < 1000) continue;
    char name[32];
    std::snprintf(name, sizeof name, "puzzle-seed-%03llu", static_cast<unsigned long long>(seed));
    return from_mask(name, N, N, std::move(free));
  }
}

MapSpec generate_empty(int rows, int cols) {
  if (rows < 1 || cols < 1 || rows > kMaxGeneratedSide || cols > kMaxGeneratedSide)
    throw std::invalid_argument("empty: rows and cols must be in [1, " + std::to_string(kMaxGeneratedSide) + "], got " +
                                std::to_string(rows) + " x " + std::to_string(cols));
  return from_mask("empty-" + std::to_string(rows) + "-" + std::to_string(cols), rows, cols,
                   std::vector<uint8_t>(static_cast<size_t>(rows) * cols, 1));
}

const std::vector<std::string>& generator_families() {
  static const std::vector<std::string> families = {"random", "mazes", "warehouse", "puzzles", "empty"};
  return families;
}

std::vector<MapSpec> generate_family(const std::string& family, int count, uint64_t seed) {
  if (count < 1) throw std::invalid_argument("generate_family: count must be >= 1");
  std::vector<MapSpec> maps;
  if (family == "warehouse") {  // one fixed layout; instances vary by seed instead
    maps.push_back(generate_warehouse({}, seed));
    return maps;
  }
  for (int i = 0; i < count; ++i) {
    const uint64_t s = seed + static_cast<uint64_t>(i);
    if (family == "random") maps.push_back(generate_random_map({}, s));
    else if (family == "mazes") maps.push_back(generate_maze({}, s));
    else if (family == "puzzles") maps.push_back(generate_puzzle(s));
    else if (family == "empty") maps.push_back(generate_empty(16, 16));
    else throw std::invalid_argument("unknown map family '" + family + "' (known: random, mazes, warehouse, puzzles, empty)");
  }
  return maps;
}

}  // namespace mapfw
