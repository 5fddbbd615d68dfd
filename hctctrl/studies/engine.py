"""The distributed engine of the studies: Dask (``dask.distributed``), imported lazily.

One code path for every scheduler: the chunks of a study are submitted with
``client.map`` to a :class:`distributed.LocalCluster` (worker processes, or
threads in this process) or to the scheduler of a real cluster at an address
(``tcp://host:8786``). ``synchronous`` runs the same chunk function in this
process, without Dask (the single-process reference). A worker keeps the
study's set-up (the system, compiled kernels) in a per-process cache keyed by
the system's TOML text, so it is built once per worker, not once per chunk.

Worker processes of a local cluster start without the ``MALLOC_TRIM_THRESHOLD_``
that Dask's nanny sets by default (``distributed.nanny.pre-spawn-environ``):
setting it switches off glibc's dynamic mmap threshold, so every large numpy
temporary of a chunk was a fresh ``mmap`` and page faults (measured 2026-12-17:
about 39,000 page faults and 162 ms of CPU per chunk of 8192 configurations
with it, 8,200 and 124 ms without). A value in the environment is still
passed on.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from hctctrl.exceptions import HCTError

#: The schedulers that are not an address.
SCHEDULERS = ("local", "processes", "synchronous")

#: The glibc variable Dask's nanny sets in worker processes; not set by this engine.
TRIM = "MALLOC_TRIM_THRESHOLD_"


class EngineNotAvailable(HCTError, ImportError):
    """Dask is not installed (the ``scale`` extra)."""


def require_dask() -> Any:
    """``dask.distributed``, or :class:`EngineNotAvailable` naming the extra to install."""
    try:
        import distributed
    except ImportError:
        raise EngineNotAvailable(
            "this study runs on Dask, which is not installed; install the extra: "
            "pip install 'hctctrl[scale]' (or pip install 'dask[distributed]>=2024.1' "
            "'pyarrow>=14')"
        ) from None
    return distributed


def check_scheduler(text: str) -> str:
    """``local``, ``processes``, ``synchronous`` or a scheduler address (``tcp://host:port``)."""
    if text in SCHEDULERS or "://" in text or (":" in text and text.rsplit(":", 1)[1].isdigit()):
        return text
    raise HCTError(f"scheduler {text!r} is not one of {', '.join(SCHEDULERS)} nor an address "
                   "like tcp://host:8786")


@contextmanager
def client_for(scheduler: str, workers: int | None = None) -> Iterator[Any]:
    """A Dask client for ``scheduler`` (None for ``synchronous``), closed on exit.

    ``local``: a LocalCluster of ``workers`` threads in this process
    (``processes=False``); ``processes``: ``workers`` worker processes with one
    thread each; otherwise the address of a running scheduler.
    """
    if check_scheduler(scheduler) == "synchronous":
        yield None
        return
    distributed = require_dask()
    n = workers or os.cpu_count() or 1
    if scheduler in ("local", "processes"):
        import dask

        with dask.config.set({f"distributed.nanny.pre-spawn-environ.{TRIM}": None}):
            cluster = distributed.LocalCluster(
                n_workers=n, threads_per_worker=1, processes=scheduler == "processes",
                dashboard_address=None, silence_logs=40,
            )
        client = distributed.Client(cluster)
        try:
            yield client
        finally:
            client.close()
            cluster.close()
    else:
        try:
            client = distributed.Client(scheduler, timeout="10s")
        except OSError as exc:
            raise HCTError(f"scheduler {scheduler!r} did not answer ({exc}); start one with "
                           "'dask scheduler' or use --scheduler local") from None
        try:
            yield client
        finally:
            client.close()


@dataclass(frozen=True)
class MapTimes:
    """Where a map's time went, chunk by chunk (in the order of the chunks).

    Attributes
    ----------
    cpu_s : tuple of float
        CPU time of the thread that ran each chunk [s] (``time.thread_time``
        in the worker): the same with 1 and 2 workers unless the cores slow
        each other down (memory bandwidth, clock frequency).
    wall_s : tuple of float
        Wall time of each chunk in its worker [s].
    """

    cpu_s: tuple[float, ...]
    wall_s: tuple[float, ...]


def timed_call(func: Callable[..., Any], chunk: Any, *args: Any) -> tuple[float, float, Any]:
    """``(cpu_s, wall_s, func(chunk, *args))`` measured in the thread that runs it."""
    c0, w0 = time.thread_time(), time.perf_counter()
    out = func(chunk, *args)
    return time.thread_time() - c0, time.perf_counter() - w0, out


def map_chunks(
    client: Any, func: Callable[..., Any], chunks: Sequence[Any], *args: Any,
    done: Callable[[int, Any], None],
) -> MapTimes:
    """Call ``func(chunk, *args)`` for every chunk; ``done(index, result)`` as each finishes.

    With ``client=None`` the chunks run here, in order; otherwise on the
    cluster (``client.map``, results gathered as they complete). The shared
    ``args`` are sent to every worker once (``client.scatter(broadcast=True)``)
    and the tasks refer to them, instead of carrying a pickled copy each.
    Returns the CPU and wall time of every chunk in its worker.
    """
    cpu, wall = [0.0] * len(chunks), [0.0] * len(chunks)

    def record(i: int, timed: tuple[float, float, Any]) -> None:
        cpu[i], wall[i] = timed[0], timed[1]
        done(i, timed[2])

    if client is None:
        for i, c in enumerate(chunks):
            record(i, timed_call(func, c, *args))
        return MapTimes(tuple(cpu), tuple(wall))
    distributed = require_dask()
    shared = [client.scatter(a, broadcast=True, hash=False) for a in args]
    n = len(chunks)
    futures = client.map(timed_call, [func] * n, list(chunks), *[[a] * n for a in shared],
                         pure=False)
    index = {f.key: i for i, f in enumerate(futures)}
    for fut in distributed.as_completed(futures):
        record(index[fut.key], fut.result())
        fut.release()
    return MapTimes(tuple(cpu), tuple(wall))
