"""Ctrl-C in a long solve: a real process gets SIGINT while inside mapfw.solve."""
import os
import signal
import subprocess
import sys
import textwrap
import time

from conftest import MOVINGAI

CHILD = textwrap.dedent("""
    import signal, sys, traceback
    import mapfw
    m = mapfw.load_map(sys.argv[1])
    starts, goals = mapfw.instance(m, 600, 0)
    handled = []
    if sys.argv[2] == "custom":
        signal.signal(signal.SIGINT, lambda *a: handled.append(1))
    print("ready", flush=True)
    try:
        r = mapfw.solve(m, starts, goals, time_limit_ms=600000)
    except KeyboardInterrupt as e:
        print("interrupted at:", traceback.extract_tb(e.__traceback__)[-1].line, flush=True)
        # Python's handler is back: a later call runs normally, and Ctrl-C in Python code raises as usual.
        r = mapfw.solve(m, starts[:4], goals[:4], time_limit_ms=200)
        print("after:", r["status"], flush=True)
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            print("python handler back", flush=True)
        sys.exit(0)
    print("returned:", r["status"], "handler calls:", len(handled), flush=True)
""")


def run_child(tmp_path, mode):
    script = tmp_path / "child.py"  # a file, so that the traceback shows the line it was interrupted at
    script.write_text(CHILD)
    proc = subprocess.Popen([sys.executable, str(script), os.path.join(MOVINGAI, "random-64-64-20.map"), mode],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.0)  # into the search (an early signal would be raised elsewhere, which the output shows)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=300)  # a guard against a hang; the solve's budget is 10 minutes
    return proc.returncode, out, err


def test_ctrl_c_raises_keyboard_interrupt_from_the_solve(tmp_path):
    code, out, err = run_child(tmp_path, "default")
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0] == "interrupted at: r = mapfw.solve(m, starts, goals, time_limit_ms=600000)", out + err
    assert lines[1] == "after: solved"
    assert lines[2] == "python handler back"


def test_a_custom_sigint_handler_is_called_and_the_search_stops(tmp_path):
    code, out, err = run_child(tmp_path, "custom")
    assert code == 0, err
    assert out.splitlines()[-1].startswith("returned: ") and out.splitlines()[-1].endswith("handler calls: 1"), out + err


EMBEDDED_CHILD = textwrap.dedent("""
    import os, sys, traceback
    import mapfw

    def children():
        out = []
        for pid in filter(str.isdigit, os.listdir("/proc")):
            try:
                with open(f"/proc/{pid}/stat") as f:
                    if int(f.read().rsplit(")", 1)[1].split()[1]) == os.getpid():
                        out.append(pid)
            except OSError:
                pass
        return out

    maps = mapfw.generate("random", 8, 0)
    # Many long LaCAM* episodes: far more than the test waits for.
    spec = mapfw.eval_spec(maps, [32, 48], ["lacam"], seeds=list(range(20)), horizon=128, time_limit_ms=20000)
    print("ready", flush=True)
    try:
        mapfw.run_embedded([spec], workers=2)
    except KeyboardInterrupt as e:
        # The outermost frame: this script's line (the innermost is the module's wrapper).
        print("interrupted at:", traceback.extract_tb(e.__traceback__)[0].line, flush=True)
        print("worker processes left:", len(children()), flush=True)
        sys.exit(0)
    print("returned", flush=True)
""")


def test_ctrl_c_stops_an_embedded_run_and_its_workers(tmp_path):
    script = tmp_path / "embedded_child.py"
    script.write_text(EMBEDDED_CHILD)
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(2.0)  # the coordinator up, the workers leasing shards
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert out.splitlines() == ["interrupted at: mapfw.run_embedded([spec], workers=2)", "worker processes left: 0"], out + err


WITH_CHILD = textwrap.dedent("""
    import sys, warnings
    import mapfw
    db = sys.argv[1]
    maps = mapfw.generate("random", 8, 0)
    spec = mapfw.eval_spec(maps, [32, 48], ["lacam"], seeds=list(range(20)), horizon=128, time_limit_ms=20000)
    print("ready", flush=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            with mapfw.embedded(workers=2, db=db) as service:
                service.run([spec])
        except KeyboardInterrupt:
            print("interrupted", flush=True)
    for w in caught:
        print("warning:", w.message, flush=True)
""")


def job_states(db):
    import sqlite3
    with sqlite3.connect(db) as con:
        return [row[0] for row in con.execute("SELECT state FROM jobs_v ORDER BY job_id")]


def test_ctrl_c_in_a_with_block_cancels_its_jobs_instead_of_leaving_them_queued(tmp_path):
    # Before: the service stopped with the job queued in the file, and the next run on it ran the old job first.
    db = str(tmp_path / "results.db")
    script = tmp_path / "with_child.py"
    script.write_text(WITH_CHILD)
    proc = subprocess.Popen([sys.executable, str(script), db], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(2.0)  # the coordinator up, the workers leasing shards
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    lines = out.splitlines()
    assert lines[0] == "interrupted", out + err
    assert lines[1].startswith("warning: mapfw.embedded: job(s) 1 had not ended") and db in lines[1], out + err
    assert job_states(db) == ["cancelled"]


def test_a_block_that_does_not_wait_cancels_only_its_own_jobs(tmp_path):
    import warnings
    import mapfw
    db = str(tmp_path / "results.db")
    maps = mapfw.generate("random", 2, 0)
    quick = mapfw.eval_spec(maps, [4], ["pibt"])
    long = mapfw.eval_spec(maps, [32], ["lacam"], seeds=list(range(50)), time_limit_ms=20000)
    with mapfw.embedded(workers=1, db=db) as service:
        service.run([quick])  # ends: done
        earlier = service.client.submit(long)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # The job the earlier block left is not this block's: it stays as it was (cancelled by that block).
        with mapfw.embedded(workers=1, db=db) as service:
            mine = service.client.submit(long)
    assert earlier == 2 and mine == 3
    assert job_states(db) == ["done", "cancelled", "cancelled"]
    assert len(caught) == 1 and "job(s) 3 " in str(caught[0].message), [str(w.message) for w in caught]
