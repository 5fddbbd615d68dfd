"""``hctctrl workspace``: the wrench-feasible workspace over a grid of poses, on Dask."""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from pathlib import Path
from typing import Any

from hctctrl.cli._arg_types import DIRECTION, FORCE, int_in
from hctctrl.cli._batch_args import add_study_args, require_study_engine, study_scheduler
from hctctrl.cli._outputs import commit_with_json, progress_bar, staging
from hctctrl.cli._systems import add_model_args, system_from_args, task_direction
from hctctrl.exceptions import HCTError

#: Largest grid [configurations per system]: about 80 times the default map (119,952 on
#: paper_planar); the results of every configuration are gathered in memory.
MAX_CONFIGURATIONS = 10_000_000


def _require_pyarrow() -> object:
    try:
        import pyarrow.parquet
    except ImportError:
        raise HCTError("writing the results needs pyarrow, which is not installed; install the "
                       "extra: pip install 'hctctrl[scale]' (or pip install 'pyarrow>=14')"
                       ) from None
    return pyarrow.parquet


def cmd_workspace(args: argparse.Namespace) -> int:
    """Evaluate the grid, write Parquet chunks, workspace.json and the figures (as a set).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from hctctrl.studies.workspace import parse_grid

    # the cheap checks first (names, the grid spec, the system and the direction), then
    # the imports of what is missing (pyarrow, Dask), then the cluster
    scheduler = study_scheduler(args)
    grid = parse_grid(args.grid)
    system = system_from_args(args)
    cells = grid.size(system)
    if cells > MAX_CONFIGURATIONS:
        raise HCTError(f"--grid {args.grid!r} is {cells:.3g} configurations per system, more "
                       f"than {MAX_CONFIGURATIONS:.0e} (hours of work and more memory than the "
                       "map's results fit in); give fewer values per axis")
    direction = task_direction(args, system)
    pq = _require_pyarrow()
    require_study_engine(scheduler)
    # everything is staged, then moved into place with Ctrl-C held back: an interrupted
    # or failed run leaves the previous set (points/ and workspace.json agree)
    with staging(args.out) as stage:
        return _workspace(args, system, grid, direction, scheduler, pq, args.out, stage)


def _workspace(args: argparse.Namespace, system: Any, grid: Any, direction: list[float],
               scheduler: str, pq: Any, out: Path, stage: Path) -> int:
    """The run of :func:`cmd_workspace`, staged in ``stage``, then committed to ``out``."""
    import numpy as np
    import pyarrow as pa

    from hctctrl.studies.figures import alpha_map_figure, fit_region_figure
    from hctctrl.studies.workspace import run_workspace

    points = stage / "points"
    points.mkdir()
    n_chunks = 0
    t0 = time.perf_counter()
    with contextlib.ExitStack() as bars:
        update: list[Any] = []

        def plan(chunks: list) -> None:  # once the scheduler answered: a refusal stays alone
            nonlocal n_chunks
            n_chunks = len(chunks)
            print(f"hctctrl workspace: {grid.size(system):,} configurations x 2 systems (HCT, "
                  f"cable-free) in {n_chunks} chunks, scheduler {scheduler}", file=sys.stderr)
            update.append(bars.enter_context(
                progress_bar(n_chunks, "chunks", enable=not args.no_progress, unit="chunk")))

        def write(chunk: object, cols: dict) -> None:
            table = pa.table({k: np.asarray(v) for k, v in cols.items()})
            pq.write_table(table, points / f"chunk-{chunk.index:05d}.parquet")  # type: ignore[attr-defined]
            update[0](1)

        result = run_workspace(system, grid, direction, args.task, scheduler, args.workers,
                               args.chunk, on_chunk=write, on_plan=plan)
    wall = time.perf_counter() - t0
    summary = dict(result.summary)
    summary["wall_time_s"] = wall
    summary["data"] = "points/chunk-*.parquet (one Parquet file per chunk; open the directory "
    summary["data"] += "with pyarrow.dataset, pandas.read_parquet or DuckDB)"
    figs = [alpha_map_figure(stage / "workspace_alpha_max.png", result, args.task).name,
            fit_region_figure(stage / "workspace_fit.png", result, args.task).name]
    summary["figures"] = figs
    commit_with_json(stage, out, ["points", *figs], "workspace.json", summary)
    share = summary["share_task_fits"]
    q = summary["alpha_max_quantiles_N"]

    def median(label: str) -> str:  # None where F_e is empty at every configuration
        v = q[label]["p50"]
        return "none (F_e empty everywhere)" if v is None else f"{v:.1f} N"

    print(f"{summary['points_evaluated']:,} configurations per system in {wall:.1f} s; task "
          f"{args.task:g} N fits at {share['hct']:.1%} (HCT) / {share['cable_free']:.1%} "
          f"(cable-free) of them; median alpha_M {median('hct')} / {median('cable_free')}")
    for note in summary["notes"]:  # flat or empty force sets, said as such
        print(note)
    print(f"wrote {out}/workspace.json, {out}/points/ ({n_chunks} Parquet files), "
          + ", ".join(f"{out}/{f}" for f in figs))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``workspace`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    from hctctrl.studies.workspace import CHUNK_TARGET, CHUNKS_PER_WORKER, DEFAULT_GRID

    p = sub.add_parser(
        "workspace", help="wrench-feasible workspace map over vehicle poses (Dask)",
        description="alpha_min/alpha_max (eq. 18) along --direction and the margin of the task "
        "force at every configuration of a grid over the vehicle's x along the span, depth, "
        "pitch and the arm's joint angles, with cables and cable-free, on Dask (pip install "
        "'hctctrl[scale]'). Writes points/chunk-*.parquet, workspace.json and two figures.",
    )
    add_model_args(p)
    add_study_args(p)
    p.add_argument("--grid", default=DEFAULT_GRID,
                   help="x=LO:HI:N,depth=LO:HI:N,pitch=LO:HI:N,arm=LO:HI:N|fixed [m, m, rad, "
                   "rad]; arm values apply to every joint (their product is gridded); omitted "
                   f"axes take the default's (default: {DEFAULT_GRID}, 119,952 configurations "
                   "on paper_planar)")
    p.add_argument("--direction", type=DIRECTION, nargs="+", default=None,
                   help="direction s of the task force (default up: 0 -1 planar, 0 0 -1 "
                   "spatial; z points down)")
    p.add_argument("--task", type=FORCE, default=150.0,
                   help="task force along s [N] (the simulator's contact force)")
    # a chunk's arrays are built at once by one worker: a million configurations is
    # already hundreds of MB, and more gives no speed (see CHUNK_TARGET for the default)
    p.add_argument("--chunk", type=int_in(1, 1_000_000), default=CHUNK_TARGET,
                   help="largest chunk [configurations; whole x-depth cells]; the chunks are "
                   f"equal, at least {CHUNKS_PER_WORKER} per worker and their number a "
                   f"multiple of the workers (default {CHUNK_TARGET})")
    p.set_defaults(func=cmd_workspace)
