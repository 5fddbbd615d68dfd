"""``hctctrl campaign``: many perturbed runs of the HCT system and its cable-free version.

Writes ``campaign.csv`` (one row per run and system: seed, system, the error
metrics, infeasible ticks, diverged, the drawn truth parameters),
``campaign.json`` (per system: median and p95 of each metric, divergences)
and ``campaign.png`` (the distributions) into ``--out``. Each finished run is
kept in ``campaign.partial.jsonl`` as it completes (:mod:`hctctrl.cli._journal`):
Ctrl-C keeps them, ``--resume DIR`` makes the rest.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from hctctrl.cli import EXIT_INTERRUPTED
from hctctrl.cli._arg_types import FORCE, int_in
from hctctrl.cli._batch_args import add_batch_args, batch_defaults
from hctctrl.cli._journal import estimate_line, interrupted_message, open_journal
from hctctrl.cli._outputs import (
    EXIT_DIVERGED,
    note_if_shorter_than_settling,
    progress_bar,
    write_result_set,
)
from hctctrl.cli._systems import add_model_args, run_length, system_with_cables

#: The task force of a campaign [N]: the paper's task, which both systems hold, so that the
#: campaign compares how well they hold it (simulate's demo presses 300 N, more than the
#: cable-free version can hold, to show that it cannot).
CAMPAIGN_FORCE = 150.0

#: The options that define a campaign's rows (kept in its journal, taken by --resume).
SETTINGS = ("model", "file", "runs", "seed", "duration", "plant", "force", "perturb")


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
    journal = open_journal(args, "campaign", "campaign", SETTINGS)
    run_length(args)  # the settings of a resumed campaign too
    perturb = parse_perturbations(args.perturb)
    from hctctrl.sim.campaign import (
        campaign_figure,
        run_campaign,
        summarize_campaign,
        write_campaign_csv,
    )
    from hctctrl.sim.config import SimConfig
    from hctctrl.sim.environment import ContactParams

    system = system_with_cables(args, "campaign", planar=True)
    if args.plant == "mujoco":
        from hctctrl.sim.plants.mujoco import import_mujoco

        import_mujoco()  # missing: one line saying what to install, before any run
    base = SimConfig(truth="perturbed", actuator_model="real", sensor_model="navigation",
                     duration=args.duration, perturb=perturb, plant=args.plant,
                     contact=ContactParams(force=args.force))
    note_if_shorter_than_settling(base.total_time(), base.settle_time())
    out = Path(args.out)
    total = 2 * args.runs
    todo = total - len(journal.rows)
    line = estimate_line("campaign", todo, base.total_time(), args.jobs, journal.rows)
    if line:
        print(line, file=sys.stderr)
    try:
        with progress_bar(todo, "campaign", not args.no_progress, unit="run") as bar:
            rows = run_campaign(system, args.runs, args.seed, base, args.jobs, bar,
                                done=journal.rows, on_row=journal)
    except KeyboardInterrupt:
        print(interrupted_message("campaign", journal, total), file=sys.stderr)
        return EXIT_INTERRUPTED
    stats = summarize_campaign(rows)
    try:
        written = write_result_set(
            out, "campaign", lambda p: write_campaign_csv(p, rows),
            None if args.no_figures else (lambda p: campaign_figure(p, rows)),
            {"systems": stats, "runs": args.runs, "first_seed": args.seed,
             "config": {"truth": "perturbed", "actuators": "real", "sensors": "navigation",
                        "plant": args.plant, "duration_s": base.total_time(),
                        "force_N": base.contact.force, "perturb": dict(base.perturb)}})
    except KeyboardInterrupt:
        print(interrupted_message("campaign", journal, total), file=sys.stderr)
        return EXIT_INTERRUPTED
    journal.remove()
    print(f"task: {base.contact.force:g} N on a {base.task.radius:g} m circle, "
          f"{base.total_time():g} s per run, plant {args.plant}")
    for label, st in stats.items():
        f, x = st["force_rms_error_N"], st["position_rms_error_m"]

        def fmt(v: float | None, spec: str) -> str:
            return "n/a" if v is None else format(v, spec)

        print(f"{label:>10s}: force RMS median {fmt(f['median'], '.3g')} N, p95 "
              f"{fmt(f['p95'], '.3g')} N; path RMS median {fmt(x['median'], '.3g')} m, p95 "
              f"{fmt(x['p95'], '.3g')} m; diverged {st['diverged']} of {st['runs']}")
        print(f"{'':>10s}  verdicts: " + ", ".join(f"{v} {n}" for v, n in st["verdicts"].items()))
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
                       "cable-free version; write campaign.csv, campaign.json, campaign.png. "
                       f"Exit status: 0 every run completed, {EXIT_DIVERGED} a run diverged "
                       "(the outputs are written and count the divergences), 2 a bad option, "
                       "130 interrupted.")
    add_model_args(p)
    # a run pair takes about 15 s of CPU: 10,000 seeds are already about two days on 2 cores
    p.add_argument("--runs", type=int_in(1, 10000), default=20, metavar="N",
                   help="number of seeds (each runs both systems)")
    add_batch_args(p)
    p.add_argument("--force", type=FORCE, default=CAMPAIGN_FORCE, metavar="N",
                   help="task force along s of every run [N] (default 150, the paper's task, "
                   "which both systems hold; simulate's demo presses 300 N on paper_planar, "
                   "more than the cable-free version can hold)")
    p.add_argument("--plant", choices=["lightweight", "mujoco"], default="lightweight",
                   help="plant of every run: lightweight (default) or mujoco (the [mujoco] extra)")
    p.set_defaults(func=cmd_campaign, batch_defaults=batch_defaults(p, SETTINGS))
