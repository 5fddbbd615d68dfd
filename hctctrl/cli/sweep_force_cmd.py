"""``hctctrl sweep-force``: raise the task force step by step on both systems (closed loop).

Writes ``sweep.csv`` and ``sweep.parquet`` (one row per run: force_N, system,
sustained, force_rms_error_N, alpha_M_predicted_N...), ``sweep_systems.parquet``
and ``sweep.json`` (largest sustained force per system and the prediction) and
``sweep.png`` into ``--out``, as a set; the runs are made where ``--scheduler``
says (:mod:`hctctrl.cli._batch`). Each finished run is
kept in ``sweep.partial.jsonl`` as it completes (:mod:`hctctrl.cli._journal`):
Ctrl-C keeps them, ``--resume DIR`` makes the rest.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from hctctrl.cli import EXIT_INTERRUPTED
from hctctrl.cli._arg_types import MAX_FORCE, int_in
from hctctrl.cli._batch import (
    add_batch_engine_args,
    batch_engine,
    batch_workers_arg,
    parquet_tables,
    require_batch_engine,
)
from hctctrl.cli._batch_args import (
    add_batch_args,
    batch_defaults,
    batch_supervisor,
    study_scheduler,
)
from hctctrl.cli._journal import interrupted_message, open_journal
from hctctrl.cli._outputs import EXIT_DIVERGED, write_result_set
from hctctrl.cli._systems import add_model_args, run_length, system_with_cables

#: The options that define a sweep's rows (kept in its journal, taken by --resume).
SETTINGS = ("model", "file", "forces", "refine", "seed", "duration", "perturb",
            "no_supervisor")


def force_range(text: str) -> list[float]:
    """An argparse type: ``START:STOP:STEP`` [N], inclusive, all > 0.

    Parameters
    ----------
    text : str
        ``START:STOP:STEP`` [N].
    """
    try:
        a, b, c = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give START:STOP:STEP in newtons, "
                                         "e.g. 50:1000:50") from None
    if not all(np.isfinite([a, b, c])) or a <= 0 or c <= 0 or b < a or b > MAX_FORCE:
        raise argparse.ArgumentTypeError(f"{text!r}: need 0 < START <= STOP <= {MAX_FORCE:g} N "
                                         "and STEP > 0, all finite")
    n = int(np.floor((b - a) / c + 1e-9)) + 1
    if n > 200:
        raise argparse.ArgumentTypeError(f"{text!r} gives {n} forces; at most 200")
    return [float(a + i * c) for i in range(n)]


def cmd_sweep_force(args: argparse.Namespace) -> int:
    """Run the sweep (see :mod:`hctctrl.sim.sweep`).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from hctctrl.sim.truth import parse_perturbations

    run_length(args)  # the option checks before the imports and the system
    parse_perturbations(args.perturb)
    scheduler = study_scheduler(args)
    batch_workers_arg(args)  # --jobs, deprecated, is --workers
    journal = open_journal(args, "sweep-force", "sweep", SETTINGS)
    run_length(args)  # the settings of a resumed sweep too
    perturb = parse_perturbations(args.perturb)
    from hctctrl.sim.batch import write_parquet
    from hctctrl.sim.config import SimConfig
    from hctctrl.sim.sweep import (
        CRITERION,
        MATCH_TOLERANCE,
        MAX_INFEASIBLE_SHARE,
        largest_sustained,
        run_sweep,
        sweep_figure,
        write_sweep_csv,
    )

    system = system_with_cables(args, "sweep-force", planar=True)
    require_batch_engine(scheduler, args.workers)
    base = SimConfig(truth="perturbed", actuator_model="real", sensor_model="navigation",
                     duration=args.duration, perturb=perturb, seed=args.seed,
                     supervisor=batch_supervisor(args))
    total, settle, lap = base.total_time(), base.settle_time(), base.task.period
    if total < settle + lap:  # a force is sustained over one lap after settling
        where = (f"ends before the {settle:g} s settling time" if total <= settle else
                 f"leaves {total - settle:g} s after the {settle:g} s settling time")
        print(f"note: each run ({total:g} s) {where}, less than a lap ({lap:g} s), so no force "
              f"can count as sustained; give --duration of at least {settle + lap:g} s (or "
              "leave it out)", file=sys.stderr)
    most = 2 * (len(args.forces) + args.refine)  # the grid, then at most one bisection a step
    try:
        with batch_engine("sweep-force", args, scheduler, most - len(journal.rows),
                          base.total_time(), journal.rows, at_most=True) as (client, bar):
            rows = run_sweep(system, args.forces, base, client, bar, args.refine,
                             done=journal.rows, on_row=journal)
        best = largest_sustained(rows)
        written = write_result_set(
            Path(args.out), "sweep", lambda p: write_sweep_csv(p, rows),
            None if args.no_figures else (lambda p: sweep_figure(p, rows)),
            {"systems": best, "forces_N": args.forces, "refine": args.refine, "seed": args.seed,
             "criterion": CRITERION, "match_tolerance": MATCH_TOLERANCE,
             "max_infeasible_share": MAX_INFEASIBLE_SHARE, "perturb": dict(base.perturb),
             "supervisor": base.supervisor is not None,
             "tables": {"sweep.parquet": "one row per run",
                        "sweep_systems.parquet": "one row per system: largest sustained "
                        "force, first failure, the predictions"}},
            tables=parquet_tables([
                ("sweep.parquet", lambda p: write_parquet(p, rows)),
                ("sweep_systems.parquet", lambda p: write_parquet(
                    p, [{"system": k, **v} for k, v in best.items()]))]))
    except KeyboardInterrupt:
        print(interrupted_message("sweep-force", journal, None), file=sys.stderr)
        return EXIT_INTERRUPTED
    journal.remove()
    for label, b in best.items():
        top, fail = b["largest_sustained_N"], b["first_failure_N"]
        why = "" if fail is None else f" (first failure {fail:g} N: {b['first_failure_reason']})"
        line = (f"{label:>10s}: largest sustained "
                f"{'none of the forces' if top is None else f'{top:g} N'}{why}")
        if top is not None:
            parts = []
            for name in ("nominal_static", "truth_static", "truth_dynamic", "planned"):
                pred, match = b[f"alpha_M_{name}_N"], b[f"match_{name}"]
                parts.append(f"{name} {'n/a' if pred is None else f'{pred:.0f} N'}"
                             f"{'' if match is None else f' ({100 * match:+.0f} %)'}")
            line += "; smallest alpha_M along its executed path: " + ", ".join(parts)
        print(line)
        if b["max_pitch_rad"] is not None:
            print(f"{'':>10s}  largest |pitch| {b['max_pitch_rad']:.3g} rad ({label} at "
                  f"{b['max_pitch_force_N']:g} N)"
                  + ("" if b.get("max_depth_excursion_m") is None else
                     f", largest depth excursion {b['max_depth_excursion_m']:.3g} m")
                  + ("" if b.get("min_clearance_m") is None else
                     f", smallest link-hull clearance {b['min_clearance_m']:.3g} m"))
    print("wrote " + ", ".join(str(w) for w in written))
    bad = unexpected_divergences(rows)
    if bad:
        print(f"hctctrl sweep-force: {len(bad)} runs diverged at a force their force set "
              "allows (F <= alpha_M predicted): "
              + ", ".join(f"{r['system']} at {r['force_N']:g} N" for r in bad)
              + f"; the outputs are written; exit status {EXIT_DIVERGED}", file=sys.stderr)
        return EXIT_DIVERGED
    return 0


def unexpected_divergences(rows: list[dict]) -> list[dict]:
    """The rows that diverged at a force within the predicted capability.

    A sweep raises the force past what each system can hold, so a run above
    its predicted ``alpha_M`` failing (even diverging) is what the sweep is
    there to find. A divergence at ``F <= alpha_M`` is not: the force set
    says the task is feasible there, so the loop itself failed.

    Parameters
    ----------
    rows : list of dict
        Rows of :func:`hctctrl.sim.sweep.run_sweep` (``force_N``, ``status``,
        ``alpha_M_predicted_N`` [N]).

    Returns
    -------
    list of dict
        Those rows, in order.
    """
    return [r for r in rows if r["status"] != "completed"
            and r["alpha_M_predicted_N"] is not None
            and r["force_N"] <= r["alpha_M_predicted_N"]]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``sweep-force`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    p = sub.add_parser("sweep-force", help="largest force each system sustains (closed loop)",
                       description="Raise the task force step by step on the system and its "
                       "cable-free version, then bisect each system's limit; write sweep.csv, "
                       "sweep.parquet, sweep_systems.parquet, sweep.json, sweep.png. Each "
                       "finished run is kept as it completes "
                       "(sweep.partial.jsonl); after Ctrl-C, --resume DIR makes the rest. "
                       "Runs above a system's predicted capability "
                       "alpha_M are expected to fail, even to diverge. Exit status: 0, or "
                       f"{EXIT_DIVERGED} if a run diverged at a force its force set allows "
                       "(F <= alpha_M predicted; the outputs are written), 2 a bad option, 130 "
                       "interrupted.")
    add_model_args(p)
    add_batch_args(p)
    add_batch_engine_args(p)
    p.add_argument("--forces", type=force_range, default="50:1000:50",
                   metavar="START:STOP:STEP", help="task forces [N]")
    p.add_argument("--refine", type=int_in(0, 10), default=3, metavar="N",
                   help="bisection steps between each system's largest sustained force and "
                   "its first failure (default 3: the step / 8)")
    p.set_defaults(func=cmd_sweep_force, batch_defaults=batch_defaults(p, SETTINGS))
