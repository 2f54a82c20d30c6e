// Our seeded instances against POGEMA's procedure written again in Python with
// numpy (run at test time by /usr/bin/python3), on the shared benchmark maps:
// random and mazes (free placement), warehouse (start/target pools), puzzles
// (too many agents included) and 64x64 tiles of a MovingAI city map. The Python
// side reads the map files itself and follows reference/pogema.md §1.3 and §1.7
// (POGEMA's generate_positions_and_targets_fast, placing and
// generate_from_possible_positions), so a difference in map reading, cell
// order, shuffle or walk shows up as a differing line.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "numpy_oracle.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_io.hpp"
#include "mapfw/eval/suite_maps.hpp"

namespace mapfw {
namespace {

const char* kPogemaScript = R"PY(
# POGEMA's instance procedure written again from its description (reference/pogema.md 1.3, 1.7):
# reads the maps itself, prints one line per (map, agents, seed) case.
import sys, yaml, numpy as np
from collections import deque

shared = sys.argv[1]

def ascii_map(text):
    rows = text.split()
    free = [[ch != '#' for ch in row] for row in rows]
    pools = any(ch in '@$!' for row in rows for ch in row)
    starts = [(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch in '.@']
    targets = [(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch in '.$']
    return free, (starts, targets) if pools else None

def movingai(path):
    lines = open(path).read().split('\n')
    body = lines[lines.index('map') + 1:]
    return [[ch in '.GS' for ch in row] for row in body if row]

def components(free):
    h, w = len(free), len(free[0])
    label, sizes = {}, []
    for r in range(h):
        for c in range(w):
            if not free[r][c] or (r, c) in label:
                continue
            k = len(sizes)
            label[(r, c)] = k
            todo, n = deque([(r, c)]), 1
            while todo:
                y, x = todo.popleft()
                for ny, nx in ((y - 1, x), (y + 1, x), (y, x - 1), (y, x + 1)):
                    if 0 <= ny < h and 0 <= nx < w and free[ny][nx] and (ny, nx) not in label:
                        label[(ny, nx)] = k
                        n += 1
                        todo.append((ny, nx))
            sizes.append(n)
    return label, sizes

def place(free, n, seed):
    label, room = components(free)
    order = [(r, c) for r in range(len(free)) for c in range(len(free[0])) if free[r][c]]
    np.random.default_rng(seed).shuffle(order)
    waiting, starts, goals, done = {}, [], [None] * n, 0
    for cell in order:
        if done == n:
            break
        k = label[cell]
        if k in waiting:
            goals[waiting.pop(k)] = cell
            done += 1
        elif len(starts) < n and room[k] >= 2:
            room[k] -= 2
            waiting[k] = len(starts)
            starts.append(cell)
    return (starts, goals) if done == n else None

def from_pools(pools, n, seed):
    s, t = list(pools[0]), list(pools[1])
    if len(s) < n or len(t) < n:
        return None
    g = np.random.default_rng(seed)
    g.shuffle(s)
    g.shuffle(t)
    return s[:n], t[:n]

def show(name, n, seed, result):
    if result is None:
        print(name, n, seed, 'cannot')
    else:
        fmt = lambda cells: ' '.join(f'{r},{c}' for r, c in cells)
        print(name, n, seed, '|', fmt(result[0]), '|', fmt(result[1]))

def run(name, free, pools, agents, seeds):
    for n in agents:
        for seed in seeds:
            show(name, n, seed, from_pools(pools, n, seed) if pools else place(free, n, seed))

families = {
    'random': ([8, 16, 32, 64, 96], [0, 1]),
    'mazes': ([8, 24, 48, 72, 150], [0]),
    'puzzles': ([2, 3, 4, 13], range(10)),
    'warehouse': ([32, 96, 192, 193], range(128)),
    'narrow': ([1, 8, 64], [0, 5]),
}
for family, (agents, seeds) in families.items():
    for name, text in yaml.safe_load(open(f'{shared}/data/maps/{family}/maps.yaml')).items():
        free, pools = ascii_map(text)
        run(name, free, pools, agents, seeds)
berlin = movingai(f'{shared}/data/maps/movingai_street/Berlin_1_256.map')
for k in range(16):
    r0, c0 = 64 * (k // 4), 64 * (k % 4)
    tile = [row[c0:c0 + 64] for row in berlin[r0:r0 + 64]]
    run(f'Berlin_1_256_{k:02d}', tile, None, [64, 256], [0])
run('Berlin_1_256', berlin, None, [2000], [3])
)PY";

std::string cells_text(const Grid& g, const std::vector<CellId>& cells) {
  std::string s;
  for (size_t i = 0; i < cells.size(); ++i) {
    const Cell c = g.cell(cells[i]);
    s += (i ? " " : "") + std::to_string(c.row) + "," + std::to_string(c.col);
  }
  return s;
}

void add_cases(std::vector<std::string>& out, const MapSpec& map, const std::vector<int>& agents,
               const std::vector<uint64_t>& seeds) {
  for (int n : agents)
    for (uint64_t seed : seeds) {
      const std::string head = map.name + " " + std::to_string(n) + " " + std::to_string(seed);
      try {
        const Instance inst = make_instance(map, n, seed);
        out.push_back(head + " | " + cells_text(map.grid, inst.starts) + " | " + cells_text(map.grid, inst.goals));
      } catch (const std::invalid_argument& e) {
        // What POGEMA cannot place is an error that names map, agents and seed.
        const std::string what = e.what();
        EXPECT_NE(what.find("'" + map.name + "'"), std::string::npos) << what;
        EXPECT_NE(what.find(std::to_string(n) + " agents"), std::string::npos) << what;
        EXPECT_NE(what.find("seed " + std::to_string(seed)), std::string::npos) << what;
        out.push_back(head + " cannot");
      }
    }
}

std::vector<uint64_t> seeds_below(uint64_t n) {
  std::vector<uint64_t> s;
  for (uint64_t i = 0; i < n; ++i) s.push_back(i);
  return s;
}

TEST(PogemaInstances, SameStartsAndGoalsAsPogemasProcedure) {
  const std::string shared = MAPFW_SHARED_DIR;
  const std::string maps = shared + "/data/maps/";
  ASSERT_TRUE(std::filesystem::exists(maps + "warehouse/maps.yaml")) << "shared data missing at " << shared;
  const auto expected = test::numpy_lines(kPogemaScript, shared);
  std::vector<std::string> ours;
  struct Family {
    const char* name;
    std::vector<int> agents;
    std::vector<uint64_t> seeds;
  };
  const Family families[] = {{"random", {8, 16, 32, 64, 96}, {0, 1}},
                             {"mazes", {8, 24, 48, 72, 150}, {0}},
                             {"puzzles", {2, 3, 4, 13}, seeds_below(10)},
                             {"warehouse", {32, 96, 192, 193}, seeds_below(128)},
                             {"narrow", {1, 8, 64}, {0, 5}}};
  for (const auto& f : families)
    for (const MapSpec& m : read_maps_yaml(maps + f.name + "/maps.yaml")) add_cases(ours, m, f.agents, f.seeds);
  MapSpec berlin;
  berlin.name = "Berlin_1_256";
  berlin.grid = read_movingai_map(maps + "movingai_street/Berlin_1_256.map");
  for (const MapSpec& tile : eval::crop_tiles(berlin, 64, 64)) add_cases(ours, tile, {64, 256}, {0});
  add_cases(ours, berlin, {2000}, {3});
  test::expect_same_lines(expected, ours);
  // The comparison covered pools, free placement and failures alike.
  int pools = 0, cannot = 0;
  for (const auto& line : ours) {
    pools += line.rfind("wfi_warehouse", 0) == 0;
    cannot += line.find(" cannot") != std::string::npos;
  }
  EXPECT_EQ(pools, 4 * 128);
  EXPECT_GT(cannot, 128);
}

}  // namespace
}  // namespace mapfw
