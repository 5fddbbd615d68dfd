"""Workspace studies: batched capability against the Python loop, Dask scaling, actuator count.

``python -m benchmarks.workspace`` prints

1. configurations per second on one core: the Python loop over
   ``end_effector_force_set(system, q).ray_range(s)`` against the batch
   (:func:`hctctrl.capability.batch.capability_batch`, set-up included), on
   configurations of the default workspace grid of paper_planar;
2. the default workspace map (119,952 configurations x 2 systems) through
   :func:`hctctrl.studies.workspace.run_workspace` in this process
   (``synchronous``) and on a local Dask cluster with 1 and 2 workers, as
   threads (``local``) and as processes (``processes``); cluster start-up is
   reported separately and excluded from the map's rate;
3. how the batch's cost per configuration grows with the number of actuators
   (paper_planar with extra thrusters and cables: F_q has C(m, 2) facet pairs
   for m actuators on the vehicle's 3 rows).

Timings on a shared machine are noisy: medians of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import time

import numpy as np

from benchmarks._timing import machine
from hctctrl import models
from hctctrl.capability import end_effector_force_set
from hctctrl.capability.batch import capability_batch
from hctctrl.model.description import Thruster
from hctctrl.model.system import HCTSystem
from hctctrl.studies.workspace import (
    DEFAULT_GRID,
    chunk_configurations,
    chunks_of,
    parse_grid,
    run_workspace,
)


def _grid_configs(system: HCTSystem, k: int, rng: np.random.Generator) -> np.ndarray:
    grid = parse_grid(DEFAULT_GRID)
    qs = np.concatenate([chunk_configurations(grid, system, c)
                         for c in chunks_of(grid, system)])
    return qs[rng.choice(qs.shape[0], size=k, replace=False)]


def _median_rate(fun, n: int, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return n / float(np.median(times))


def bigger(system: HCTSystem, extra_t: int, extra_c: int) -> HCTSystem:
    """paper_planar with ``extra_t`` thrusters and ``extra_c`` cables more (same limits)."""
    d = system.description
    rng = np.random.default_rng(extra_t * 100 + extra_c)
    ts = list(d.thrusters)
    for i in range(extra_t):
        a = rng.uniform(0, 2 * math.pi)
        ts.append(Thruster(f"extra_t{i}", tuple(rng.uniform(-0.25, 0.25, 2)),
                           (math.cos(a), math.sin(a)), -75.0, 75.0))
    cs = list(d.cables)
    for j in range(extra_c):
        cs.append(dataclasses.replace(d.cables[j % len(d.cables)], name=f"extra_c{j}",
                                      anchor=(float(rng.uniform(0, 50)), 0.0)))
    return HCTSystem(dataclasses.replace(d, thrusters=tuple(ts), cables=tuple(cs)))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--loop", type=int, default=300, help="configurations of the loop")
    parser.add_argument("--batch", type=int, default=20000, help="configurations of the batch")
    parser.add_argument("--repeat", type=int, default=3, help="runs per timing (median)")
    parser.add_argument("--quick", action="store_true",
                        help="small sizes, no worker processes (smoke test)")
    args = parser.parse_args(argv)
    if args.quick:
        args.loop, args.batch, args.repeat = 20, 500, 1
    rng = np.random.default_rng(0)
    paper = models.paper_planar()
    s = np.array([0.0, -1.0])
    print(f"# workspace benchmark: {machine()}; the machine may be shared (noisy timings)")
    print("## 1. one core: Python loop vs batch (paper_planar, default-grid configurations)")
    qs = _grid_configs(paper, max(args.loop, args.batch), rng)
    capability_batch(paper, qs[:10], s)  # compile / load the kernel once
    loop_q = qs[: args.loop]
    rate_loop = _median_rate(lambda: [end_effector_force_set(paper, q).ray_range(s)
                                      for q in loop_q], loop_q.shape[0], args.repeat)
    batch_q = qs[: args.batch]
    rate_batch = _median_rate(lambda: capability_batch(paper, batch_q, s, [0.0, -150.0]),
                              batch_q.shape[0], args.repeat)
    print(f"loop  {rate_loop:12,.0f} configurations/s ({args.loop} configurations)")
    print(f"batch {rate_batch:12,.0f} configurations/s ({args.batch} configurations; alpha, "
          "margin and binding limits)")
    print(f"speed-up batch / loop: {rate_batch / rate_loop:.1f}x")

    print("## 2. the default map (HCT + cable-free) through the engine")
    grid = parse_grid("x=1:49:11,depth=2:22:5,pitch=-0.3:0.3:7,arm=-1.2:1.2:4") if args.quick \
        else parse_grid(DEFAULT_GRID)
    n = grid.size(paper)
    rows = []
    engines = [("synchronous", None), ("local", 1), ("local", 2)]
    if not args.quick:  # worker processes take seconds to start: not in the smoke test
        engines += [("processes", 1), ("processes", 2)]
    for scheduler, workers in engines:
        runs = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            res = run_workspace(paper, grid, s, 150.0, scheduler, workers)
            total = time.perf_counter() - t0
            start = res.summary["engine"]["startup_s"]
            runs.append((total - start, start))
        mapping, start = (float(np.median([r[i] for r in runs])) for i in (0, 1))
        rows.append((scheduler, workers, mapping, start))
        print(f"{scheduler:12s} workers={workers or 1}: map {mapping:6.2f} s "
              f"({n / mapping:10,.0f} configurations/s x 2 systems), cluster start-up "
              f"{start:5.2f} s")
    by = {(r[0], r[1]): r[2] for r in rows}
    for kind in ("local",) if args.quick else ("local", "processes"):
        print(f"speed-up {kind} 2 workers / 1 worker: {by[(kind, 1)] / by[(kind, 2)]:.2f}x "
              f"(os.cpu_count() = {os.cpu_count()})")

    print("## 3. batch cost against the number of actuators (one core)")
    k = max(200, args.batch // 10)
    for et, ec in ((0, 0), (2, 0), (4, 2), (8, 4), (14, 6), (22, 8)):
        sysb = bigger(paper, et, ec)
        qb = _grid_configs(sysb, k, rng)
        capability_batch(sysb, qb[:5], s)
        rate = _median_rate(lambda sb=sysb, q=qb: capability_batch(sb, q, s), k, args.repeat)
        m = sysb.n_t + sysb.n_c
        print(f"n_a = {sysb.n_a:3d} (vehicle actuators m = {m:2d}, facet pairs C(m,2) = "
              f"{math.comb(m, 2):4d}): {1e6 / rate:8.1f} us/configuration")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
