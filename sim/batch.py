"""A batch of closed-loop runs (campaign, force sweep) on the studies' engine, and its tables.

The runs go where the workspace and design studies' chunks go
(:mod:`hctctrl.studies.engine`): into this process (``client=None``, the
single-process reference), a local Dask cluster of worker processes or
threads, or the scheduler of a running cluster (``tcp://host:8786``). Each
run is one task; its summary comes back as it finishes, in the order they
finish, and the caller keeps it (a journal on disk) before the next one is
handled.

A local cluster is started with SIGINT blocked (:func:`batch_client`): its
worker processes inherit the block, so Ctrl-C in a terminal (sent to the
whole process group) or ``timeout -s INT`` reaches this process only, which
cancels the runs not yet made and closes the cluster, rather than each worker
dying on its own with a traceback.

The rows of a batch are written as Parquet (:func:`write_parquet`, the
``scale`` extra's pyarrow) besides the CSV.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from hctctrl.exceptions import HCTError, SimulationError
from hctctrl.model.description import SystemDescription
from hctctrl.sim.config import SimConfig

#: One run: ``(description, label, config)``; ``label`` ``hct`` or ``cable_free``.
Task = tuple[SystemDescription, str, SimConfig]
#: ``worker(desc, label, config) -> summary``: a module-level function (workers import it).
Worker = Callable[[SystemDescription, str, SimConfig], dict[str, Any]]
#: Called with ``(label, config, summary)`` of each run as it finishes.
OnDone = Callable[[str, SimConfig, dict[str, Any]], Any]

#: The schedulers of a batch: the studies' (:data:`hctctrl.studies.engine.SCHEDULERS`).
#: ``processes`` is the default: a run is mostly Python, so worker threads share one core.
DEFAULT_SCHEDULER = "processes"


def uses_engine(scheduler: str, workers: int | None) -> bool:
    """Whether ``scheduler`` with ``workers`` needs a Dask client (False: this process).

    ``synchronous`` runs here; so does ``processes`` with one worker (a
    cluster of one process would only add its start-up).

    Parameters
    ----------
    scheduler : str
        ``local``, ``processes``, ``synchronous`` or a scheduler address.
    workers : int or None
        Workers of a local cluster (None: the number of cores).
    """
    return not (scheduler == "synchronous" or (scheduler == "processes" and workers == 1))


@contextlib.contextmanager
def batch_client(scheduler: str = DEFAULT_SCHEDULER, workers: int | None = 1,
                 ) -> Iterator[Any]:
    """The Dask client of a batch (None: the runs are made in this process), closed on exit.

    The cluster is started and closed with SIGINT blocked (module notes): its
    worker processes never see a Ctrl-C, and one pressed meanwhile arrives
    when the start or the close is over.

    Parameters
    ----------
    scheduler : str
        ``local`` (threads), ``processes``, ``synchronous`` or a scheduler
        address (:func:`hctctrl.studies.engine.client_for`).
    workers : int or None
        Workers of a local cluster (None: the number of cores; ``processes``
        with 1: this process, :func:`uses_engine`).

    Raises
    ------
    HCTError
        For a scheduler that does not answer (the engine's message).
    """
    if not uses_engine(scheduler, workers):
        yield None
        return
    from hctctrl.studies.engine import client_for

    with client_for(scheduler, workers) as client:  # started and closed with SIGINT blocked
        yield client


def batch_workers(client: Any) -> int:
    """Runs made at the same time by ``client``'s cluster (1 without a client).

    Parameters
    ----------
    client : distributed.Client or None
        The client of :func:`batch_client`.
    """
    from hctctrl.studies.engine import worker_threads

    return worker_threads(client)


def run_many(tasks: Sequence[Task], worker: Worker, client: Any = None,
             progress: Callable[[int], Any] | None = None, on_done: OnDone | None = None,
             ) -> list[tuple[str, SimConfig, dict[str, Any]]]:
    """``(label, config, summary)`` of every task, in the order they finish.

    Without a client the runs are made here, one after the other; with one,
    each run is a task of the cluster (the description is sent to every
    worker once), submitted in order (Dask starts the earlier ones first).
    Ctrl-C, or an error, cancels the runs not yet made.

    Parameters
    ----------
    tasks : Sequence[Task]
        ``(description, label, config)`` of each run.
    worker : Worker
        ``worker(desc, label, config) -> summary``, a module-level function
        (a worker process imports it), e.g. :func:`hctctrl.sim.campaign.run_summary`.
    client : distributed.Client or None, optional
        The client of :func:`batch_client`; None: in this process.
    progress : Callable[[int], Any] or None, optional
        ``progress(1)`` after each run; None: none.
    on_done : OnDone or None, optional
        ``on_done(label, config, summary)`` in this process as each run
        finishes (e.g. to keep it on disk), before the next is handled.

    Raises
    ------
    SimulationError
        When the cluster lost the workers running a run (Dask gave up on it),
        saying so; the runs kept by ``on_done`` so far stay kept.
    """
    out: list[tuple[str, SimConfig, dict[str, Any]]] = []

    def finished(label: str, config: SimConfig, summary: dict[str, Any]) -> None:
        out.append((label, config, summary))
        if on_done is not None:
            on_done(label, config, summary)
        if progress is not None:
            progress(1)

    if client is None:
        for t in tasks:
            finished(t[1], t[2], worker(*t))
        return out
    if not tasks:
        return out
    import distributed

    descs = {id(t[0]): t[0] for t in tasks}
    shared = {k: client.scatter(d, broadcast=True, hash=False) for k, d in descs.items()}
    futures = [client.submit(worker, shared[id(t[0])], t[1], t[2], pure=False) for t in tasks]
    index = {f.key: i for i, f in enumerate(futures)}
    try:
        for fut, summary in distributed.as_completed(futures, with_results=True):
            t = tasks[index[fut.key]]
            finished(t[1], t[2], summary)
            fut.release()
    except distributed.KilledWorker as exc:
        raise SimulationError(
            f"the workers of the cluster died while making runs ({len(out)} of {len(tasks)} "
            f"finished): Dask gave up on a run after it lost the worker running it ({exc}); "
            "check the workers' memory and logs, then rerun (--resume keeps the finished "
            "runs)") from None
    finally:
        client.cancel([f for f in futures if not f.done()])
    return out


def write_parquet(path: Path, rows: Sequence[dict[str, Any]]) -> Path:
    """``rows`` (dicts) as one Parquet table: every key a column, None where a row lacks it.

    Parameters
    ----------
    path : pathlib.Path
        File to write.
    rows : Sequence[dict[str, Any]]
        One dict per row (numbers, bools, strings, None).

    Raises
    ------
    HCTError
        When pyarrow (the ``scale`` extra) is not installed, naming the extra.
    """
    pa, pq = require_pyarrow()
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    table = pa.table({k: [r.get(k) for r in rows] for k in keys})
    pq.write_table(table, path)
    return path


def require_pyarrow() -> tuple[Any, Any]:
    """``(pyarrow, pyarrow.parquet)``, or HCTError naming the extra to install."""
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        raise HCTError("writing the runs as Parquet needs pyarrow, which is not installed; "
                       "install the extra: pip install 'hctctrl[scale]' (or pip install "
                       "'pyarrow>=14')") from None
    return pyarrow, pyarrow.parquet
