"""The service from Python: a client round trip against an embedded coordinator, compared with
the CLI's view of the same job and with the same episodes run in this process."""
import json
import os
import re

import numpy as np
import pytest

import mapfw

MODEL = os.path.join(os.path.dirname(__file__), "..", "..", "models", "tiny-long-wait", "model.mfw")


@pytest.fixture(scope="module")
def service(tmp_path_factory):
    db = tmp_path_factory.mktemp("service") / "results.sqlite"
    with mapfw.embedded(workers=2, db=str(db)) as svc:
        yield svc


@pytest.fixture(scope="module")
def token_file(service, tmp_path_factory):
    path = tmp_path_factory.mktemp("token") / "token"
    path.write_text(service.token)
    os.chmod(path, 0o600)
    return path


def connection(service, token_file):
    return ["--coordinator", service.address, "--token-file", token_file]


def test_a_job_round_trip(cli, service, token_file):
    maps = mapfw.generate("random", 2, 5)
    solvers = ["pibt", "mapfw-fast"]
    spec = mapfw.eval_spec(maps, [4, 8], solvers, seeds=[0, 1], horizon=32, name="round-trip", shard_size=3)
    client = service.client
    job = client.submit(spec, model=MODEL)
    statuses = list(client.watch(job, interval_ms=50))
    assert statuses and statuses[-1]["state"] == "DONE" and statuses[-1]["job_id"] == job
    status = client.status(job)
    assert status["episodes_done"] == status["episodes_total"] == 2 * 2 * 2 * 2
    assert any(s["job_id"] == job for s in client.jobs())
    cli_status = json_status(cli, service, token_file, job)
    for key, value in status.items():
        if key != "episodes_per_second":  # a rate, recomputed by every call
            assert cli_status[key] == value, key

    rows = client.results(job)
    assert len(rows) == 16
    expected = json.loads(cli.run("results", job, "--format", "json", *connection(service, token_file)).stdout)
    by_episode = {r["episode"]: r for r in expected}
    model = mapfw.Model(MODEL)
    for row in rows:
        e = by_episode[row["episode_index"]]
        for key in ("solver", "model_hash", "agents", "seed", "csr", "isr", "soc", "makespan", "steps"):
            assert row[key] == e[key], key
        assert row["map_name"] == e["map"]
        # The same episode in this process: the registry's solver in an Env, as the worker ran it.
        m = next(x for x in maps if x.name == row["map_name"])
        starts, goals = mapfw.instance(m, row["agents"], row["seed"])
        env = mapfw.Env(m, starts, goals, horizon=32)
        policy = mapfw.Policy(row["solver"], model=MODEL if row["solver"].startswith("mapfw") else "")
        policy.reset(env, seed=row["seed"])
        while not env.done:
            env.step(policy.act(env))
        metrics = env.metrics()
        assert (metrics["csr"], metrics["soc"], metrics["makespan"]) == (row["csr"], row["soc"], row["makespan"])
        if row["solver"] == "mapfw-fast":
            assert row["model_hash"] == model.identity


def json_status(cli, service, token_file, job):
    """`mapfw status JOB --json` (protobuf's JSON: camelCase names, 64-bit integers as strings) in the
    Python dict's field names and types."""
    out = json.loads(cli.run("status", job, "--json", *connection(service, token_file)).stdout)
    snake = {re.sub(r"[A-Z]", lambda c: "_" + c.group(0).lower(), k): v for k, v in out.items()}
    return {k: int(v) if isinstance(v, str) and v.lstrip("-").isdigit() else v for k, v in snake.items()}


def test_embedded_run_and_run_embedded_give_the_same_rows(tmp_path):
    maps = mapfw.generate("mazes", 1, 0)
    spec = mapfw.eval_spec(maps, [6], ["pibt"], seeds=[0, 1, 2], horizon=48)
    done = mapfw.run_embedded([spec], workers=1, db=str(tmp_path / "once.sqlite"))
    assert done["db_path"] == str(tmp_path / "once.sqlite") and len(done["jobs"]) == 1
    job = done["jobs"][0]
    assert job["status"]["state"] == "DONE" and len(job["rows"]) == 3
    seen = []
    with mapfw.embedded(workers=1) as svc:
        again = svc.run([spec], progress=seen.append)
    assert seen and isinstance(seen[-1], list)
    key = lambda r: r["episode_index"]
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_ms"} for r in sorted(rows, key=key)]
    assert strip(again[0]["rows"]) == strip(job["rows"])


def test_refusals_carry_the_cli_messages(cli, service, token_file, tmp_path):
    client = service.client
    with pytest.raises(mapfw.RpcError) as err:
        client.status(987654)
    assert err.value.exit_code == 5
    assert str(err.value) == cli.error("status", 987654, *connection(service, token_file))
    bad = mapfw.eval_spec(mapfw.generate("puzzles", 1, 0), [100], ["pibt"])
    with pytest.raises(mapfw.RpcError) as err:
        client.submit(bad)
    assert err.value.exit_code == 6
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    assert str(err.value) == cli.error("submit", "--spec", tmp_path / "bad.json", *connection(service, token_file))
    with pytest.raises(ValueError, match="spec: not a JobSpec"):
        client.submit({"agents": "many"})
    with pytest.raises(RuntimeError, match="token"):
        mapfw.Client(service.address, token_file=str(tmp_path / "missing-token"))
    wrong = mapfw.Client(service.address, token="not-the-token")
    with pytest.raises(mapfw.RpcError) as err:
        wrong.jobs()
    assert err.value.exit_code == 4


def test_cancel_and_an_abandoned_watch(cli, service, token_file):
    client = service.client
    # Long LaCAM* episodes: the job is still running when it is cancelled.
    spec = mapfw.eval_spec(mapfw.generate("random", 4, 1), [48], ["lacam"], seeds=list(range(16)), horizon=128,
                           time_limit_ms=20000, shard_size=1)
    job = client.submit(spec)
    first = next(iter(client.watch(job, interval_ms=50)))  # dropped after one status: its reader stops
    assert first["job_id"] == job
    cancelled = client.cancel(job)
    assert cancelled["state"] == "CANCELLED"
    assert client.status(job)["state"] == "CANCELLED"
    assert json.loads(cli.run("status", job, "--json", *connection(service, token_file)).stdout)["state"] == "CANCELLED"
    # The watch of a cancelled job ends with that state.
    assert list(client.watch(job, interval_ms=50))[-1]["state"] == "CANCELLED"
