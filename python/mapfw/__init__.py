"""mapfw from Python: MAPF-World's C++ core (docs/python.md).

Maps and instances (``load_maps``, ``generate``, ``instance``), the POGEMA simulator
(``Env``), the expert (``solve``), MAPF-GPT tokens (``Observer``, ``observations``,
``plan_rows``), the MAPF-World model (``Model``) and the evaluation service
(``Client``, ``embedded``): each a thin binding over the C++ layer of the same job.
Coordinates are (row, col), row 0 on top; actions 0 wait, 1 up, 2 down, 3 left, 4 right.
"""
import os as _os
import shutil as _shutil

from ._mapfw import *  # noqa: F401,F403
from ._mapfw import InputError  # noqa: F401
from . import _mapfw

def mapfw_binary():
    """The `mapfw` program the embedded service runs as its workers: $MAPFW_BINARY, else the
    one installed inside this package, else the build tree's, else `mapfw` on PATH."""
    here = _os.path.dirname(_os.path.abspath(__file__))
    candidates = [_os.environ.get("MAPFW_BINARY", ""), _os.path.join(here, "bin", "mapfw")]
    try:
        from ._build_paths import MAPFW_BINARY as built
        candidates.append(built)
    except ImportError:
        pass
    candidates.append(_shutil.which("mapfw") or "")
    for path in candidates:
        if path and _os.access(path, _os.X_OK):
            return path
    raise FileNotFoundError("no `mapfw` binary: set MAPFW_BINARY to the one the workers should run")


if "EmbeddedService" in globals():
    def embedded(workers=2, worker_threads=1, db="", mapfw_binary_path=None):
        """embedded mode's coordinator on loopback and `workers` worker processes, for a `with` block:
        ``with mapfw.embedded(workers=2) as service: service.run(specs)`` or ``service.client``."""
        return EmbeddedService(workers=workers, worker_threads=worker_threads, db=db,  # noqa: F405
                               worker_program=mapfw_binary_path or mapfw_binary())

    def run_embedded(specs, workers=2, worker_threads=1, db="", model="", mapfw_binary_path=None, progress=None):
        """`mapfw eval --workers N` from Python: every spec run as one job, then everything shut down.
        Returns {db_path, jobs: [{job_id, spec, status, rows}]}."""
        return _mapfw.run_embedded(specs, workers=workers, worker_threads=worker_threads, db=db, model=model,
                                   worker_program=mapfw_binary_path or mapfw_binary(), progress=progress)

    def suite_specs(suite, solvers, time_limit_ms=0, shard_size=16, max_maps=0):
        """One eval job spec per family of a suite (`load_suite`), as `mapfw eval --workers` makes them;
        max_maps > 0 keeps the first maps of each family."""
        specs = []
        for family in suite["families"]:
            maps = family["maps"][:max_maps] if max_maps > 0 else family["maps"]
            specs.append(eval_spec(maps, family["agents"], list(solvers), seeds=family["seeds"],  # noqa: F405
                                   horizon=family["horizon"], name=suite["name"] or family["name"],
                                   family=family["name"], finish=family["finish"], time_limit_ms=time_limit_ms,
                                   shard_size=shard_size))
        return specs

    def frame(rows):
        """Result rows (dicts) as a pandas DataFrame; pandas is needed for this call only."""
        import pandas
        return pandas.DataFrame(list(rows))

    Client.results_frame = lambda self, job: frame(self.results(job))  # noqa: F405


__all__ = [name for name in dir() if not name.startswith("_")]
