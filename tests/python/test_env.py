"""The simulator: POGEMA's soft collisions, the same positions and metrics as `mapfw replay`."""
import os

import numpy as np
import pytest

import mapfw
from conftest import MOVINGAI, write_actions

MAP = os.path.join(MOVINGAI, "random-32-32-10.map")
SCEN = os.path.join(MOVINGAI, "random-32-32-10-random-1.scen")


def test_random_actions_replay_as_the_cli(cli, tmp_path):
    m = mapfw.load_map(MAP)
    agents = 40
    starts, goals = mapfw.instance_from_scen(m, SCEN, agents)
    rng = np.random.default_rng(3)
    steps = rng.integers(0, 5, size=(60, agents))
    env = mapfw.Env(m, starts, goals, horizon=len(steps))
    executed_moves = 0
    for actions in steps:
        positions, on_goal, done, metrics = env.step(actions)
        executed_moves += int((env.executed != 0).sum())
        if done:
            break
    actions_file = tmp_path / "actions.txt"
    write_actions(actions_file, steps)
    expected = cli.json("replay", "--map", MAP, "--scen", SCEN, "--agents", agents, "--actions", actions_file, "--json")
    assert positions.tolist() == expected["final_positions"]
    for key in ("csr", "isr", "soc", "makespan", "steps"):
        assert metrics[key] == expected[key], key
    assert executed_moves > 0  # the episode moved agents, it did not only wait


def corridor():
    return mapfw.Map.from_ascii("#####\n#...#\n#####", "corridor")


def test_swaps_are_cancelled_and_following_is_allowed():
    m = corridor()
    env = mapfw.Env(m, [(1, 1), (1, 2)], [(1, 2), (1, 1)], horizon=8)
    positions, on_goal, done, _ = env.step([4, 3])  # a swap: both wait
    assert positions.tolist() == [[1, 1], [1, 2]] and env.executed.tolist() == [0, 0]
    assert on_goal.dtype == np.bool_ and not on_goal.any() and not done
    env = mapfw.Env(m, [(1, 1), (1, 2)], [(1, 2), (1, 3)], horizon=8)
    positions, on_goal, done, metrics = env.step([4, 4])  # the second moves on, the first follows
    assert positions.tolist() == [[1, 2], [1, 3]] and on_goal.tolist() == [True, True] and done
    assert metrics == {"csr": 1.0, "isr": 1.0, "soc": 2, "makespan": 1, "steps": 1}


def test_a_contested_cell_goes_to_the_lowest_index():
    m = mapfw.Map.from_ascii("#####\n#...#\n#####", "c")
    env = mapfw.Env(m, [(1, 1), (1, 3)], [(1, 3), (1, 1)], horizon=4)
    positions, *_ = env.step([4, 3])
    assert positions.tolist() == [[1, 2], [1, 3]]


def test_properties_and_horizon():
    m = corridor()
    env = mapfw.Env(m, np.array([[1, 1]]), np.array([[1, 3]]), horizon=1)
    assert env.num_agents == 1 and env.t == 0 and env.horizon == 1 and not env.done
    assert env.positions.dtype == np.int32 and env.goals.tolist() == [[1, 3]]
    _, _, done, metrics = env.step(np.array([4], dtype=np.uint8))
    assert done and env.t == 1 and metrics["csr"] == 0.0 and metrics["soc"] == 1
    with pytest.raises(RuntimeError, match="over"):
        env.step([4])


def test_refusals():
    m = corridor()
    with pytest.raises(ValueError, match="one action per agent"):
        mapfw.Env(m, [(1, 1)], [(1, 3)]).step([1, 2])
    with pytest.raises(ValueError, match="not an action"):
        mapfw.Env(m, [(1, 1)], [(1, 3)]).step([7])
    with pytest.raises(ValueError, match="integers"):
        mapfw.Env(m, [(1, 1)], [(1, 3)]).step(np.array([1.5]))
    with pytest.raises(ValueError, match=r"shape \(agents, 2\)"):
        mapfw.Env(m, [1, 1], [(1, 3)])
    with pytest.raises(ValueError, match="off the"):
        mapfw.Env(m, [(9, 9)], [(1, 3)])
    with pytest.raises(mapfw.InputError, match="start is not a free cell"):
        mapfw.Env(m, [(0, 0)], [(1, 3)])
    with pytest.raises(ValueError, match="starts but"):
        mapfw.Env(m, [(1, 1), (1, 2)], [(1, 3)])
    with pytest.raises(ValueError, match="on_target"):
        mapfw.Env(m, [(1, 1)], [(1, 3)], on_target="vanish")
