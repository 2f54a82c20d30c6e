"""The expert: the same plans as `mapfw solve` for a fixed iteration budget, valid in the simulator."""
import threading
import time

import numpy as np
import pytest

import mapfw
from conftest import RANDOM_MAPS


def read_lacam_plan(path):
    """lacam3's plan file: after `solution=`, one line per step `t:(x,y),(x,y),...` (x = column)."""
    configs = []
    with open(path) as f:
        lines = f.read().split("solution=", 1)[1].split()
    for line in lines:
        cells = line.split(":", 1)[1].strip("(),").split("),(")
        configs.append([(int(y), int(x)) for x, y in (c.split(",") for c in cells)])
    return np.array(configs).transpose(1, 0, 2)  # (agents, T+1, 2)


def replays_to_goals(m, starts, goals, paths):
    """Steps the plan's moves through the simulator: every move executes and every agent ends on its goal."""
    env = mapfw.Env(m, starts, goals, horizon=paths.shape[1] - 1 if paths.shape[1] > 1 else 1)
    moves = {(-1, 0): 1, (1, 0): 2, (0, -1): 3, (0, 1): 4, (0, 0): 0}
    for t in range(paths.shape[1] - 1):
        actions = [moves[tuple(d)] for d in (paths[:, t + 1] - paths[:, t]).tolist()]
        positions, on_goal, done, metrics = env.step(actions)
        assert positions.tolist() == paths[:, t + 1].tolist()
    return bool(env.on_goal.all())


@pytest.mark.parametrize("agents,seed,iterations", [(16, 0, 0), (32, 3, 400), (48, 1, 2000)])
def test_lacam_plan_equals_the_cli(cli, tmp_path, agents, seed, iterations):
    name = "validation-random-seed-012"
    m = mapfw.load_map(RANDOM_MAPS, name)
    starts, goals = mapfw.instance(m, agents, seed)
    # A fixed amount of search (or the first solution), so the plan does not depend on the machine's speed.
    budget = ["--max-iterations", iterations] if iterations else ["--first-only"]
    plan = tmp_path / "plan.txt"
    expected = cli.json("solve", "--map", RANDOM_MAPS, "--map-name", name, "--agents", agents, "--seed", seed,
                        "--solver", "lacam", "--time-limit-ms", 600000, *budget, "--out", plan, "--json")
    r = mapfw.solve(m, starts, goals, solver="lacam", time_limit_ms=600000, seed=seed, first_only=not iterations,
                    max_iterations=iterations)
    assert r["solved"] and r["status"] == "solved"
    for key in ("soc", "makespan", "sum_of_loss", "soc_lb", "makespan_lb", "iterations"):
        assert r[key] == expected[key], key
    paths = r["paths"]
    assert paths.dtype == np.int32 and paths.shape[0] == agents and paths.shape[2] == 2
    assert np.array_equal(paths, read_lacam_plan(plan))
    assert np.array_equal(paths[:, 0], starts) and np.array_equal(paths[:, -1], goals)
    assert replays_to_goals(m, starts, goals, paths)


def test_pibt_equals_the_cli(cli, tmp_path):
    name = "validation-random-seed-030"
    m = mapfw.load_map(RANDOM_MAPS, name)
    starts, goals = mapfw.instance(m, 24, 2)
    plan = tmp_path / "plan.txt"
    expected = cli.json("solve", "--map", RANDOM_MAPS, "--map-name", name, "--agents", 24, "--seed", 2, "--solver", "pibt",
                        "--time-limit-ms", 600000, "--out", plan, "--json")
    r = mapfw.solve(m, starts, goals, solver="pibt", time_limit_ms=600000, seed=2)
    assert r["solved"] == expected["solved"] and r["soc"] == expected["soc"]
    if r["solved"]:
        assert np.array_equal(r["paths"], read_lacam_plan(plan))


def test_unsolvable_and_refused():
    m = mapfw.Map.from_ascii("###\n#.#\n#.#\n###", "dead-end")
    # Two agents that must pass each other in a corridor: LaCAM* proves there is no plan.
    r = mapfw.solve(m, [(1, 1), (2, 1)], [(2, 1), (1, 1)], time_limit_ms=5000)
    assert r["status"] == "no solution" and not r["solved"] and r["paths"].shape == (2, 0, 2)
    with pytest.raises(ValueError, match="--solver"):
        mapfw.solve(m, [(1, 1)], [(2, 1)], solver="cbs")
    with pytest.raises(ValueError, match="--objective"):
        mapfw.solve(m, [(1, 1)], [(2, 1)], objective="makespan")
    with pytest.raises(mapfw.InputError, match="shared with another agent"):
        mapfw.solve(m, [(1, 1), (1, 1)], [(2, 1), (1, 1)])


def test_the_gil_is_released_while_solving():
    m = mapfw.load_map(RANDOM_MAPS, "validation-random-seed-040")
    starts, goals = mapfw.instance(m, 96, 0)
    result = {}

    def solve():
        result["begin"] = time.monotonic()
        result.update(mapfw.solve(m, starts, goals, time_limit_ms=1000))
        result["end"] = time.monotonic()

    worker = threading.Thread(target=solve)
    seen = []  # when the main thread ran Python, sampled every 1000 iterations
    spins = 0
    worker.start()
    while worker.is_alive():
        spins += 1
        if spins % 1000 == 0:
            seen.append(time.monotonic())
    worker.join()
    # A crowded instance whose plan is not proved optimal, so the search used its whole budget.
    assert result["solved"] and not result["optimal"]
    # Python ran in the main thread in the middle of the solve, which a held GIL would forbid.
    inside = [t for t in seen if result["begin"] + 0.1 < t < result["end"] - 0.1]
    assert len(inside) >= 10
