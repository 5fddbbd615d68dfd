"""Whether numba's on-disk cache holds the control kernels: the first run's compile, said.

A cold cache (a fresh clone, an edited kernel, another Python) makes the first
``simulate`` compile the allocator, the model and the loop kernels for about a
minute on an idle 2-core machine, before any output. :func:`kernels_cold` tells
it without importing numba (which alone takes a second): numba keeps a
compiled kernel's index beside its source, ``__pycache__/MODULE.NAME-LINE.pyXY.nbi``,
and recompiles when the source is newer than that index; a kernel counts as
cached when such an index exists and is not older than its source. A cache
numba keeps elsewhere (``NUMBA_CACHE_DIR``, or a user-wide one when the source
folder is not writable) is asked of numba itself.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from pathlib import Path

#: The kernels every ``simulate`` compiles first: (module under hctctrl/, function). The
#: allocator's tick and the dynamics' RK4 step (planar or spatial: one kernel, any chain type).
ALLOCATOR_TICK = ("allocation/_tick.py", "tick")
DYNAMICS = (("model/_compiled_dynamics.py", "rk4_step_from"),)

#: The line of a cold first run.
COMPILING = ("compiling the control kernels, first run only, about a minute (numba caches "
             "them for the next runs)")


def _cached_in_tree(source: Path, name: str) -> bool | None:
    """True/False from the index beside ``source``; None when numba keeps it elsewhere."""
    cache = source.parent / "__pycache__"
    if os.environ.get("NUMBA_CACHE_DIR") or not os.access(source.parent, os.W_OK):
        return None
    tag = f"py{sys.version_info.major}{sys.version_info.minor}"
    try:
        stamp = source.stat().st_mtime
        indexes = cache.glob(f"{source.stem}.{name}-*.{tag}.nbi")
        return any(p.stat().st_mtime >= stamp for p in indexes)
    except OSError:
        return False


def _cached_by_numba(source: Path, name: str) -> bool:
    """Ask numba's own cache of the dispatcher (imports numba and the module)."""
    import importlib

    root = Path(__file__).resolve().parents[1]
    module = "hctctrl." + ".".join(source.relative_to(root).with_suffix("").parts)
    dispatcher = getattr(importlib.import_module(module), name)
    index = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
    return index is not None and bool(index._load_index())


def kernel_cached(relative: str, name: str) -> bool:
    """Whether numba's cache holds kernel ``name`` of ``hctctrl/relative``, for its source."""
    source = Path(__file__).resolve().parents[1] / relative
    known = _cached_in_tree(source, name)
    return _cached_by_numba(source, name) if known is None else known


def kernels_cold(dynamics: Sequence[tuple[str, str]] = DYNAMICS) -> bool:
    """True when a first ``simulate`` will compile: the tick or every dynamics kernel not cached."""
    return not kernel_cached(*ALLOCATOR_TICK) or not any(kernel_cached(*k) for k in dynamics)
