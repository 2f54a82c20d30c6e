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


__all__ = [name for name in dir() if not name.startswith("_")]
