"""``hctctrl campaign``: many perturbed runs of the HCT system and its cable-free version.

Writes ``campaign.csv`` and ``campaign.parquet`` (one row per run and system:
seed, system, task force, the error metrics, infeasible ticks, status,
verdict, the ``--perturb`` factors and the drawn truth parameters),
``campaign_systems.parquet`` and ``campaign.json`` (per system: median and p95
of each metric, divergences, verdict counts) and ``campaign.png`` (the
distributions) into ``--out``, as a set. The runs are made where
``--scheduler`` says (:mod:`hctctrl.cli._batch`). Each finished run is kept in
``campaign.partial.jsonl`` as it completes (:mod:`hctctrl.cli._journal`):
Ctrl-C keeps them, ``--resume DIR`` makes the rest.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from hctctrl.cli import EXIT_INTERRUPTED
from hctctrl.cli._arg_types import FORCE, float_in, int_in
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
from hctctrl.cli._journal import Journal, interrupted_message, open_journal
from hctctrl.cli._outputs import (
    EXIT_DIVERGED,
    note_if_shorter_than_settling,
    write_result_set,
)
from hctctrl.cli._systems import add_model_args, run_length, system_with_cables

if TYPE_CHECKING:
    from hctctrl.model.system import HCTSystem
    from hctctrl.sim.config import SimConfig

#: The task force of a campaign [N]: the paper's task, which both systems hold, so that the
#: campaign compares how well they hold it (simulate's demo presses 300 N, more than the
#: cable-free version can hold, to show that it cannot).
CAMPAIGN_FORCE = 150.0

#: ``--dispersion-scale``: the multiplier of the truth's standard deviations [-].
DISPERSION_SCALE = float_in(0.0, 10.0)

#: The options that define a campaign's rows (kept in its journal, taken by --resume).
SETTINGS = ("model", "file", "runs", "seed", "duration", "plant", "force", "perturb",
            "no_supervisor", "dispersion_scale")


def cmd_campaign(args: argparse.Namespace) -> int:
    """Run the campaign (see :mod:`hctctrl.sim.campaign`).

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
    journal = open_journal(args, "campaign", "campaign", SETTINGS)
    run_length(args)  # the settings of a resumed campaign too
    system = system_with_cables(args, "campaign", planar=True)
    if args.plant == "mujoco":
        from hctctrl.sim.plants.mujoco import import_mujoco

        import_mujoco()  # missing: one line saying what to install, before any run
    require_batch_engine(scheduler, args.workers)
    base = campaign_config(args)
    note_if_shorter_than_settling(base.total_time(), base.settle_time())
    total = 2 * args.runs
    try:
        rows = _run(args, system, base, scheduler, journal)
        stats, written = _write(args, rows, base)
    except KeyboardInterrupt:
        print(interrupted_message("campaign", journal, total), file=sys.stderr)
        return EXIT_INTERRUPTED
    journal.remove()
    return _report(args, base, rows, stats, written)


def campaign_config(args: argparse.Namespace) -> SimConfig:
    """The configuration of every run of the campaign (its seed is each run's).

    Parameters
    ----------
    args : argparse.Namespace
        With ``duration``, ``perturb``, ``plant``, ``force``, ``no_supervisor`` and
        ``dispersion_scale``.
    """
    from hctctrl.sim.config import SimConfig
    from hctctrl.sim.environment import ContactParams
    from hctctrl.sim.truth import Dispersion, parse_perturbations

    return SimConfig(dispersion=Dispersion().scaled(args.dispersion_scale),
                     truth="perturbed", actuator_model="real", sensor_model="navigation",
                     duration=args.duration, perturb=parse_perturbations(args.perturb),
                     plant=args.plant, contact=ContactParams(force=args.force),
                     supervisor=batch_supervisor(args))


def _run(args: argparse.Namespace, system: HCTSystem, base: SimConfig, scheduler: str,
         journal: Journal) -> list[dict]:
    """Every row: those of the journal, then each new run's, kept in the journal as it ends."""
    from hctctrl.sim import campaign

    todo = 2 * args.runs - len(journal.rows)
    with batch_engine("campaign", args, scheduler, todo, base.total_time(),
                      journal.rows) as (client, bar):
        return campaign.run_campaign(system, args.runs, args.seed, base, client, bar,
                                     done=journal.rows, on_row=journal)


def _write(args: argparse.Namespace, rows: list[dict], base: SimConfig,
           ) -> tuple[dict, list[Path]]:
    """The set: campaign.csv, the two Parquet tables, campaign.png, campaign.json (last)."""
    from hctctrl.sim.batch import write_parquet
    from hctctrl.sim.campaign import (
        campaign_figure,
        summarize_campaign,
        system_rows,
        write_campaign_csv,
    )

    stats = summarize_campaign(rows)
    written = write_result_set(
        Path(args.out), "campaign", lambda p: write_campaign_csv(p, rows),
        None if args.no_figures else (lambda p: campaign_figure(p, rows)),
        {"systems": stats, "runs": args.runs, "first_seed": args.seed,
         "config": {"truth": "perturbed", "actuators": "real", "sensors": "navigation",
                    "plant": args.plant, "duration_s": base.total_time(),
                    "force_N": base.contact.force, "perturb": dict(base.perturb),
                    "supervisor": base.supervisor is not None,
                    "dispersion_scale": args.dispersion_scale},
         "tables": {"campaign.parquet": "one row per run and system",
                    "campaign_systems.parquet": "one row per system: runs, divergences, "
                    "verdict counts, median and p95 of each metric"}},
        tables=parquet_tables([
            ("campaign.parquet", lambda p: write_parquet(p, rows)),
            ("campaign_systems.parquet", lambda p: write_parquet(p, system_rows(stats)))]))
    return stats, written


def _report(args: argparse.Namespace, base: SimConfig, rows: list[dict], stats: dict,
            written: list[Path]) -> int:
    """The console table of the campaign; its exit status."""
    print(f"task: {base.contact.force:g} N on a {base.task.radius:g} m circle, "
          f"{base.total_time():g} s per run, plant {args.plant}, supervisor "
          f"{'off' if base.supervisor is None else 'on'}")
    for label, st in stats.items():
        f, x = st["force_rms_error_N"], st["position_rms_error_m"]

        def fmt(v: float | None, spec: str) -> str:
            return "n/a" if v is None else format(v, spec)

        print(f"{label:>10s}: force RMS median {fmt(f['median'], '.3g')} N, p95 "
              f"{fmt(f['p95'], '.3g')} N; path RMS median {fmt(x['median'], '.3g')} m, p95 "
              f"{fmt(x['p95'], '.3g')} m; diverged {st['diverged']} of {st['runs']}")
        print(f"{'':>10s}  verdicts: " + ", ".join(f"{v} {n}" for v, n in st["verdicts"].items()))
        print(f"{'':>10s}  largest |pitch| {fmt(st['max_pitch_rad'], '.3g')} rad "
              f"({st['turned_over']} turned over), largest depth excursion "
              f"{fmt(st['max_depth_excursion_m'], '.3g')} m, smallest link-hull clearance "
              f"{fmt(st['min_clearance_m'], '.3g')} m ({st['arm_in_hull']} with the arm in "
              "the hull)")
    print("wrote " + ", ".join(str(w) for w in written))
    n_div = sum(st["diverged"] for st in stats.values())
    if n_div:
        print(f"hctctrl campaign: {n_div} of {len(rows)} runs diverged (see the status column "
              f"of campaign.csv); the outputs are written; exit status {EXIT_DIVERGED}",
              file=sys.stderr)
        return EXIT_DIVERGED
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``campaign`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    p = sub.add_parser("campaign", help="many perturbed runs of both systems (Monte Carlo)",
                       description="Run N perturbed-truth runs of the HCT system and of its "
                       "cable-free version; write campaign.csv, campaign.parquet, "
                       "campaign_systems.parquet, campaign.json, campaign.png. Each finished run "
                       "is kept as it completes (campaign.partial.jsonl); after Ctrl-C, "
                       "--resume DIR makes the rest. "
                       f"Exit status: 0 every run completed, {EXIT_DIVERGED} a run diverged "
                       "(the outputs are written and count the divergences), 2 a bad option, "
                       "130 interrupted.")
    add_model_args(p)
    # a run pair takes about 15 s of CPU: 10,000 seeds are already about two days on 2 cores
    p.add_argument("--runs", type=int_in(1, 10000), default=20, metavar="N",
                   help="number of seeds (each runs both systems)")
    add_batch_args(p)
    add_batch_engine_args(p)
    p.add_argument("--force", type=FORCE, default=CAMPAIGN_FORCE, metavar="N",
                   help="task force along s of every run [N] (default 150, the paper's task, "
                   "which both systems hold; simulate's demo presses 300 N on paper_planar, "
                   "more than the cable-free version can hold)")
    p.add_argument("--plant", choices=["lightweight", "mujoco"], default="lightweight",
                   help="plant of every run: lightweight (default) or mujoco (the [mujoco] extra)")
    p.add_argument("--dispersion-scale", type=DISPERSION_SCALE, default=1.0, metavar="K",
                   help="multiply every standard deviation of the truth's draw by K "
                   "(hctctrl.sim.truth.Dispersion; default 1, the documented ones; 2: twice "
                   "them, the clip stays at 3 sigma)")
    p.set_defaults(func=cmd_campaign, batch_defaults=batch_defaults(p, SETTINGS))
