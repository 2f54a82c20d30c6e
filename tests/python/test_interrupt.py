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
