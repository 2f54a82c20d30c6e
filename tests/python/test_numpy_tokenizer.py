"""The benchmark's pure-numpy tokenizer (bench/python/numpy_tokenizer.py) gives mapfw's tokens
byte for byte, so the benchmark compares the same work."""
import os
import sys

import numpy as np
import pytest

import mapfw
from conftest import MOVINGAI, RANDOM_MAPS

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench", "python"))
import numpy_tokenizer  # noqa: E402


@pytest.mark.parametrize("path,name,agents,seed", [
    (RANDOM_MAPS, "validation-random-seed-000", 8, 0),
    (RANDOM_MAPS, "validation-random-seed-077", 64, 3),
    (os.path.join(MOVINGAI, "random-32-32-20.map"), "", 200, 1),
])
def test_numpy_reference_equals_mapfw(path, name, agents, seed):
    m = mapfw.load_map(path, name)
    starts, goals = mapfw.instance(m, agents, seed)
    ours = mapfw.observations(m, starts, goals)
    ref = numpy_tokenizer.observations(m.obstacles, starts, goals)
    assert ref.dtype == np.int8 and ref.shape == ours.shape
    diff = np.argwhere(ours != ref)
    assert diff.size == 0, f"first differences (agent, position): {diff[:5].tolist()}"
