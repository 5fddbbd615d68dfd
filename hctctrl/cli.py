"""The ``hctctrl`` command line: ``model``, ``capability`` and ``simulate``.

This is the only module of the package that may import :mod:`sim`, and the
only one that prints.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from hctctrl.exceptions import HCTError
from hctctrl.model.system import HCTSystem, load_system


@contextmanager
def progress_bar(total: int, desc: str, enable: bool = True) -> Iterator[Callable[[int], None]]:
    """A ``tqdm`` bar on stderr as an ``update(n)`` callable (a no-op without tqdm)."""
    bar = None
    if enable:
        try:
            from tqdm import tqdm
        except ImportError:  # the bar is a comfort, not a requirement
            bar = None
        else:
            bar = tqdm(total=total, desc=desc, file=sys.stderr, leave=False, unit="tick")
    try:
        yield (bar.update if bar is not None else (lambda n: None))
    finally:
        if bar is not None:
            bar.close()


def _system(args: argparse.Namespace) -> HCTSystem:
    from hctctrl import models

    if getattr(args, "file", None):
        return load_system(args.file)
    name = getattr(args, "model", None) or "paper_planar"
    if name not in models.BUILTIN:
        raise HCTError(f"--model {name!r} is unknown; built-in models: {sorted(models.BUILTIN)}")
    return models.BUILTIN[name]()


def _fmt_row(values: Sequence[float], width: int = 8) -> str:
    return " ".join(f"{v:{width}.3f}" for v in values)


def cmd_model(args: argparse.Namespace) -> int:
    """Print a readable summary of a system."""
    sysm = _system(args)
    d = sysm.description
    q = sysm.default_configuration()
    lo, hi = sysm.actuator_bounds()
    print(f"{d.name}  ({d.dimension})")
    print(f"  n_q = {sysm.n_q}   n_a = {sysm.n_a} (thrusters {sysm.n_t}, cables {sysm.n_c}, "
          f"joints {sysm.n_m})   n_e = {sysm.n_e}")
    env = d.environment
    print(f"  water density {env.water_density} kg/m^3, g = {env.gravity} m/s^2, "
          f"current {list(env.current)} m/s")
    print("  actuators (order of f_a):")
    units = {"thruster": "N", "cable": "N", "joint": "N m"}
    for i, (name, kind) in enumerate(zip(sysm.actuator_names, sysm.actuator_kinds)):
        print(f"    {i:2d} {name:18s} {kind:8s} [{lo[i]:9.2f}, {hi[i]:9.2f}] {units[kind]}")
    print(f"  default configuration q = {np.round(q, 4).tolist()}")
    print(f"  end-effector at {np.round(sysm.end_effector_position(q), 4).tolist()} m")
    print(f"  static bias h(q) = {np.round(sysm.bias(q), 3).tolist()}")
    print("  J_a^T(q) (rows: generalized coordinates, columns: actuators):")
    for row in sysm.actuation_matrix(q):
        print("    " + _fmt_row(row))
    if d.notes:
        print("  notes:")
        for line in d.notes.splitlines():
            print(f"    {line}")
    return 0


def cmd_capability(args: argparse.Namespace) -> int:
    """Reproduce the case study: alpha_min/alpha_max along the circle, HCT vs cable-free."""
    from hctctrl.capability import capability_along_path, circle_path
    from hctctrl.capability.report import capability_figure, write_capability_csv

    hct = _system(args)
    free = hct.without_cables()
    s = np.array(args.direction, dtype=float)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    path = circle_path(hct, radius=args.radius, n_points=args.points)
    results = {}
    for label, sysm in (("hct", hct), ("cable_free", free)):
        lows: list[float] = []
        highs: list[float] = []
        bmin: list[str] = []
        bmax: list[str] = []
        k = path.q.shape[0]
        with progress_bar(k, f"F_e along path ({label})", not args.no_progress) as bar:
            for i in range(k):
                r = capability_along_path(sysm, path.q[i : i + 1], s)
                lows.append(float(r.alpha_min[0]))
                highs.append(float(r.alpha_max[0]))
                bmin.append(r.binding_min[0])
                bmax.append(r.binding_max[0])
                bar(1)
        results[label] = (np.array(lows), np.array(highs), bmin, bmax)
    elapsed = time.perf_counter() - t0
    csv_path = write_capability_csv(out / "capability.csv", path, results)
    fig_path = None
    try:
        fig_path = capability_figure(out / "capability.png", path, results, args.task)
    except ImportError as exc:
        print(f"note: no figure ({exc})", file=sys.stderr)
    print(f"system {hct.name}, direction s = {s.tolist()}, task level {args.task} N, "
          f"{path.q.shape[0]} points, radius {args.radius} m (max EE error {path.max_error:.1e} m)")
    for label, (amin, amax, _, bmax) in results.items():
        bad = ~(amax >= args.task) | ~(amin <= args.task)
        print(f"  {label:10s} alpha_min in [{np.nanmin(amin):8.1f}, {np.nanmax(amin):8.1f}] N   "
              f"alpha_max in [{np.nanmin(amax):8.1f}, {np.nanmax(amax):8.1f}] N   "
              f"task infeasible at {int(bad.sum())}/{bad.size} points"
              + (f" (path angle {_ranges(np.degrees(path.angle[bad]))} deg)" if bad.any() else ""))
        worst = int(np.nanargmin(amax)) if np.any(np.isfinite(amax)) else 0
        print(f"  {'':10s} lowest alpha_max at {np.degrees(path.angle[worst]):.0f} deg, "
              f"bound by: {bmax[worst] or '-'}")
    print(f"wrote {csv_path}" + (f" and {fig_path}" if fig_path else "") +
          f" in {elapsed:.2f} s")
    return 0


def _ranges(deg: np.ndarray, gap: float = 5.0) -> str:
    """Compress sorted angles [deg] into ``"a-b, c-d"`` runs."""
    if deg.size == 0:
        return ""
    runs: list[list[float]] = [[float(deg[0]), float(deg[0])]]
    for d in deg[1:]:
        if d - runs[-1][1] > gap:
            runs.append([float(d), float(d)])
        else:
            runs[-1][1] = float(d)
    return ", ".join(f"{a:.0f}-{b:.0f}" if a != b else f"{a:.0f}" for a, b in runs)


def cmd_simulate(args: argparse.Namespace) -> int:
    """Run the closed-loop circular force-contact task (see :mod:`sim`)."""
    from hctctrl import models
    from sim.environment import ContactParams, CurrentParams
    from sim.runner import SimConfig, run, write_outputs

    hct = load_system(args.file) if args.file else models.paper_planar()
    if not hct.planar:
        raise HCTError(f"--model {args.file}: the simulator is planar; give a planar model")
    if args.control_rate <= 0 or args.plant_substeps < 1:
        raise HCTError(
            f"--control-rate {args.control_rate} / --plant-substeps {args.plant_substeps}: "
            "give a positive rate [Hz] and at least one substep"
        )
    overrides: dict[str, Any] = {
        "seed": args.seed, "solver": args.solver, "dt": 1.0 / args.control_rate,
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
          f"metrics after {config.settle_time():.1f} s")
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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``hctctrl`` command."""
    parser = argparse.ArgumentParser(
        prog="hctctrl",
        description="Hybrid cable-thruster UVMS: model, force capability, closed-loop demo.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    def add_model_args(p: argparse.ArgumentParser) -> None:
        g = p.add_mutually_exclusive_group()
        g.add_argument("--model", default="paper_planar",
                       help="built-in model: paper_planar (default) or spatial_example")
        g.add_argument("--file", help="a system description .toml file")

    p = sub.add_parser("model", help="print a summary of a system",
                       description="Print actuators and bounds, dimensions, the default "
                       "configuration and J_a^T there.")
    add_model_args(p)
    p.set_defaults(func=cmd_model)

    p = sub.add_parser("capability", help="force capability along the case-study circle",
                       description="alpha_min/alpha_max (eq. 18) along the paper's circle for the "
                       "system and its cable-free version: CSV, figure, summary.")
    add_model_args(p)
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--direction", type=float, nargs="+", default=[0.0, -1.0],
                   help="task direction s (default 0 -1: up, z points down)")
    p.add_argument("--task", type=float, default=150.0, help="task force level alpha_0 [N]")
    p.add_argument("--radius", type=float, default=1.0, help="circle radius [m]")
    p.add_argument("--points", type=int, default=360, help="points along the circle")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_capability)

    p = sub.add_parser("simulate", help="closed-loop circular force-contact task (main demo)",
                       description="Run the task with and without cables; write summary.json, "
                       "a log and figures.")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    p.add_argument("--seed", type=int, default=0, help="random seed")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--cables", dest="which", action="store_const", const="hct",
                   help="only the HCT system")
    g.add_argument("--no-cables", dest="which", action="store_const", const="cable_free",
                   help="only the cable-free system")
    p.add_argument("--model", dest="file", default=None, help="a planar system .toml file")
    p.add_argument("--solver", default=None, help="allocator backend (default: the allocator's)")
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
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hctctrl`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except HCTError as exc:
        print(f"hctctrl {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        sys.stderr.close()
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
