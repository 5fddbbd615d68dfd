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
temporary of a chunk was a fresh ``mmap`` and page faults (measured: about
39,000 page faults and 162 ms of CPU per chunk of 8192 configurations
with it, 8,200 and 124 ms without). A value in the environment is still
passed on.

A local cluster also starts without Dask's diagnostics for the dashboard, which
it does not open (``dashboard_address=None``): :data:`QUIET` switches off the
worker's statistical profiler (a sample of the running task's stack every
10 ms) and slows the event-loop tick, the system monitor and the memory monitor
(20 ms, 0.5 s, 0.1 s by default). An idle local cluster of 1-2 worker threads
used 30-80 ms of CPU per second with Dask's defaults and 3-5 ms/s with these
(measured on a shared machine); in a map of 0.3-0.6 s that CPU competes with the
workers for the two cores. A real cluster keeps its own configuration.
"""

from __future__ import annotations

import os
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from hctctrl.exceptions import HCTError

#: The schedulers that are not an address.
SCHEDULERS = ("local", "processes", "synchronous")

#: The glibc variable Dask's nanny sets in worker processes; not set by this engine.
TRIM = "MALLOC_TRIM_THRESHOLD_"

#: Dask configuration of a local cluster: no profiler, slower diagnostics (no dashboard).
QUIET: dict[str, Any] = {
    f"distributed.nanny.pre-spawn-environ.{TRIM}": None,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
}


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
    """``local``, ``processes``, ``synchronous`` or a scheduler address (``tcp://host:port``).

    Parameters
    ----------
    text : str
        The ``--scheduler`` value.
    """
    if text in SCHEDULERS or "://" in text or (":" in text and text.rsplit(":", 1)[1].isdigit()):
        return text
    raise HCTError(f"scheduler {text!r} is not one of {', '.join(SCHEDULERS)} nor an address "
                   "like tcp://host:8786")


@contextmanager
def sigint_blocked() -> Iterator[None]:
    """SIGINT blocked in this thread (and the threads and processes started meanwhile).

    A Ctrl-C pressed meanwhile is delivered when the block ends (not lost):
    a local cluster is started and closed inside it, so its worker processes
    never see the terminal's Ctrl-C and a Ctrl-C during the close arrives
    after the cluster is down (a KeyboardInterrupt then, exit 130), instead
    of breaking Dask's shutdown half way. Only in the main thread, on POSIX.
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread() or \
            not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextmanager
def client_for(scheduler: str, workers: int | None = None) -> Iterator[Any]:
    """A Dask client for ``scheduler`` (None for ``synchronous``), closed on exit.

    ``local``: a LocalCluster of ``workers`` threads in this process
    (``processes=False``); ``processes``: ``workers`` worker processes with one
    thread each; otherwise the address of a running scheduler. A local cluster
    is started and closed with SIGINT blocked (:func:`sigint_blocked`).

    Parameters
    ----------
    scheduler : str
        ``local``, ``processes``, ``synchronous`` or a scheduler address.
    workers : int, optional
        Workers of a local cluster; None: the number of cores.
    """
    if check_scheduler(scheduler) == "synchronous":
        yield None
        return
    distributed = require_dask()
    n = workers or os.cpu_count() or 1
    if scheduler in ("local", "processes"):
        import dask

        # the scheduler's HTTP server (health checks, no dashboard) warns when a cluster
        # already holds its port 8787 and takes another: nothing for the user to do
        with dask.config.set(QUIET), warnings.catch_warnings(), sigint_blocked():
            warnings.filterwarnings("ignore", message="Port .* is already in use")
            cluster = distributed.LocalCluster(
                n_workers=n, threads_per_worker=1, processes=scheduler == "processes",
                dashboard_address=None, silence_logs=40,
            )
            client = distributed.Client(cluster)
        try:
            yield client
        finally:
            with sigint_blocked():  # a Ctrl-C meanwhile arrives once the cluster is down
                client.close()
                cluster.close()
    else:
        client = _connect(distributed, scheduler)
        try:
            yield client
        finally:
            client.close()


#: How long a scheduler address may take to answer [s].
CONNECT_TIMEOUT_S = 10.0


def _connect(distributed: Any, scheduler: str, timeout_s: float = CONNECT_TIMEOUT_S) -> Any:
    """``distributed.Client(scheduler)``, or HCTError when it does not answer in ``timeout_s``.

    Dask's connect timeout does not bound the handshake: a peer that accepts the
    connection and never answers leaves the client reading forever. The client
    is made in a daemon thread that is given up after the timeout (with a
    margin for the connect timeout's own retries).
    """
    import threading

    box: dict[str, Any] = {}

    def connect() -> None:
        try:
            box["client"] = distributed.Client(scheduler, timeout=f"{timeout_s:g}s")
        except BaseException as exc:  # handed to the caller's thread
            box["error"] = exc

    thread = threading.Thread(target=connect, name="hctctrl-connect", daemon=True)
    thread.start()
    thread.join(timeout_s + 5.0)
    error = box.get("error")
    if thread.is_alive() or isinstance(error, (OSError, TimeoutError)):
        why = "no answer" if error is None else f"{type(error).__name__}: {error}"
        raise HCTError(f"scheduler {scheduler!r} did not answer within {timeout_s:g} s "
                       f"({why}); start one with 'dask scheduler' or use --scheduler "
                       "local") from None
    if error is not None:
        raise error
    return box["client"]


def worker_threads(client: Any) -> int:
    """Threads of all workers of ``client``'s cluster (1 without Dask: ``client=None``).

    Parameters
    ----------
    client : array_like
        The Dask client (None: synchronous, in this process).
    """
    if client is None:
        return 1
    return max(1, sum(client.nthreads().values()))


@dataclass(frozen=True)
class MapTimes:
    """Where a map's time went, chunk by chunk (in the order of the chunks) and per process.

    Attributes
    ----------
    cpu_s : tuple of float
        CPU time of the thread that ran each chunk [s] (``time.thread_time``
        in the worker): the same with 1 and 2 workers unless the cores slow
        each other down (memory bandwidth, clock frequency).
    wall_s : tuple of float
        Wall time of each chunk in its worker [s].
    map_s : float
        Wall time of the whole map in this process [s]: from submitting the
        first chunk to the last result handled (no cluster start or close).
    client_cpu_s : float
        CPU time of this process over the map [s] (``time.process_time``): the
        client, the scheduler of a local cluster and, for thread workers, the
        workers with their chunks.
    worker_cpu_s : tuple of float
        CPU time of each worker process over the map [s] (empty when the
        workers are threads of this process, or without Dask): the chunks plus
        the worker's event loop and communication.
    nanny_cpu_s : tuple of float
        CPU time over the map of each distinct parent process of the worker
        processes other than this one [s] (the nanny of a worker of a real
        cluster; empty for a local cluster, whose nannies run in this process
        and are counted in ``client_cpu_s``).
    """

    cpu_s: tuple[float, ...]
    wall_s: tuple[float, ...]
    map_s: float = 0.0
    client_cpu_s: float = 0.0
    worker_cpu_s: tuple[float, ...] = ()
    nanny_cpu_s: tuple[float, ...] = ()


def timed_call(func: Callable[..., Any], chunk: Any, *args: Any) -> tuple[float, float, Any]:
    """``(cpu_s, wall_s, func(chunk, *args))`` measured in the thread that runs it.

    Parameters
    ----------
    func : Callable[..., Any]
        The function each chunk runs, ``func(chunk, args)``.
    chunk : array_like
        The chunk.
    *args
        Shared arguments of every chunk.
    """
    c0, w0 = time.thread_time(), time.perf_counter()
    out = func(chunk, *args)
    return time.thread_time() - c0, time.perf_counter() - w0, out


def process_cpu() -> tuple[int, float, int, float]:
    """``(pid, CPU time of this process [s], parent pid, CPU time of the parent [s])``.

    Run in a worker (``client.run``) to account a map's CPU per process; the
    parent's time is nan when it cannot be read (``psutil``, a dependency of
    ``distributed``, reads it).
    """
    parent = float("nan")
    try:
        import psutil

        t = psutil.Process(os.getppid()).cpu_times()
        parent = t.user + t.system
    except Exception:  # psutil missing, or the parent gone / not readable (psutil.Error)
        pass
    return os.getpid(), time.process_time(), os.getppid(), parent


def _worker_cpu(client: Any) -> dict[str, tuple[int, float, int, float]]:
    """:func:`process_cpu` of every worker that is not this process, by worker address."""
    here = os.getpid()
    return {k: v for k, v in client.run(process_cpu).items() if v[0] != here}


def _cpu_deltas(before: dict[str, tuple[int, float, int, float]],
                after: dict[str, tuple[int, float, int, float]],
                ) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """CPU over the map [s] of each worker process, and of each distinct parent process.

    A parent that is this process (a local cluster's nannies run in it) is not
    listed: its time is already in ``client_cpu_s``.
    """
    keys = [k for k in before if k in after and after[k][0] == before[k][0]]
    workers = tuple(after[k][1] - before[k][1] for k in keys)
    parents: dict[int, float] = {}
    for k in keys:
        if before[k][2] != os.getpid() and after[k][2] == before[k][2]:
            parents[before[k][2]] = after[k][3] - before[k][3]
    return workers, tuple(parents.values())


class WorkersDied(HCTError, RuntimeError):
    """Every Dask worker of the cluster died or left while a study was mapped (no result)."""


#: How long a map waits with no worker at all before it says that the workers died [s].
NO_WORKER_GRACE_S = 20.0


def _worker_count(client: Any) -> int | None:
    """The workers the scheduler knows of now; None when the scheduler does not answer."""
    try:
        return len(client.scheduler_info().get("workers", {}))
    except Exception:  # the scheduler itself is gone or busy: not this function's to say
        return None


def _no_worker_soon(client: Any, wait_s: float) -> bool:
    """Whether the scheduler has no worker now or within ``wait_s`` [s].

    A broken connection to a dying worker ("Stream is closed") may come
    before the scheduler has noticed that the worker is gone.
    """
    deadline = time.monotonic() + wait_s
    while True:
        if _worker_count(client) == 0:
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.25)


def _workers_died(client: Any, done: int, total: int, broken: str = "") -> WorkersDied:
    """The one line for a map whose workers are gone (``broken``: the connection that broke)."""
    address = getattr(getattr(client, "scheduler", None), "address", None) or "the scheduler"
    what = (f"a Dask worker died or left (its connection broke: {broken})" if broken
            else "the Dask workers died or left")
    return WorkersDied(
        f"{what} ({f'{done} of {total} chunks were done; ' if total else 'before the map; '}"
        "nothing was written): start workers "
        f"again (dask worker {address}) and rerun, or give --scheduler local to run on this "
        "machine")


def _watch_workers(client: Any, futures: list[Any], state: dict[str, Any]) -> Any:
    """A daemon thread that cancels ``futures`` once no worker has been seen for the grace time.

    Dask waits forever for a worker to come back; ``state["stopped"]`` ends the
    thread, ``state["dead"]`` says that it cancelled.
    """
    import threading

    def watch() -> None:
        alone_since = None
        while not state["stopped"]:
            n = _worker_count(client)
            now = time.monotonic()
            if n == 0:
                alone_since = now if alone_since is None else alone_since
                if now - alone_since >= NO_WORKER_GRACE_S:
                    state["dead"] = True
                    try:
                        client.cancel(futures)
                    except Exception:  # the map fails on its own then
                        pass
                    return
            else:
                alone_since = None
            state["wake"].wait(min(1.0, NO_WORKER_GRACE_S / 4))

    state["wake"] = threading.Event()
    thread = threading.Thread(target=watch, name="hctctrl-worker-watch", daemon=True)
    thread.start()
    return thread


def run_on_workers(client: Any, func: Callable[..., Any], *args: Any) -> Any:
    """``client.run(func, *args)`` on every worker, with a worker that dies said as such.

    Parameters
    ----------
    client : distributed.Client
        The Dask client.
    func : Callable[..., Any]
        Run once on each worker (e.g. to import and compile before the map).
    *args
        Its arguments.
    """
    distributed = require_dask()
    try:
        return client.run(func, *args)
    except Exception as exc:
        if isinstance(exc, distributed.KilledWorker) or _no_worker_soon(client, wait_s=0.0):
            raise _workers_died(client, 0, 0) from None
        if isinstance(exc, OSError):  # a worker killed mid-call, still listed by the scheduler
            raise _workers_died(client, 0, 0, " ".join(str(exc).split())) from None
        raise


def map_chunks(
    client: Any, func: Callable[..., Any], chunks: Sequence[Any], *args: Any,
    done: Callable[[int, Any], None],
) -> MapTimes:
    """Call ``func(chunk, *args)`` for every chunk; ``done(index, result)`` as each finishes.

    With ``client=None`` the chunks run here, in order; otherwise on the
    cluster (``client.map``, results gathered as they complete). The shared
    ``args`` are sent to every worker once (``client.scatter(broadcast=True)``)
    and the tasks refer to them, instead of carrying a pickled copy each.
    Returns the CPU and wall time of every chunk in its worker, the map's wall
    time and the CPU time of this process and of the worker processes over it.

    Parameters
    ----------
    client : array_like
        The Dask client (None: synchronous, in this process).
    func : Callable[..., Any]
        The function each chunk runs, ``func(chunk, args)``.
    chunks : Sequence[Any]
        The chunks.
    *args
        Shared arguments of every chunk.
    done : Callable[[int, Any], None]
        ``done(chunk, result)`` as each chunk finishes; None: none.
    """
    cpu, wall = [0.0] * len(chunks), [0.0] * len(chunks)

    def record(i: int, timed: tuple[float, float, Any]) -> None:
        cpu[i], wall[i] = timed[0], timed[1]
        done(i, timed[2])

    if client is None:
        c0, w0 = time.process_time(), time.perf_counter()
        for i, c in enumerate(chunks):
            record(i, timed_call(func, c, *args))
        return MapTimes(tuple(cpu), tuple(wall), time.perf_counter() - w0,
                        time.process_time() - c0)
    distributed = require_dask()
    before = _worker_cpu(client)
    c0, w0 = time.process_time(), time.perf_counter()
    n = len(chunks)
    finished = 0
    state: dict[str, Any] = {"stopped": False, "dead": False}
    watch = None
    try:
        shared = [client.scatter(a, broadcast=True, hash=False) for a in args]
        futures = client.map(timed_call, [func] * n, list(chunks), *[[a] * n for a in shared],
                             pure=False)
        watch = _watch_workers(client, futures, state)
        index = {f.key: i for i, f in enumerate(futures)}
        for fut, timed in distributed.as_completed(futures, with_results=True):
            record(index[fut.key], timed)  # fetched by the client's event loop as each finished
            finished += 1
            fut.release()
    except Exception as exc:
        # Dask's own words for it are "No valid workers found", "Address removed",
        # "Connection reset by peer" or a KilledWorker after a page of tracebacks
        if state["dead"] or isinstance(exc, distributed.KilledWorker) or \
                _no_worker_soon(client, wait_s=5.0 if isinstance(exc, OSError) else 0.0):
            raise _workers_died(client, finished, n) from None
        if isinstance(exc, OSError):  # a worker killed mid-transfer, still listed by the scheduler
            raise _workers_died(client, finished, n, " ".join(str(exc).split())) from None
        raise
    finally:
        state["stopped"] = True
        if watch is not None:
            state["wake"].set()
    map_s, client_cpu = time.perf_counter() - w0, time.process_time() - c0
    after = _worker_cpu(client)
    return MapTimes(tuple(cpu), tuple(wall), map_s, client_cpu, *_cpu_deltas(before, after))
