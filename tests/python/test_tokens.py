"""Tokens: byte-identical to `mapfw tokens`, for every agent of a step in one call."""
import json

import numpy as np
import pytest

import mapfw
from conftest import RANDOM_MAPS, write_actions

NAME = "validation-random-seed-021"


def cli_tokens(cli, *args):
    out = cli.json("tokens", "--map", RANDOM_MAPS, "--map-name", NAME, *args, "--json")
    return np.array(out["tokens"], dtype=np.int8), out["agents"]


def test_observations_of_a_replayed_step_equal_the_cli(cli, tmp_path):
    m = mapfw.load_map(RANDOM_MAPS, NAME)
    agents, seed, step = 24, 4, 6
    starts, goals = mapfw.instance(m, agents, seed)
    steps = np.random.default_rng(1).integers(0, 5, size=(step, agents))
    env = mapfw.Env(m, starts, goals, horizon=64)
    for actions in steps:
        env.step(actions)
    obs = env.observations()
    assert obs.dtype == np.int8 and obs.shape == (agents, 256) and obs.flags.c_contiguous
    assert np.array_equal(env.observations(threads=2), obs)
    write_actions(tmp_path / "a.txt", steps)
    for agent in (0, 5, 23):
        expected, slots = cli_tokens(cli, "--agents", agents, "--seed", seed, "--actions", tmp_path / "a.txt", "--step",
                                     step, "--agent", agent)
        assert obs[agent].tobytes() == expected.tobytes(), agent
    # The same observations from a tokenizer driven by hand with the executed moves.
    observer = mapfw.Observer(m, starts, goals)
    replay = mapfw.Env(m, starts, goals, horizon=64)
    for actions in steps:
        positions, *_ = replay.step(actions)
        observer.step(positions, replay.executed)
    tokens, slots = observer.observations(slots=True)
    assert observer.t == step and np.array_equal(tokens, obs)
    assert slots.dtype == np.int32 and slots.shape == (agents, 13) and slots[5, 0] == 5
    _, cli_slots = cli_tokens(cli, "--agents", agents, "--seed", seed, "--actions", tmp_path / "a.txt", "--step", step,
                              "--agent", 23)
    assert slots[23].tolist() == cli_slots + [-1] * (13 - len(cli_slots))


def test_plan_rows_equal_the_cli_tokens_of_the_plan(cli, tmp_path):
    m = mapfw.load_map(RANDOM_MAPS, NAME)
    agents = 8
    starts, goals = mapfw.instance(m, agents, 0)
    r = mapfw.solve(m, starts, goals, first_only=True)
    paths = r["paths"]
    rows = mapfw.plan_rows(m, starts, goals, paths)
    steps = paths.shape[1] - 1
    assert rows["obs"].shape == (steps * agents, 256) and rows["obs"].dtype == np.int8
    assert rows["next_obs"].shape == rows["obs"].shape
    assert rows["action"].dtype == np.uint8 and rows["agent"].dtype == np.uint16 and rows["step"].dtype == np.uint16
    (tmp_path / "plan.json").write_text(json.dumps(paths.tolist()))
    for t in (0, steps // 2):
        for agent in (0, agents - 1):
            row = t * agents + agent
            assert rows["agent"][row] == agent and rows["step"][row] == t
            expected, _ = cli_tokens(cli, "--agents", agents, "--seed", 0, "--plan", tmp_path / "plan.json", "--step", t,
                                     "--agent", agent)
            nxt, _ = cli_tokens(cli, "--agents", agents, "--seed", 0, "--plan", tmp_path / "plan.json", "--step", t + 1,
                                "--agent", agent)
            assert rows["obs"][row].tobytes() == expected.tobytes()
            assert rows["next_obs"][row].tobytes() == nxt.tobytes()
    # The observer's own newest history token of o_{t+1} is its action a_t (45 + action).
    assert np.array_equal(rows["next_obs"][:, 129], (45 + rows["action"]).astype(np.int8))


def test_one_shot_observations_targets_and_sre():
    m = mapfw.load_map(RANDOM_MAPS, NAME)
    starts, goals = mapfw.instance(m, 16, 2)
    obs = mapfw.observations(m, starts, goals)
    assert np.array_equal(obs, mapfw.Env(m, starts, goals).observations())
    assert (obs[:, 125:130] == 44).all()  # t = 0: the observer's history is 'n n n n n'
    target, region = mapfw.world_targets(obs, obs)
    assert target.dtype == np.int16 and region.dtype == np.uint8 and target.shape == (16, 256)
    assert (region[:, :121] == 0).all() and (region[:, 251:] == 5).all()
    features = mapfw.sre(obs)
    assert features.dtype == np.float32 and features.shape == (16, 256, 3)
    assert np.allclose(features[:, 251:], 0)
    assert "A" in mapfw.render(obs[0])
    # Wider integer dtypes are read too (MAPF-GPT's tensors are int64).
    assert np.array_equal(mapfw.sre(obs.astype(np.int64)), features)


def test_refusals():
    m = mapfw.load_map(RANDOM_MAPS, NAME)
    starts, goals = mapfw.instance(m, 4, 0)
    with pytest.raises(ValueError, match=r"expected shape \(n, 256\)"):
        mapfw.sre(np.zeros((2, 255), dtype=np.int8))
    with pytest.raises(ValueError, match="not a token id"):
        mapfw.sre(np.full((1, 256), 70, dtype=np.int64))
    with pytest.raises(ValueError, match="not a token id"):
        mapfw.sre(np.full((1, 256), -3, dtype=np.int8))
    with pytest.raises(ValueError, match="integer token ids"):
        mapfw.sre(np.zeros((1, 256), dtype=np.float32))
    with pytest.raises(ValueError, match="paths"):
        mapfw.plan_rows(m, starts, goals, np.zeros((3, 2, 2), dtype=np.int32))
    observer = mapfw.Observer(m, starts, goals)
    with pytest.raises(ValueError, match="one action per agent"):
        observer.step(starts, [0, 0])
