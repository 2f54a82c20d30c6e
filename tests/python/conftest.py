"""Shared by the mapfw module's tests: the `mapfw` CLI they compare with and the public data."""
import json
import os
import subprocess

import pytest

SHARED = os.environ.get("MAPFW_SHARED_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared"))
RANDOM_MAPS = os.path.join(SHARED, "data", "maps", "random", "maps.yaml")
MOVINGAI = os.path.join(SHARED, "data", "maps", "movingai")


class Cli:
    """The built `mapfw` binary, run as a user would."""

    def __init__(self, binary):
        self.binary = binary

    def run(self, *args, check=True):
        proc = subprocess.run([self.binary, *map(str, args)], capture_output=True, text=True)
        if check and proc.returncode != 0:
            raise AssertionError(f"mapfw {' '.join(map(str, args))} exited {proc.returncode}: {proc.stderr}")
        return proc

    def json(self, *args):
        return json.loads(self.run(*args).stdout)

    def error(self, *args):
        """The message the CLI prints for a failing command (stderr after 'mapfw: ')."""
        proc = self.run(*args, check=False)
        assert proc.returncode != 0, f"mapfw {' '.join(map(str, args))} succeeded"
        line = proc.stderr.strip().splitlines()[-1]
        assert line.startswith("mapfw: "), proc.stderr
        return line[len("mapfw: "):]


@pytest.fixture(scope="session")
def cli():
    binary = os.environ.get("MAPFW_BINARY")
    if not binary:
        pytest.fail("MAPFW_BINARY is not set (run through ctest)")
    return Cli(binary)


def write_actions(path, steps):
    """A joint-action file as `mapfw replay` / `mapfw tokens --actions` read it: one line per step."""
    with open(path, "w") as f:
        for step in steps:
            f.write(" ".join(str(int(a)) for a in step) + "\n")


def write_scen(path, map_file, shape, starts, goals):
    """A MovingAI .scen of an instance (x = column, y = row)."""
    rows, cols = shape
    with open(path, "w") as f:
        f.write("version 1\n")
        for (sr, sc), (gr, gc) in zip(starts, goals):
            f.write(f"0\t{map_file}\t{cols}\t{rows}\t{sc}\t{sr}\t{gc}\t{gr}\t0\n")
