"""The batch set-up's compiled loop is found in numba's disk cache by the next process."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

pytest.importorskip("numba")

PROBE = """
import json
import numpy as np
from hctctrl import models
from hctctrl.capability import batch_setup as bs
system = models.paper_planar()
bs.batch_setup(system, np.tile(system.default_configuration(), (3, 1)))
stats = bs._planar_kernel().stats
print(json.dumps({"hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values())}))
"""


def _probe() -> dict:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_DISABLE_JIT"}
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                         env=env, check=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_a_second_process_loads_the_planar_batch_from_the_cache():
    """Compiled once (or already cached), then loaded: no compile in the next process.

    Defined inside a function, the loop captured the model's kernels in its
    closure; their serialised form changed with every process, so numba
    missed its cache and compiled again (seconds per command) each time.
    """
    _probe()  # compiles it if this tree's cache does not hold it yet
    second = _probe()
    assert second == {"hits": 1, "misses": 0}, second
