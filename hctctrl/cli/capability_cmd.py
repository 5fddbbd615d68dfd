"""``hctctrl capability``: the paper's Fig. 9, alpha_min/alpha_max along the circle."""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from hctctrl.cli._arg_types import (
    ANGLE,
    DEPTH,
    DIRECTION,
    FORCE,
    RADIUS,
    float_in,
    int_in,
    output_dir,
)
from hctctrl.cli._outputs import commit, progress_bar, staging
from hctctrl.cli._systems import add_model_args, system_with_cables, task_direction
from hctctrl.exceptions import HCTError

#: Why each value of the ``--paper`` preset (kept next to the help text).
PAPER_REASONS = (
    "--paper: the reading of the case study that reproduces the paper's three statements "
    "about Fig. 9, FITTED by the search in hctctrl.capability.paper_reading "
    "(python -m benchmarks.fig9), not given by the paper: --path vehicle (the vehicle alone "
    "moves around the circle, so the arm keeps the posture where the tip force passes "
    "through its joints), --arm 0,0 (arm straight down, along s: joint torques no longer "
    "bound alpha_M), --pitch {pitch:g} (pitch fixes the cable-free alpha_M, which does not "
    "depend on depth: 57 N), --depth {depth:g} (depth fixes the cable angle and so the "
    "cables' share of alpha_M: 980 N). Options given explicitly override the preset."
)


def _angles(text: str) -> tuple[float, ...]:
    """An argparse type: comma-separated joint angles ``q1,q2,...`` [rad], each in ANGLE's range."""
    parts = [t for t in text.replace(" ", "").split(",") if t]
    if not parts:
        raise argparse.ArgumentTypeError(f"{text!r}: give the joint angles as q1,q2 [rad]")
    return tuple(ANGLE(t) for t in parts)


#: Points per call of :func:`~hctctrl.capability.capability_along_path` (one progress step).
CHUNK = 250


def along_path_in_chunks(system: Any, qs: np.ndarray, s: np.ndarray,
                         bar: Callable[[int], object]) -> Any:
    """:func:`~hctctrl.capability.capability_along_path` of ``qs``, :data:`CHUNK` points a call.

    The same result as one call (each point is computed on its own), with
    ``bar`` told after each chunk, so a long path shows its progress in points.

    Parameters
    ----------
    system : HCTSystem
        The system.
    qs : numpy.ndarray
        (k, n_q) configurations [m, rad].
    s : numpy.ndarray
        (n_e,) force direction.
    bar : callable
        Called with the number of points done after each chunk.
    """
    from dataclasses import replace

    from hctctrl.capability import capability_along_path

    parts = []
    for start in range(0, max(qs.shape[0], 1), CHUNK):
        parts.append(capability_along_path(system, qs[start:start + CHUNK], s))
        bar(len(parts[-1].alpha_max))
    if len(parts) == 1:
        return parts[0]
    return replace(parts[0],
                   alpha_min=np.concatenate([p.alpha_min for p in parts]),
                   alpha_max=np.concatenate([p.alpha_max for p in parts]),
                   binding_min=sum((p.binding_min for p in parts), ()),
                   binding_max=sum((p.binding_max for p in parts), ()),
                   status=np.concatenate([p.status for p in parts]),
                   outside_limits=sum((p.outside_limits for p in parts), ()))


def cmd_capability(args: argparse.Namespace) -> int:
    """Reproduce the case study: alpha_min/alpha_max along the circle, HCT vs cable-free.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from hctctrl.capability.paper_reading import PAPER_READING
    from hctctrl.capability.paths import circle_path, posture, vehicle_circle_path
    from hctctrl.capability.report import capability_figure, write_capability_csv
    from hctctrl.capability.status import ForceSetStatus

    hct = system_with_cables(args, "capability", planar=False)
    if args.paper:
        if hct.name != "paper_planar":
            raise HCTError(f"--paper is fitted to paper_planar, not {hct.name!r}; drop --paper "
                           "or use --model paper_planar")
        args.path = args.path or "vehicle"
        args.depth = PAPER_READING["depth"] if args.depth is None else args.depth
        args.pitch = PAPER_READING["pitch"] if args.pitch is None else args.pitch
        args.arm = PAPER_READING["arm"] if args.arm is None else args.arm
    path_kind = args.path or "min-norm"
    if args.arm is not None and len(args.arm) != hct.n_m:
        raise HCTError(f"--arm {','.join(f'{a:g}' for a in args.arm)} gives {len(args.arm)} "
                       f"angles; {hct.name} has n_m = {hct.n_m} joints: give {hct.n_m} "
                       f"comma-separated angles [rad], e.g. {','.join(['0'] * hct.n_m)}")
    s = np.array(task_direction(args, hct), dtype=float)
    if args.plane == "xy" and (hct.planar or path_kind == "vehicle"):
        raise HCTError("--plane xy (the horizontal circle of the spatial task) needs a spatial "
                       "model and --path min-norm; drop --plane or change the model/path")
    out = Path(args.out)  # created by the staging, once the sets are computed
    free = hct.without_cables()
    t0 = time.perf_counter()
    q0 = posture(hct, args.depth, args.pitch, args.arm)
    if path_kind == "vehicle":
        path = vehicle_circle_path(hct, q0, radius=args.radius, n_points=args.points)
    else:  # point after point (inverse kinematics): the longest part of a long path
        with progress_bar(args.points, "path (inverse kinematics)", not args.no_progress,
                          unit="point") as bar:
            path = circle_path(hct, q0, radius=args.radius, n_points=args.points,
                               plane=(0, 1) if args.plane == "xy" else None, progress=bar)
    results = {}
    k = path.q.shape[0]
    for label, sysm in (("hct", hct), ("cable_free", free)):
        with progress_bar(k, f"F_e along path ({label})", not args.no_progress,
                          unit="point") as bar:
            results[label] = along_path_in_chunks(sysm, path.q, s, bar)
    elapsed = time.perf_counter() - t0
    reading = (f"{path_kind} path from q0 = ({', '.join(f'{v:g}' for v in q0)})"
               + (" [--paper: depth, pitch, arm fitted to the paper's statements]"
                  if args.paper else ""))
    # written into a staging directory, then moved into place: an interrupted or failed
    # run leaves the previous capability.csv / .png untouched
    with staging(out) as stage:
        staged = [write_capability_csv(stage / "capability.csv", path, results)]
        try:
            staged.append(capability_figure(stage / "capability.png", path, results, args.task,
                                            subtitle=f"{hct.name}: {reading}",
                                            paper_lines=args.paper))
            if hct.n_e == 3:  # the 3-D F_e at the path start, drawn as two sections
                from hctctrl.capability.sections import force_set_sections_figure, sets_to_draw

                sets, note = sets_to_draw({"HCT (with cables)": (hct, path.q[0]),
                                           "cable-free": (free, path.q[0])})
                if note:
                    print(f"note: F_e sections at the path start: {note}", file=sys.stderr)
                if sets:
                    staged.append(force_set_sections_figure(
                        stage / "force_sets.png", sets, args.task,
                        title=f"{hct.name}: F_e at the path start (static, with the current)"
                        + (f"; {note}" if note else "")))
        except ImportError as exc:
            print(f"note: no figure ({exc})", file=sys.stderr)
        commit(stage, out, [f.name for f in staged])
    csv_path = out / "capability.csv"
    fig_path = out / "capability.png" if len(staged) > 1 else None
    if any(p.name == "force_sets.png" for p in staged):
        print(f"wrote {out / 'force_sets.png'} (F_e sections at the path start)")
    print(f"system {hct.name}, direction s = {s.tolist()}, task level {args.task:g} N, "
          f"{k} points, radius {args.radius:g} m (max EE error {path.max_error:.1e} m)")
    print(f"  {reading}")
    sysm_of = {"hct": hct, "cable_free": free}
    for label, r in results.items():
        amin, amax = r.alpha_min, r.alpha_max
        flat = np.asarray(r.status) == ForceSetStatus.FLAT
        empty = np.isnan(amax) & ~flat
        bad = ~(amax >= args.task) | ~(amin <= args.task)
        print(f"  {label:10s} alpha_min in [{_nan(np.nanmin, amin)}, {_nan(np.nanmax, amin)}] N   "
              f"alpha_max in [{_nan(np.nanmin, amax)}, {_nan(np.nanmax, amax)}] N   "
              f"task infeasible at {int(bad.sum())}/{bad.size} points"
              + (f" (path angle {_ranges(np.degrees(path.angle[bad]))} deg)" if bad.any() else ""))
        if empty.any():
            print(f"  {'':10s} F_e empty (cannot hold itself) at {int(empty.sum())} points "
                  f"({_ranges(np.degrees(path.angle[empty]))} deg)")
        if flat.any():
            print(f"  {'':10s} F_q flat (its actuators span fewer than n_q = {sysm_of[label].n_q} "
                  f"directions: no force range) at {int(flat.sum())} points "
                  f"({_ranges(np.degrees(path.angle[flat]))} deg)")
        outside = ~r.within_limits
        if outside.any():
            names = sorted({n for text in r.outside_limits for n in text.split()})
            print(f"  {'':10s} joints outside their limits at {int(outside.sum())} points "
                  f"({_ranges(np.degrees(path.angle[outside]))} deg: {', '.join(names)}); "
                  "the arm cannot take those postures")
        if np.any(np.isfinite(amax)):
            worst = int(np.nanargmin(amax))
            print(f"  {'':10s} lowest alpha_max at {np.degrees(path.angle[worst]):.0f} deg, "
                  f"bound by: {r.binding_max[worst] or '-'}")
    if hct.name == "paper_planar":
        _print_statements(results, k)
    print(f"wrote {csv_path}" + (f" and {fig_path}" if fig_path else "") +
          f" in {elapsed:.2f} s")
    return 0


def _print_statements(results: dict, k: int) -> None:
    """The paper's three statements about Fig. 9 next to ours along this path."""
    from hctctrl.capability.paper_reading import PAPER_STATEMENTS

    h, f = results["hct"], results["cable_free"]
    gap = np.abs(h.alpha_min - f.alpha_min)
    n_empty = int(np.sum(np.isnan(h.alpha_max) | np.isnan(f.alpha_max)))
    print("  the paper's three statements about Fig. 9, and ours along this path"
          + (f" (over the {k - n_empty} points where both sets exist)" if n_empty else "") + ":")
    print(f"    with cables, min alpha_max  = {_nan(np.nanmin, h.alpha_max)} N   "
          f"(paper: at least {PAPER_STATEMENTS[0]:g} N)")
    print(f"    cable-free,  max alpha_max  = {_nan(np.nanmax, f.alpha_max)} N   "
          f"(paper: only {PAPER_STATEMENTS[1]:g} N)")
    print(f"    max |alpha_min(hct) - alpha_min(cable_free)| = {_nan(np.nanmax, gap)} N   "
          "(paper: almost the same)")


def _nan(fn: object, x: np.ndarray) -> str:
    """``fn(x)`` formatted, or ``nan`` (F_e empty somewhere) without a warning."""
    if x.size == 0 or np.all(np.isnan(x)):
        return "     nan"
    return f"{float(fn(x)):8.1f}"  # type: ignore[operator]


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


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``capability`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    from hctctrl.capability.paper_reading import PAPER_READING

    p = sub.add_parser(
        "capability", help="force capability along the case-study circle",
        description="alpha_min/alpha_max (eq. 18) along the paper's 1 m circle for a "
        "system with cables and its cable-free version: CSV, figure (Fig. 9), summary (with the "
        "paper's three statements for paper_planar). Spatial models: the circle lies in the "
        "x-z plane at the start's y, s defaults to 0 0 -1, --depth is z and --pitch q[4]. "
        + PAPER_REASONS.format(**PAPER_READING),
    )
    add_model_args(p)
    p.add_argument("--out", required=True, type=output_dir, help="output directory (created)")
    p.add_argument("--path", choices=("min-norm", "vehicle"), default=None,
                   help="min-norm: dq = J_e^+ dx_e, every coordinate moves (what the paper says "
                   "it used); vehicle: arm and attitude fixed, the vehicle alone translates "
                   "around the circle. Default min-norm (vehicle with --paper)")
    p.add_argument("--depth", type=DEPTH, default=None,
                   help="vehicle depth z at the path start [m] (default: the model's, 10 m for "
                   "paper_planar; --paper: fitted)")
    # beyond +-90 degrees the vehicle would be on its back: no survey posture, a slip
    p.add_argument("--pitch", default=None,
                   type=float_in(-0.5 * math.pi, 0.5 * math.pi, unit="rad"),
                   help="vehicle pitch at the path start, nose up positive [rad] (default: the "
                   "model's, 0; --paper: fitted)")
    p.add_argument("--arm", type=_angles, default=None, metavar="Q1,Q2",
                   help="joint angles at the path start [rad] (default: the model's, "
                   "0.785,-0.785 for paper_planar; --paper: 0,0)")
    p.add_argument("--paper", action="store_true",
                   help="the paper-matching preset (fitted; see the description above)")
    p.add_argument("--direction", type=DIRECTION, nargs="+", default=None,
                   help="task direction s, n_e numbers (default: up, 0 -1 planar, 0 0 -1 "
                   "spatial; z points down)")
    p.add_argument("--task", type=FORCE, default=150.0,
                   help="task force level alpha_0 [N] (default 150)")
    p.add_argument("--plane", choices=("xz", "xy"), default="xz",
                   help="plane of the circle: xz (vertical, the paper's; default) or xy "
                   "(horizontal, the spatial closed-loop task's; spatial models, min-norm path)")
    p.add_argument("--radius", type=RADIUS, default=1.0,
                   help="circle radius [m] (default 1)")
    # 2 points are a path; 1e5 (0.0036 degrees apart) is far finer than any figure shows
    p.add_argument("--points", type=int_in(2, 100_000), default=360,
                   help="points along the circle, 2..100000 (default 360)")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bar (default: a bar on stderr if tqdm is installed)")
    p.set_defaults(func=cmd_capability)
