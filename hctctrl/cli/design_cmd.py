"""``hctctrl design``: search a study file's design variables for the best worst-case alpha_M."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from hctctrl.cli._batch_args import add_study_args, require_study_engine, study_scheduler
from hctctrl.cli._outputs import commit_with_json, progress_bar, staging
from hctctrl.cli._systems import add_model_args, system_from_args


def _study_path(text: str) -> Path:
    """An argparse type: a study file, or the name of a shipped one (``paper_anchors``)."""
    from hctctrl.studies.design_study import builtin_study

    p = Path(text)
    if p.is_file():
        return p
    if "/" not in text and not text.endswith(".toml") and builtin_study(text).is_file():
        return builtin_study(text)
    raise argparse.ArgumentTypeError(f"{text!r} is not a study file; give a .toml study (e.g. "
                                     "hctctrl/data/studies/paper_anchors.toml) or the name of "
                                     "a shipped one (paper_anchors, bluerov2_tethers)")


def cmd_design(args: argparse.Namespace) -> int:
    """Run the study, write best.toml, designs.csv, the landscape figure and design.json (a set).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from hctctrl.model.toml_io import write_description
    from hctctrl.studies.design import run_design
    from hctctrl.studies.design_report import design_landscape_figure, write_designs_csv
    from hctctrl.studies.design_study import read_study

    scheduler = study_scheduler(args)
    base = None
    if args.model is not None or args.file is not None:  # in place of the study's model
        base = system_from_args(args).description
    study = read_study(args.study, base)  # the file's problems before Dask is imported
    require_study_engine(scheduler)
    out: Path = args.out
    grid = 1
    for v in study.variables:
        grid *= v.steps
    print(f"hctctrl design: study {study.name!r} on {study.base.name}, "
          f"{len(study.variables)} variables, {grid} designs per round x {study.refine + 1} "
          f"round(s), scheduler {scheduler}", file=sys.stderr)
    t0 = time.perf_counter()
    with progress_bar(grid * (study.refine + 1) + 1, "designs",
                      enable=not args.no_progress, unit="design") as update:
        result = run_design(study, scheduler, args.workers,
                            on_round=lambda r, n: update(n) if r is None else None)
    wall = time.perf_counter() - t0
    summary = dict(result.summary)
    summary["wall_time_s"] = wall
    # staged, then moved into place with Ctrl-C held back (design.json last): an
    # interrupted or failed write leaves the previous set, never a new best.toml beside
    # the old design.json
    with staging(out) as stage:
        written = [write_description(result.best_description(study), stage / "best.toml").name,
                   write_designs_csv(stage / "designs.csv", study, result).name]
        try:
            written.append(design_landscape_figure(stage / "design_landscape.png", study,
                                                   result).name)
        except ImportError as exc:
            print(f"note: no figure ({exc})", file=sys.stderr)
        summary["outputs"] = written + ["design.json"]
        commit_with_json(stage, out, written, "design.json", summary)
    best = out / "best.toml"
    b, s = summary["base"], summary["best"]

    def line(label: str, entry: dict) -> str:
        vals = ", ".join(f"{k} = {v:.4g}" for k, v in entry["values"].items())
        value = entry["worst_case_alpha_max_N"]
        post = entry["posture"]
        joints = (f", joints {', '.join(f'{j:.3g}' for j in post['joints_rad'])} rad"
                  if post and post["joints_rad"] else "")  # a system without an arm: none
        where = f" at pitch {post['pitch_rad']:.3g} rad{joints}" if post else ""
        return (f"  {label}: worst-case alpha_M {'none' if value is None else f'{value:.1f} N'}"
                f" ({vals}){where}")

    print(f"{summary['designs_evaluated']} designs ({summary['configurations_evaluated']:,} "
          f"configurations) in {wall:.1f} s; objective: {summary['objective']}")
    if b is not None:
        print(line("base", b))
    print(line("best", s))
    if summary["improvement_N"] is not None:
        print(f"  improvement over the base: {summary['improvement_N']:+.1f} N")
    print(f"wrote {', '.join(str(out / f) for f in summary['outputs'])}; simulate the best: "
          f"hctctrl simulate --file {best} --out DIR")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``design`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    p = sub.add_parser(
        "design", help="search a study's design variables for the best worst-case alpha_M",
        description="Grid search (with refinement rounds) over the design variables of a study "
        "TOML (cable anchors and attachments, winch and thruster limits, thruster placement) "
        "for the design with the largest worst-case alpha_M along the simulator's circular task "
        "at its best valid posture (hovers and holds the task force along the whole path), on "
        "Dask (pip install 'hctctrl[scale]'; --scheduler synchronous runs without it). Writes "
        "best.toml (hctctrl simulate --file), designs.csv, design.json and "
        "design_landscape.png. Study format: hctctrl/studies/design_study.py; shipped: "
        "paper_anchors, bluerov2_tethers.",
    )
    p.add_argument("study", type=_study_path,
                   help="study TOML file, or the name of a shipped study (paper_anchors, "
                        "bluerov2_tethers)")
    add_model_args(p, default=None, default_text="the model the study file names")
    add_study_args(p)
    p.set_defaults(func=cmd_design)
