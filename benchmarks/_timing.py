"""Small timing helpers shared by the benchmarks (medians, percentiles, machine line)."""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable
from datetime import date

import numpy as np


def time_calls(fun: Callable[[], object], repeat: int, warmup: int = 3) -> np.ndarray:
    """Wall time [s] of ``repeat`` calls of ``fun`` after ``warmup`` untimed calls."""
    for _ in range(warmup):
        fun()
    out = np.empty(repeat)
    clock = time.perf_counter
    for i in range(repeat):
        t0 = clock()
        fun()
        out[i] = clock() - t0
    return out


def machine() -> str:
    """One line naming the date, CPU count, Python and numpy versions."""
    cpu = platform.processor() or platform.machine()
    return (
        f"{date.today().isoformat()}, {os.cpu_count()} cores ({cpu}), "
        f"Python {platform.python_version()}, numpy {np.__version__}"
    )


def us(seconds: float) -> str:
    """Format seconds as microseconds."""
    return f"{seconds * 1e6:.1f}"
