"""Maps and instances: the same maps, instances and refusals as the CLI."""
import os

import numpy as np
import pytest

import mapfw
from conftest import MOVINGAI, RANDOM_MAPS


def test_maps_yaml_loads_every_map_with_its_grid():
    maps = mapfw.load_maps(RANDOM_MAPS)
    assert len(maps) == 128
    m = maps[3]
    assert m.name == "validation-random-seed-003"
    assert m.obstacles.dtype == np.bool_ and m.obstacles.shape == (m.rows, m.cols) == m.shape
    assert m.free_count == int((~m.obstacles).sum())
    # The ASCII form round-trips through POGEMA's parser.
    again = mapfw.Map.from_ascii(m.ascii, m.name)
    assert again.hash == m.hash and np.array_equal(again.obstacles, m.obstacles)
    assert mapfw.Map.from_obstacles(m.obstacles, m.name).hash == m.hash


@pytest.mark.parametrize("name,agents,seed", [("validation-random-seed-000", 8, 0), ("validation-random-seed-017", 32, 5),
                                              ("validation-random-seed-101", 64, 123)])
def test_instance_equals_the_cli(cli, name, agents, seed):
    m = mapfw.load_map(RANDOM_MAPS, name)
    starts, goals = mapfw.instance(m, agents, seed)
    assert starts.dtype == np.int32 and starts.shape == (agents, 2) and goals.shape == (agents, 2)
    expected = cli.json("instance", "--maps", RANDOM_MAPS, "--map-name", name, "--agents", agents, "--seed", seed, "--json")
    assert starts.tolist() == expected["starts"]
    assert goals.tolist() == expected["goals"]


def test_instances_are_nested_by_seed():
    m = mapfw.load_map(RANDOM_MAPS, "validation-random-seed-005")
    s8, g8 = mapfw.instance(m, 8, 7)
    s16, g16 = mapfw.instance(m, 16, 7)
    assert np.array_equal(s16[:8], s8) and np.array_equal(g16[:8], g8)


def test_generated_family_equals_gen_maps(cli, tmp_path):
    cli.run("gen-maps", "--family", "mazes", "--count", 3, "--seed", 4, "--out", tmp_path)
    expected = mapfw.load_maps(str(tmp_path / "maps.yaml"))
    generated = mapfw.generate("mazes", 3, 4)
    assert [m.name for m in generated] == [m.name for m in expected]
    assert [m.ascii for m in generated] == [m.ascii for m in expected]
    assert "warehouse" in mapfw.generator_families()


def test_movingai_map_and_scen(cli, tmp_path):
    path = os.path.join(MOVINGAI, "random-32-32-10.map")
    m = mapfw.load_map(path)
    assert m.name == "random-32-32-10" and m.shape == (32, 32)
    starts, goals = mapfw.instance_from_scen(m, os.path.join(MOVINGAI, "random-32-32-10-random-1.scen"), 20)
    assert starts.shape == (20, 2)
    m.save(str(tmp_path / "copy.map"))
    assert mapfw.load_map(str(tmp_path / "copy.map")).hash == m.hash


def bfs(obstacles, goal):
    """Plain breadth-first search over free 4-neighbours (the reference for distances)."""
    rows, cols = obstacles.shape
    dist = np.full(obstacles.shape, -1, dtype=np.int32)
    dist[goal] = 0
    frontier = [goal]
    while frontier:
        nxt = []
        for r, c in frontier:
            for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                q = (r + dr, c + dc)
                if 0 <= q[0] < rows and 0 <= q[1] < cols and not obstacles[q] and dist[q] < 0:
                    dist[q] = dist[r, c] + 1
                    nxt.append(q)
        frontier = nxt
    return dist


def test_distances_are_exact_bfs():
    m = mapfw.load_map(RANDOM_MAPS, "validation-random-seed-009")
    goal = tuple(int(v) for v in np.argwhere(~m.obstacles)[17])
    d = m.distances(goal)
    assert d.dtype == np.int32 and d.shape == m.shape
    assert np.array_equal(d, bfs(m.obstacles, goal))


def test_a_bad_map_file_raises_the_cli_message(cli, tmp_path):
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 2\nwidth 3\nmap\n..\n...\n")
    with pytest.raises(mapfw.InputError) as err:
        mapfw.load_maps(str(bad))
    assert str(err.value) == cli.error("instance", "--map", bad, "--agents", 1, "--seed", 0)
    assert err.value.source == str(bad) and err.value.line > 0
    assert isinstance(err.value, ValueError)


def test_refusals_carry_the_cli_messages(cli, tmp_path):
    with pytest.raises(ValueError) as err:
        mapfw.load_map(RANDOM_MAPS, "no-such-map")
    assert str(err.value) == cli.error("instance", "--maps", RANDOM_MAPS, "--map-name", "no-such-map", "--agents", 1,
                                       "--seed", 0)
    puzzle = mapfw.generate("puzzles", 1, 0)[0]
    mapfw.save_maps_yaml([puzzle], str(tmp_path / "p.yaml"))
    with pytest.raises(ValueError) as err:
        mapfw.instance(puzzle, 100, 0)
    assert str(err.value) == cli.error("instance", "--maps", tmp_path / "p.yaml", "--agents", 100, "--seed", 0)
    with pytest.raises(ValueError, match="unknown"):
        mapfw.generate("no-such-family")
    with pytest.raises(ValueError, match="obstacles"):
        mapfw.Map.from_obstacles(np.zeros((3, 3, 3)))
    with pytest.raises(ValueError, match="goal"):
        puzzle.distances((99, 99))
