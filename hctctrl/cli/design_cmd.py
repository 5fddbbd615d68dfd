"""``hctctrl design``: search a study file's design variables for the best worst-case alpha_M."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from hctctrl.cli._arg_types import DURATION, int_in
from hctctrl.cli._batch_args import add_study_args, require_study_engine, study_scheduler
from hctctrl.cli._outputs import commit_with_json, progress_bar, staging
from hctctrl.cli._systems import add_model_args, system_from_args

if TYPE_CHECKING:
    from hctctrl.sim.design_check import ClosedLoopCheck
    from hctctrl.studies.design import DesignResult
    from hctctrl.studies.design_study import DesignStudy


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
    from hctctrl.studies.design import _design_entry, run_design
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
    summary = dict(result.summary)
    if args.closed_loop:
        result, check = _closed_loop(args, study, result)
        summary["closed_loop"] = check.summary()
        for d in summary["closed_loop"]["designs"]:  # each design's values, by name
            d["values"] = {v.name: float(x) for v, x in zip(study.variables,
                                                            result.values[d["row"]])}
        summary["static_best"] = summary["best"]
        summary["best"] = _design_entry(study, result, result.best)
        summary["improvement_N"] = None
    wall = time.perf_counter() - t0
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
    if "closed_loop" in summary:
        cl = summary["closed_loop"]
        print(f"closed-loop check ({len(cl['designs'])} designs, {cl['duration_s']:g} s at "
              f"{cl['force_N']:g} N each, as hctctrl simulate --file runs them): "
              "smallest alpha_M along the executed path")
        for d in cl["designs"]:
            label = "base" if d["row"] == cl["base_row"] else f"row {d['row']}"
            static = "none" if d["static_N"] is None else f"{d['static_N']:.1f} N"
            value = "none" if d["closed_loop_N"] is None else f"{d['closed_loop_N']:.1f} N"
            print(f"  {label}: {value} (static {static}; {d['status']})")
        print(f"  {cl['verdict']}")
    print(f"wrote {', '.join(str(out / f) for f in summary['outputs'])}; simulate the best: "
          f"hctctrl simulate --file {best} --out DIR")
    return 0


def _closed_loop(args: argparse.Namespace, study: DesignStudy, result: DesignResult,
                 ) -> tuple[DesignResult, ClosedLoopCheck]:
    """The closed-loop check (:mod:`hctctrl.sim.design_check`); the result with its best."""
    import dataclasses

    from hctctrl.cli import build_parser
    from hctctrl.cli._kernels import COMPILING, kernels_cold
    from hctctrl.cli.simulate_cmd import _config
    from hctctrl.model.system import HCTSystem
    from hctctrl.sim.design_check import candidate_rows, closed_loop_check

    planar = HCTSystem(study.base).planar
    argv = ["simulate", "--out", str(args.out), "--force", repr(float(study.force))]
    if args.closed_loop_duration is not None:
        argv += ["--duration", repr(float(args.closed_loop_duration))]
    config = _config(build_parser().parse_args(argv), planar)  # simulate's, as --file runs it
    components = None
    if not planar:
        from hctctrl.sim.components import spatial_components

        components = spatial_components()
    n = len(candidate_rows(result, args.closed_loop))
    print(f"closed-loop check: simulating {n} designs ({config.total_time():g} s each)",
          file=sys.stderr, flush=True)
    if kernels_cold():
        print(COMPILING, file=sys.stderr, flush=True)
    with progress_bar(n, "closed-loop check", enable=not args.no_progress, unit="run") as update:
        check = closed_loop_check(study, result, config, args.closed_loop, update,
                                  components=components)
    return dataclasses.replace(result, best=check.best), check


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
        "Dask (pip install 'hctctrl[scale]'; --scheduler synchronous runs without it); then a "
        "closed-loop check (--closed-loop K): the base and the K best designs run as hctctrl "
        "simulate --file runs them, and the one with the largest alpha_M along the executed "
        "path is the best (the loop re-plans its posture, so the static objective is not what "
        "it holds). Writes best.toml (hctctrl simulate --file), designs.csv, design.json and "
        "design_landscape.png. Study format: hctctrl/studies/design_study.py; shipped: "
        "paper_anchors, bluerov2_tethers.",
    )
    p.add_argument("study", type=_study_path,
                   help="study TOML file, or the name of a shipped study (paper_anchors, "
                        "bluerov2_tethers)")
    add_model_args(p, default=None, default_text="the model the study file names")
    add_study_args(p)
    p.add_argument("--closed-loop", type=int_in(0, 20), default=3, metavar="K",
                   help="after the search, simulate the base and the K designs of largest "
                   "objective as hctctrl simulate --file runs them (the loop re-plans its "
                   "posture, so the static objective is not what it holds) and write the one "
                   "with the largest alpha_M along the executed path to best.toml; 0: no check, "
                   "best.toml is the static best (default 3)")
    p.add_argument("--closed-loop-duration", type=DURATION, default=None, metavar="S",
                   help="simulated time of each closed-loop run [s] (default: simulate's, one "
                   "lap)")
    p.set_defaults(func=cmd_design)
