"""The model: logits equal `mapfw model forward`, episodes equal `mapfw eval`, checkpoints equal
`mapfw model import/export`."""
import json
import os

import numpy as np
import pytest

import mapfw
from conftest import RANDOM_MAPS

SOURCE = os.path.join(os.path.dirname(__file__), "..", "..")
MODEL = os.path.join(SOURCE, "models", "tiny-long-wait", "model.mfw")
NAME = "validation-random-seed-033"


@pytest.fixture(scope="module")
def model():
    return mapfw.Model(MODEL, threads=1)


def some_observations(agents=12, steps=3):
    m = mapfw.load_map(RANDOM_MAPS, NAME)
    starts, goals = mapfw.instance(m, agents, 1)
    env = mapfw.Env(m, starts, goals)
    for a in np.random.default_rng(0).integers(0, 5, size=(steps, agents)):
        env.step(a)
    return env.observations()


def write_token_lines(path, obs):
    with open(path, "w") as f:
        for row in obs:
            f.write(" ".join(str(int(t)) for t in row) + "\n")


def test_fast_and_world_logits_equal_the_cli(cli, tmp_path, model):
    obs = some_observations()
    write_token_lines(tmp_path / "obs.txt", obs)
    lines = cli.run("model", "forward", "--model", MODEL, "--tokens", tmp_path / "obs.txt", "--world", "--json",
                    "--threads", 1).stdout.splitlines()
    expected = [json.loads(line) for line in lines]
    fast = model.fast(obs)
    assert fast.dtype == np.float32 and fast.shape == (len(obs), 5)
    # The CLI prints each float with 9 significant digits, which reads back as the same float32.
    assert np.array_equal(fast, np.array([e["fast"] for e in expected], dtype=np.float32))
    action_logits, world = model.hybrid(obs)
    assert np.array_equal(action_logits, fast)
    assert world.dtype == np.float32 and world.shape == (len(obs), 256, 67)
    assert world.argmax(axis=2).tolist() == [e["world_argmax"] for e in expected]
    # One observation alone, any integer dtype, gives the same logits (a batch never changes a row).
    assert np.array_equal(model.fast(obs[3].astype(np.int64)), fast[3:4])
    assert np.array_equal(model.fast(obs.view(np.uint8)), fast)


@pytest.mark.parametrize("precision", ["bf16", "int8"])
def test_lower_precision_logits_equal_the_cli(cli, tmp_path, precision):
    obs = some_observations()
    write_token_lines(tmp_path / "obs.txt", obs)
    lines = cli.run("model", "forward", "--model", MODEL, "--tokens", tmp_path / "obs.txt", "--json", "--threads", 1,
                    "--precision", precision).stdout.splitlines()
    low = mapfw.Model(MODEL, threads=1, precision=precision)
    assert low.precision in (precision, "fp32")  # fp32 where this CPU lacks the instructions
    assert np.array_equal(low.fast(obs), np.array([json.loads(line)["fast"] for line in lines], dtype=np.float32))
    with pytest.raises(ValueError, match="precision"):
        mapfw.Model(MODEL, precision="fp8")


@pytest.mark.parametrize("mode,sample", [("fast", False), ("slow2", True)])
def test_an_episode_of_act_equals_mapfw_eval(cli, tmp_path, model, mode, sample):
    m = mapfw.load_map(RANDOM_MAPS, NAME)
    agents, seed, horizon = 16, 3, 48
    starts, goals = mapfw.instance(m, agents, seed)
    env = mapfw.Env(m, starts, goals, horizon=horizon)
    while not env.done:
        actions = model.act(env, mode=mode, sample=sample, seed=seed)
        assert actions.dtype == np.uint8 and actions.shape == (agents,)
        env.step(actions)
    mapfw.save_maps_yaml([m], str(tmp_path / "maps.yaml"))
    solver = "mapfw-" + mode + ("+sample" if sample else "")
    cli.run("eval", "--maps", tmp_path / "maps.yaml", "--agents", agents, "--seeds", seed, "--max-steps", horizon,
            "--solver", solver, "--model", MODEL, "--threads", 1, "--out", tmp_path / "episodes.jsonl")
    episode = json.loads((tmp_path / "episodes.jsonl").read_text().splitlines()[0])
    metrics = env.metrics()
    for key in ("csr", "isr", "soc", "makespan"):
        assert metrics[key] == episode[key], (key, metrics, episode)


def test_a_policy_object_acts_like_model_act(model):
    m = mapfw.load_map(RANDOM_MAPS, NAME)
    starts, goals = mapfw.instance(m, 8, 0)
    a, b = mapfw.Env(m, starts, goals, horizon=16), mapfw.Env(m, starts, goals, horizon=16)
    policy = model.policy("think2", sample=True)
    policy.reset(b, seed=5)
    assert policy.solver == "mapfw-think2+sample"
    while not a.done:
        x, y = model.act(a, "think2", sample=True, seed=5), policy.act(b)
        assert np.array_equal(x, y)
        a.step(x)
        b.step(y)
    with pytest.raises(ValueError, match="one act per step"):
        policy2 = model.policy()
        env = mapfw.Env(m, starts, goals)
        policy2.reset(env)
        policy2.act(env)
        policy2.act(env)


def test_checkpoints_equal_the_cli(cli, tmp_path, model):
    ours, theirs = tmp_path / "ours.pt", tmp_path / "theirs.pt"
    notes = mapfw.export_checkpoint(MODEL, str(ours), format="mapf-world")
    assert isinstance(notes, list)
    cli.run("model", "export", "--to", "mapf-world", MODEL, "--out", theirs)
    assert ours.read_bytes() == theirs.read_bytes()
    back = mapfw.import_checkpoint(str(ours), str(tmp_path / "back.mfw"), format="mapf-world", name="round-trip")
    printed = cli.run("model", "import", "--from", "mapf-world", ours, "--out", tmp_path / "cli.mfw", "--name",
                      "round-trip").stdout
    assert (tmp_path / "back.mfw").read_bytes() == (tmp_path / "cli.mfw").read_bytes()
    # The model keeps its name through export and import (its content's SHA-256), as the CLI prints it.
    assert back["model"] in printed and back["model"] == mapfw.Model(back["path"]).identity == model.identity
    obs = some_observations()
    assert np.array_equal(mapfw.Model(back["path"], threads=1).fast(obs), model.fast(obs))
    # MAPF-GPT's format holds the fast path only: the import is a fast-only model.
    mapfw.export_checkpoint(MODEL, str(tmp_path / "gpt.pt"), format="mapf-gpt")
    gpt = mapfw.import_checkpoint(str(tmp_path / "gpt.pt"), str(tmp_path / "gpt.mfw"), format="mapf-gpt")
    fast_only = mapfw.Model(gpt["path"], threads=1)
    assert not fast_only.has_world_head and np.array_equal(fast_only.fast(obs), model.fast(obs))
    with pytest.raises(ValueError, match="world head"):
        fast_only.hybrid(obs)
    with pytest.raises(ValueError, match="world head"):
        fast_only.policy("slow2")


def test_refusals_carry_the_cli_messages(cli, tmp_path, model):
    bad = tmp_path / "bad.mfw"
    bad.write_bytes(b"MAPFWWT\n" + b"\0" * 40)
    (tmp_path / "t.txt").write_text(" ".join(["66"] * 256) + "\n")
    with pytest.raises(mapfw.InputError) as err:
        mapfw.Model(str(bad))
    assert str(err.value) == cli.error("model", "forward", "--model", bad, "--tokens", tmp_path / "t.txt", "--json")
    with pytest.raises(ValueError, match=r"expected shape \(n, 256\)"):
        model.fast(np.zeros((2, 128), dtype=np.int8))
    with pytest.raises(ValueError, match="format"):
        mapfw.export_checkpoint(MODEL, str(tmp_path / "x.pt"), format="onnx")
    with pytest.raises(ValueError):
        model.policy("warp9")
