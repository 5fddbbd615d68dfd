"""``hctctrl simulate``: the closed-loop circular force-contact task (the main demo)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from hctctrl.allocation.baselines import METHODS
from hctctrl.cli._common import add_model_args, progress_bar, system_from_args
from hctctrl.exceptions import HCTError


def cmd_simulate(args: argparse.Namespace) -> int:
    """Run the closed-loop circular force-contact task (see :mod:`sim`)."""
    from sim.environment import ContactParams, CurrentParams
    from sim.runner import SimConfig, run, write_outputs

    hct = system_from_args(args)
    if not hct.planar:
        where = f"--file {args.file}" if args.file else f"--model {args.model}"
        raise HCTError(f"{where}: the simulator is planar; give a planar model")
    if args.control_rate <= 0 or args.plant_substeps < 1:
        raise HCTError(
            f"--control-rate {args.control_rate} / --plant-substeps {args.plant_substeps}: "
            "give a positive rate [Hz] and at least one substep"
        )
    if args.solver is not None and args.allocator != "qp":
        raise HCTError(f"--solver {args.solver} applies to --allocator qp only; "
                       f"--allocator {args.allocator} solves no QP: drop --solver")
    overrides: dict[str, Any] = {
        "seed": args.seed, "solver": args.solver, "allocator": args.allocator,
        "dt": 1.0 / args.control_rate,
        "substeps": args.plant_substeps, "integrator": args.integrator,
        "current": CurrentParams(amplitude=args.current_variation),
    }
    if args.duration is not None:
        overrides["duration"] = args.duration
    if args.force is not None:
        overrides["contact"] = ContactParams(force=args.force)
    config = SimConfig(**overrides)
    if config.total_time() <= config.settle_time():
        print(f"note: --duration {config.total_time():g} s ends before the "
              f"{config.settle_time():g} s settling time; the error metrics will be empty (null)",
              file=sys.stderr)
    systems = []
    if args.which in (None, "hct"):
        systems.append(("hct", hct))
    if args.which in (None, "cable_free"):
        systems.append(("cable_free", hct.without_cables()))
    results = []
    n_ticks = int(round(config.total_time() / config.dt))
    for label, sysm in systems:
        with progress_bar(n_ticks, f"simulate {label}", not args.no_progress) as bar:
            results.append(run(sysm, config, label, bar, record=bool(args.record)))
    written = write_outputs(Path(args.out), results, config, not args.no_figures, args.record)
    print(f"task: {config.contact.force:g} N along s = (0, -1) on a {config.task.radius:g} m "
          f"circle ({config.task.period:g} s per lap), {config.total_time():.1f} s simulated, "
          f"metrics after {config.settle_time():.1f} s; allocator {config.allocator}")
    keys = ["status", "force_rms_error_N", "position_rms_error_m", "max_force_error_N",
            "infeasible_ticks", "saturated_ticks", "real_time_factor", "allocation_median_us",
            "alpha_max_min_along_path_N"]
    width = max(len(k) for k in keys)
    print(f"{'':{width}s} " + " ".join(f"{r.label:>14s}" for r in results))
    for key in keys:
        vals = []
        for r in results:
            v = r.summary[key]
            vals.append(f"{v:>14.4g}" if isinstance(v, float) else f"{str(v)[:14]:>14s}")
        print(f"{key:{width}s} " + " ".join(vals))
    for r in results:
        if r.summary["status"] != "completed":
            print(f"{r.label}: {r.summary['status']} (partial log written)")
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` subcommand."""
    p = sub.add_parser("simulate", help="closed-loop circular force-contact task (main demo)",
                       description="Run the task with and without cables; write summary.json, "
                       "a log and figures.")
    add_model_args(p)
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    p.add_argument("--seed", type=int, default=0, help="random seed")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--cables", dest="which", action="store_const", const="hct",
                   help="only the HCT system")
    g.add_argument("--no-cables", dest="which", action="store_const", const="cable_free",
                   help="only the cable-free system")
    p.add_argument("--allocator", choices=METHODS, default="qp",
                   help="allocation method: qp (ours, default), pinv-clip (weighted pseudo-inverse "
                   "+ clipping), redistributed (redistributed pseudo-inverse), wls (weighted "
                   "least squares, active set); see hctctrl.allocation.baselines")
    p.add_argument("--solver", default=None,
                   help="QP backend of --allocator qp (default: the allocator's)")
    p.add_argument("--force", type=float, default=None, help="task force along s [N] (150)")
    p.add_argument("--control-rate", type=float, default=1000.0,
                   help="control rate [Hz] (default 1000)")
    p.add_argument("--plant-substeps", type=int, default=1,
                   help="plant integration steps per control tick (default 1)")
    p.add_argument("--integrator", choices=["semi_implicit_euler", "rk4"],
                   default="semi_implicit_euler", help="plant integrator")
    p.add_argument("--current-variation", type=float, default=0.0,
                   help="amplitude of a slow (60 s) sinusoidal current variation [m/s]")
    p.add_argument("--record", default=None, help="save every allocation problem to this .npz")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(func=cmd_simulate, which=None)
