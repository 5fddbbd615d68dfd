"""Where the runs of a batch (``campaign``, ``sweep-force``) go: ``--scheduler``, ``--workers``.

The same engine and the same checks as the studies' (``workspace``,
``design``): ``--scheduler`` is checked by name before anything is built
(:func:`hctctrl.cli._batch_args.study_scheduler`), Dask is required after the
cheap checks when the runs need it, and the cluster is started only when the
runs begin (:func:`batch_engine`), which says how long the batch will take
before its first run and shows a progress bar over the runs. The Parquet
tables of the set need pyarrow; without it the set is written without them,
with a note (:func:`parquet_tables`).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from hctctrl.cli._arg_types import JOBS, WORKERS
from hctctrl.cli._batch_args import require_study_engine
from hctctrl.cli._journal import estimate_line
from hctctrl.cli._outputs import progress_bar

#: ``--scheduler`` of a batch when not given (:data:`hctctrl.sim.batch.DEFAULT_SCHEDULER`,
#: not imported here: the help is built without the simulator).
DEFAULT_SCHEDULER = "processes"


def add_batch_engine_args(p: argparse.ArgumentParser) -> None:
    """``--scheduler`` and ``--workers`` of a batch of runs.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("--scheduler", default=DEFAULT_SCHEDULER,
                   help="where the runs are made: processes (a local Dask cluster of --workers "
                   "worker processes; with --workers 1, this process), local (worker threads "
                   "of this process; a run is mostly Python, so threads share one core), "
                   "synchronous (this process, no Dask) or the address tcp://HOST:PORT of a "
                   "running Dask scheduler (its workers need hctctrl installed)")
    p.add_argument("--workers", type=WORKERS, default=None, metavar="N",
                   help="workers of a local cluster (processes or local; ignored for an "
                   "address; default 1)")
    p.add_argument("--jobs", type=JOBS, default=None, metavar="J",
                   help="deprecated: --workers J (J worker processes, as before)")


def batch_workers_arg(args: argparse.Namespace) -> int:
    """``--workers``, or the deprecated ``--jobs`` it replaces (with a note); 1 if neither.

    Parameters
    ----------
    args : argparse.Namespace
        With ``workers`` and ``jobs``; ``args.workers`` is set to the result.

    Raises
    ------
    ConfigurationError
        When both are given with different values.
    """
    from hctctrl.exceptions import ConfigurationError

    jobs, workers = getattr(args, "jobs", None), args.workers
    if jobs is not None:
        if workers is not None and workers != jobs:
            raise ConfigurationError(f"--jobs {jobs} and --workers {workers}: --jobs is the "
                                     "deprecated name of --workers; give --workers only")
        print(f"note: --jobs is deprecated; use --workers {jobs} (the same {jobs} worker "
              "processes)", file=sys.stderr)
        workers = jobs
    args.workers = 1 if workers is None else workers
    return args.workers


def require_batch_engine(scheduler: str, workers: int | None) -> None:
    """Dask, unless the runs are made in this process, or a line naming the extra.

    Parameters
    ----------
    scheduler : str
        The checked ``--scheduler``.
    workers : int or None
        ``--workers``.

    Raises
    ------
    EngineNotAvailable
        When Dask (the ``scale`` extra) is missing and the runs need it.
    """
    from hctctrl.sim.batch import uses_engine

    if uses_engine(scheduler, workers):
        require_study_engine(scheduler)


def parquet_tables(tables: Sequence[tuple[str, Callable[[Path], Path]]],
                   ) -> list[tuple[str, Callable[[Path], Path]]]:
    """``tables`` if pyarrow is installed; else none, with a note naming the extra.

    A batch without the ``scale`` extra still writes its CSV, JSON and figure.

    Parameters
    ----------
    tables : sequence of (str, callable)
        ``(file name, path -> path writer)`` of the Parquet tables of the set.
    """
    from hctctrl.exceptions import HCTError
    from hctctrl.sim.batch import require_pyarrow

    try:
        require_pyarrow()
    except HCTError:
        print("note: pyarrow is not installed, so " + ", ".join(n for n, _ in tables)
              + " are not written (the CSV holds the same rows); install the extra: "
              "pip install 'hctctrl[scale]'", file=sys.stderr)
        return []
    return list(tables)


def _load() -> float | None:
    """The machine's 1-minute load average (None where there is none)."""
    try:
        return os.getloadavg()[0]
    except (AttributeError, OSError):
        return None


@contextmanager
def batch_engine(command: str, args: argparse.Namespace, scheduler: str, n_runs: int,
                 simulated_s: float, done: Sequence[dict[str, Any]] = (), *,
                 at_most: bool = False) -> Iterator[tuple[Any, Callable[[int], None]]]:
    """``(client, progress)`` of a batch: the cluster up, the estimate said, the bar shown.

    Parameters
    ----------
    command : str
        The subcommand, in the estimate line.
    args : argparse.Namespace
        With ``workers`` and ``no_progress``.
    scheduler : str
        The checked ``--scheduler``.
    n_runs : int
        Runs still to make (the bar's total).
    simulated_s : float
        Simulated time of each run [s].
    done : sequence of dict
        Rows already made (a resumed batch; their speed makes the estimate).
    at_most : bool
        ``n_runs`` is an upper bound (a sweep stops bisecting early).
    """
    from hctctrl.sim.batch import batch_client, batch_workers

    with batch_client(scheduler, args.workers) as client:
        local = scheduler in ("processes", "local", "synchronous")  # the runs use this machine
        load = _load() if local else None
        line = estimate_line(command, n_runs, simulated_s, batch_workers(client), done,
                             load=load, cores=os.cpu_count())
        if line:
            print(line.replace(" runs ", " runs at most ", 1) if at_most else line,
                  file=sys.stderr)
        with progress_bar(n_runs, command, not args.no_progress, unit="run") as bar:
            yield client, bar
