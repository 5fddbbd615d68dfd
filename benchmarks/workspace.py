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


def _load() -> str:
    """The load averages (1, 5, 15 min) and the cores: the machine may be shared."""
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} {five:.2f} {fifteen:.2f} on {os.cpu_count()} cores"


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
    capability_batch(paper, qs[:10], s, compiled=True)
    rate_compiled = _median_rate(
        lambda: capability_batch(paper, batch_q, s, [0.0, -150.0], compiled=True),
        batch_q.shape[0], args.repeat)
    print(f"loop  {rate_loop:12,.0f} configurations/s ({args.loop} configurations)")
    print(f"batch {rate_batch:12,.0f} configurations/s ({args.batch} configurations; alpha, "
          "margin and binding limits)")
    print(f"batch, compiled {rate_compiled:12,.0f} configurations/s (compiled=True: one "
          "nogil kernel call, what the workspace engine runs)")
    print(f"speed-up batch / loop: {rate_batch / rate_loop:.1f}x; compiled batch / loop: "
          f"{rate_compiled / rate_loop:.1f}x")

    print("## 2. the default map (HCT + cable-free) through the engine")
    grid = parse_grid("x=1:49:11,depth=2:22:5,pitch=-0.3:0.3:7,arm=-1.2:1.2:4") if args.quick \
        else parse_grid(DEFAULT_GRID)
    n = grid.size(paper)
    engines = [("synchronous", None), ("local", 1), ("local", 2)]
    if not args.quick:  # worker processes take seconds to start: not in the smoke test
        engines += [("processes", 1), ("processes", 2)]
    print(f"load before: {_load()}")
    runs: dict[tuple[str, int | None], list[dict]] = {e: [] for e in engines}
    for _ in range(args.repeat):  # interleaved: every engine once per round
        for scheduler, workers in engines:
            t0 = time.perf_counter()
            res = run_workspace(paper, grid, s, 150.0, scheduler, workers)
            total = time.perf_counter() - t0
            eng = res.summary["engine"]
            runs[(scheduler, workers)].append(
                {"map": total - eng["startup_s"], "start": eng["startup_s"],
                 "cpu": np.asarray(eng["chunk_cpu_s"]), "wall": np.asarray(eng["chunk_wall_s"])})
    print(f"load after:  {_load()}")
    print(f"{len(runs[engines[0]][0]['cpu'])} chunks; map wall time: median [min, max] of "
          f"{args.repeat} interleaved runs; chunk CPU: thread time in the worker")
    for (scheduler, workers), rs in runs.items():
        maps = np.array([r["map"] for r in rs])
        cpu = np.concatenate([r["cpu"] for r in rs])
        busy = np.median([r["wall"].sum() / ((workers or 1) * r["map"]) for r in rs])
        outside = np.median([r["map"] - r["cpu"].sum() / (workers or 1) for r in rs])
        print(f"{scheduler:12s} workers={workers or 1}: map {np.median(maps):6.3f} s "
              f"[{maps.min():6.3f}, {maps.max():6.3f}] ({n / np.median(maps):10,.0f} "
              f"configurations/s x 2 systems); per chunk CPU median "
              f"{np.median(cpu) * 1e3:6.1f} ms, "
              f"CPU of all chunks {np.median([r['cpu'].sum() for r in rs]):5.2f} s; workers busy "
              f"{busy:4.0%} of the map; map minus chunk CPU per worker {outside:5.3f} s; "
              f"start-up {np.median([r['start'] for r in rs]):5.2f} s")
    for kind in ("local",) if args.quick else ("local", "processes"):
        one = np.array([r["map"] for r in runs[(kind, 1)]])
        two = np.array([r["map"] for r in runs[(kind, 2)]])
        paired = one / two
        print(f"speed-up {kind} 2 workers / 1 worker: {np.median(one) / np.median(two):.2f}x "
              f"(ratio of medians); per round {np.median(paired):.2f}x "
              f"[{paired.min():.2f}, {paired.max():.2f}] (os.cpu_count() = {os.cpu_count()})")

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
