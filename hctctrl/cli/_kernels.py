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


#: The line of a cold first run said before the imports and the option checks
#: (:func:`say_first_run`): the compile comes after the checks, if they pass.
COMPILING_FIRST = ("first run: the control kernels are compiled after the option checks, "
                   "about a minute (numba caches them for the next runs)")

#: Whether this command has said :data:`COMPILING_FIRST` (the later check says nothing then).
_SAID: list[bool] = []


def say_first_run(argv: Sequence[str]) -> bool:
    """Print :data:`COMPILING_FIRST` for a ``simulate`` on a cold cache, before any heavy import.

    Called by :func:`hctctrl.cli.main` before it builds the parser (which imports
    numpy and the model: a second or more on a loaded machine, more in a fresh
    clone that has no bytecode yet). Only the cheap check of the index files
    beside the sources is made here (no numba import); where numba keeps its
    cache elsewhere nothing is said here and :func:`said_or_cold` asks numba
    later. Not for ``--help`` or ``--version``.

    Parameters
    ----------
    argv : sequence of str
        The command line without the program name.

    Returns
    -------
    bool
        Whether the line was printed.
    """
    _SAID.clear()
    words = [a for a in argv if not a.startswith("-")]
    if not words or words[0] != "simulate" or any(
            a in ("-h", "--help", "--version") for a in argv):
        return False
    root = Path(__file__).resolve().parents[1]
    known = [_cached_in_tree(root / rel, name) for rel, name in (ALLOCATOR_TICK, *DYNAMICS)]
    if any(k is None for k in known) or not kernels_cold():
        return False
    print(COMPILING_FIRST, file=sys.stderr, flush=True)
    _SAID.append(True)
    return True


def said_or_cold() -> bool | None:
    """None when :func:`say_first_run` has said the compile; else :func:`kernels_cold`."""
    return None if _SAID else kernels_cold()
