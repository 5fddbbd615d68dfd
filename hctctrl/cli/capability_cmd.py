"""``hctctrl capability``: the paper's Fig. 9, alpha_min/alpha_max along the circle."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from hctctrl.cli._common import add_model_args, progress_bar, system_from_args


def cmd_capability(args: argparse.Namespace) -> int:
    """Reproduce the case study: alpha_min/alpha_max along the circle, HCT vs cable-free."""
    from hctctrl.capability import capability_along_path, circle_path
    from hctctrl.capability.report import capability_figure, write_capability_csv

    hct = system_from_args(args)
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


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``capability`` subcommand."""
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
