"""The shipped design study checked in closed loop: the best design against the base, as run.

Run: ``python -m benchmarks.design_study [--study NAME] [--closed-loop K] [--duration S]``.
Runs the command line's own ``hctctrl design STUDY --out DIR`` (default: the
``paper_anchors`` study on the paper's system) into a scratch folder and prints,
for the base model and the ``K`` designs of largest static objective, the static
objective (the worst-case alpha_M along the task path at the study's best
posture) beside what the closed loop holds (the smallest alpha_M along the
executed path of ``hctctrl simulate --file`` of that design, at the study's task
force), and the study's verdict. ``--quick``: a one-variable study of three
designs and 0.5 s runs (a smoke run).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path
from typing import Any

from benchmarks._results import add_results_options, headline, results_page

#: The quick run's study: one variable (cable_2's winch exit), three designs.
QUICK_STUDY = """
[study]
name = "quick"
model = "paper_planar"
[task]
points = 4
[posture]
pitch = [-0.2, 0.2, 3]
joints = [-1.0, 1.0, 3]
[[variables]]
name = "anchor_2_x"
lower = 30.0
upper = 50.0
steps = 3
targets = ["cables.cable_2.anchor.x"]
"""


def _n(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f}"


def _values(entry: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {v:.4g}" for k, v in entry.get("values", {}).items())


@results_page("design_study", "Design study: static objective against the closed loop")
def main(argv: list[str] | None = None) -> int:
    """Run ``hctctrl design`` with its closed-loop check and print both scores as a table."""
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--study", default="paper_anchors",
                        help="a shipped study or a study file (default paper_anchors)")
    parser.add_argument("--closed-loop", type=int, default=3, metavar="K",
                        help="designs simulated besides the base (default 3)")
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated time of each run [s] (default: simulate's, one lap)")
    parser.add_argument("--scheduler", default="local", help="the search's Dask scheduler")
    add_results_options(parser)
    args = parser.parse_args(argv)
    from hctctrl import cli

    with tempfile.TemporaryDirectory(prefix="hctctrl-design-") as tmp:
        study = args.study
        duration = args.duration
        if args.quick:
            study = str(Path(tmp) / "quick.toml")
            Path(study).write_text(QUICK_STUDY, encoding="utf-8")
            duration = 0.5 if duration is None else duration
        command = ["design", study, "--closed-loop", str(args.closed_loop),
                   "--scheduler", args.scheduler, "--no-progress"]
        if duration is not None:
            command += ["--closed-loop-duration", f"{duration:g}"]
        status = cli.main([*command, "--out", str(Path(tmp) / "d")])
        if status != 0:
            return status
        summary = json.loads((Path(tmp) / "d" / "design.json").read_text(encoding="utf-8"))
    check = summary.get("closed_loop")
    print(f"\nhctctrl {' '.join(command)} --out DIR: {summary['designs_evaluated']} designs, "
          f"study {summary['study']} on {summary['model']}")
    if check is None:
        return 0
    print(f"closed loop: {check['duration_s']:g} s per run at {check['force_N']:g} N "
          "(hctctrl simulate --file, HCT system)\n")
    print("| design | values | static objective [N] | min alpha_M along the executed path [N] "
          "| status | force RMS error [N] | postures held (pitch, joints) [rad] |")
    print("|---|---|---|---|---|---|---|")
    rows = {d["row"]: d for d in check["designs"]}
    for d in check["designs"]:
        label = "base" if d["row"] == check["base_row"] else f"row {d['row']}"
        if d["row"] == check["best_row"]:
            label += " (best.toml)"
        held = "; ".join("(" + ", ".join(f"{v:.2f}" for v in p) + ")" for p in d["postures_rad"])
        print(f"| {label} | {_values(d)} | {_n(d['static_N'])} | "
              f"{_n(d['closed_loop_N'])} | {d['status']} | {_n(d['force_rms_error_N'])} | "
              f"{held} |")
    print(f"\nverdict: {check['verdict']}")
    base, best = rows.get(check["base_row"]), rows[check["best_row"]]
    if base is not None:
        headline(f"design study ({summary['study']}): min alpha_M along the executed path, "
                 "best.toml / base geometry",
                 f"{_n(best['closed_loop_N'])} / {_n(base['closed_loop_N'])} N")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
