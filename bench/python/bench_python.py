"""The mapfw module's costs from Python, each against the same work in C++ measured in the same
run (mapfw-bench-python-baseline), and the tokenizer against a pure-numpy one.

    PYTHONPATH=build/python python3 bench/python/bench_python.py --baseline build/bench/python/mapfw-bench-python-baseline

Prints, per case, microseconds per call in C++ and from Python, the difference (the binding's
overhead per call) and the ratio; then observations of 1,000 agents of one state per second by
mapfw and by the numpy reference (whose tokens are checked to be the same bytes), and the ratio.
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

import mapfw

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import numpy_tokenizer  # noqa: E402

SOURCE = os.path.normpath(os.path.join(HERE, "..", ".."))
SHARED = os.environ.get("MAPFW_SHARED_DIR", os.path.join(SOURCE, "..", "shared"))


def us_per_call(calls, call):
    """As the C++ side: the fastest of 5 rounds of `calls` calls, after one warm-up round."""
    for _ in range(calls):
        call()
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(calls):
            call()
        best = min(best, (time.perf_counter() - t0) * 1e6 / calls)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", required=True, help="the mapfw-bench-python-baseline binary")
    ap.add_argument("--maps", default=os.path.join(SHARED, "data", "maps", "random", "maps.yaml"))
    ap.add_argument("--map-name", default="validation-random-seed-000")
    ap.add_argument("--model", default=os.path.join(SOURCE, "models", "tiny-long-wait", "model.mfw"))
    ap.add_argument("--agents", type=int, default=32, help="agents of the per-call cases")
    ap.add_argument("--token-agents", type=int, default=1000, help="agents of the one-state tokenizer case")
    ap.add_argument("--token-map", default=os.path.join(SHARED, "data", "maps", "movingai", "random-64-64-10.map"))
    ap.add_argument("--numpy-rounds", type=int, default=1, help="timed runs of the numpy tokenizer (the best kept)")
    a = ap.parse_args()

    baseline = json.loads(subprocess.run([a.baseline, a.maps, a.map_name, a.model, str(a.agents), str(a.token_agents),
                                          a.token_map], check=True, capture_output=True, text=True).stdout)

    m = mapfw.load_map(a.maps, a.map_name)
    starts, goals = mapfw.instance(m, a.agents, 0)
    py = {"instance": us_per_call(200, lambda: mapfw.instance(m, a.agents, 0))}
    env = mapfw.Env(m, starts, goals, horizon=1 << 30)
    waits = np.zeros(a.agents, dtype=np.uint8)
    py["env_step"] = us_per_call(2000, lambda: env.step(waits))
    py["env_observations"] = us_per_call(200, env.observations)

    token_map = mapfw.load_map(a.token_map)
    many_starts, many_goals = mapfw.instance(token_map, a.token_agents, 0)
    fresh = [mapfw.Map.from_obstacles(token_map.obstacles) for _ in range(3 * 6)]
    it = iter(fresh)
    py["observations_cold"] = us_per_call(3, lambda: mapfw.observations(next(it), many_starts, many_goals))
    py["solve_first"] = us_per_call(20, lambda: mapfw.solve(m, starts, goals, first_only=True, time_limit_ms=60000))
    model = mapfw.Model(a.model, threads=1)
    obs = mapfw.Env(m, starts, goals).observations()
    py["model_fast"] = us_per_call(20, lambda: model.fast(obs))

    what = {"instance": (f"instance(map, {a.agents}, seed)", a.agents),
            "env_step": (f"Env.step, {a.agents} agents", a.agents),
            "env_observations": (f"Env.observations, {a.agents} agents", a.agents),
            "observations_cold": (f"observations, {a.token_agents} agents, new map", a.token_agents),
            "solve_first": (f"solve lacam first_only, {a.agents} agents", a.agents),
            "model_fast": (f"Model.fast, {a.agents} obs", a.agents)}
    print(f"{'case':42} {'C++ us':>11} {'Python us':>11} {'overhead us':>11} {'Python/C++':>10} "
          f"{'C++ us/agent':>12} {'Py us/agent':>12}")
    for key, (label, n) in what.items():
        c, p = baseline[key], py[key]
        print(f"{label:42} {c:11.2f} {p:11.2f} {p - c:11.2f} {p / c:10.3f} {c / n:12.3f} {p / n:12.3f}")

    # One state of many agents: mapfw against the numpy reference, the same tokens.
    t0 = time.perf_counter()
    ours = mapfw.observations(mapfw.Map.from_obstacles(token_map.obstacles), many_starts, many_goals)
    t_ours = time.perf_counter() - t0
    t_ref = float("inf")
    for _ in range(a.numpy_rounds):
        t0 = time.perf_counter()
        ref = numpy_tokenizer.observations(token_map.obstacles, many_starts, many_goals)
        t_ref = min(t_ref, time.perf_counter() - t0)
    if not np.array_equal(ours, ref):
        sys.exit("numpy reference tokens differ from mapfw's: the comparison would not be of the same work")
    best_ours = min(t_ours, py["observations_cold"] / 1e6)
    print(f"\nobservations of {a.token_agents} agents of one state on {os.path.basename(a.token_map)} "
          f"(tokens identical): mapfw {a.token_agents / best_ours:,.0f} agents/s, numpy reference "
          f"{a.token_agents / t_ref:,.1f} agents/s, ratio {t_ref / best_ours:,.1f}x")


if __name__ == "__main__":
    main()
