"""mapfw.toolbox: pogema-toolbox algorithms on stand-in POGEMA environments (same dictionaries)."""
import os

import numpy as np
import pytest

import mapfw
import mapfw.toolbox as toolbox
from conftest import RANDOM_MAPS
from pogema_standin import StandInEnv, StandInRegistry, run_episode

MODEL = os.path.join(os.path.dirname(__file__), "..", "..", "models", "tiny-long-wait", "model.mfw")


def problem(name="validation-random-seed-044", agents=16, seed=2):
    m = mapfw.load_map(RANDOM_MAPS, name)
    starts, goals = mapfw.instance(m, agents, seed)
    return m, starts, goals


def reference_trajectory(m, starts, goals, act, steps):
    """The positions the same solver reaches in mapfw's own Env (unpadded map), step by step."""
    env = mapfw.Env(m, starts, goals, horizon=steps)
    out = [env.positions.tolist()]
    while not env.done:
        env.step(act(env))
        out.append(env.positions.tolist())
    return out


def toolbox_trajectory(algo, standin):
    """run_episode's loop, recording the (unpadded) positions after every step."""
    algo.reset_states()
    obs, _ = standin.reset()
    r = standin.r
    out = [[[x - r, y - r] for x, y in standin.positions]]
    while True:
        obs, _, terminated, truncated, _ = standin.step(algo.act(obs))
        out.append([[x - r, y - r] for x, y in standin.positions])
        if all(terminated) or all(truncated):
            return out


def test_pibt_moves_as_in_mapfw():
    m, starts, goals = problem()
    registry = StandInRegistry()
    toolbox.register(registry)
    assert set(registry.algorithms) == {"mapfw-LaCAM", "mapfw-PIBT", "mapfw-MAPF-World"}
    algo = registry.create_algorithm("mapfw-PIBT")
    got = toolbox_trajectory(algo, StandInEnv(m.obstacles, starts, goals, max_episode_steps=64))
    policy, started = mapfw.Policy("pibt"), []

    def act(env):
        if not started:
            policy.reset(env, seed=0)
            started.append(env)
        return policy.act(env)

    assert got == reference_trajectory(m, starts, goals, act, 64)[: len(got)]
    assert algo.resyncs == 0


def test_lacam_solves_through_the_toolbox_loop():
    m, starts, goals = problem()
    registry = StandInRegistry()
    toolbox.register(registry)
    algo = registry.create_algorithm("mapfw-LaCAM", time_limit_ms=2000)
    standin = StandInEnv(m.obstacles, starts, goals, max_episode_steps=128)
    got = toolbox_trajectory(algo, standin)
    assert got[-1] == goals.tolist() and algo.resyncs == 0  # its plan executes as planned, every agent arrives
    assert run_episode(standin, algo)["CSR"] == 1.0


def test_mapf_world_acts_as_model_act():
    m, starts, goals = problem(agents=12)
    algo = toolbox.MapfWorldInference(toolbox.MapfWorldConfig(path_to_weights=MODEL, mode="slow2", sample=True, seed=4,
                                                              threads=1))
    standin = StandInEnv(m.obstacles, starts, goals, max_episode_steps=40)
    got = toolbox_trajectory(algo, standin)
    model = mapfw.Model(MODEL, threads=1)
    expected = reference_trajectory(m, starts, goals, lambda env: model.act(env, "slow2", sample=True, seed=4), 40)
    assert got == expected[: len(got)] and algo.resyncs == 0
    # A second episode starts afresh (reset_states), with the same result.
    assert toolbox_trajectory(algo, standin) == got


def test_another_collision_system_resyncs_and_still_reaches_the_goals():
    m, starts, goals = problem(agents=10)
    algo = toolbox.LacamInference(toolbox.LacamConfig(time_limit_ms=2000))
    standin = StandInEnv(m.obstacles, starts, goals, max_episode_steps=256, collision_system="priority")
    result = run_episode(standin, algo)
    assert result["CSR"] == 1.0
    assert algo.get_additional_info() == {"resyncs": algo.resyncs}


def test_observation_dicts_as_pogema_gives_them():
    m, starts, goals = problem(agents=3)
    obs, _ = StandInEnv(m.obstacles, starts, goals).reset()
    # Global cells in the padded frame: the map's cell (row, col) is (row + 5, col + 5).
    assert tuple(obs[1]["global_xy"]) == (starts[1][0] + 5, starts[1][1] + 5)
    algo = toolbox.PibtInference(toolbox.PibtConfig())
    actions = algo.act(obs)
    assert len(actions) == 3 and all(isinstance(a, int) and 0 <= a <= 4 for a in actions)


def test_configs_take_the_toolbox_fields_and_refuse_others():
    cfg = toolbox.LacamConfig(num_process=2, parallel_backend="sequential", seed=3, time_limit_ms=500)
    assert cfg.name == "mapfw-LaCAM" and cfg.num_process == 2 and cfg.time_limit_ms == 500 and cfg.threads == 1
    assert cfg.dict()["seed"] == 3
    with pytest.raises(ValueError, match="unknown field"):
        toolbox.PibtConfig(time_limit=3)
