"""Wall time of a campaign with 1 and 2 workers, in one sitting.

Run: ``python -m benchmarks.campaign [--runs N] [--duration S] [--repeat K]``.
The same campaign (``--runs`` seeds from ``--seed`` on, each run of the HCT system
and of its cable-free version, the honest perturbed loop of ``hctctrl campaign``
at its default 150 N task) is made as ``hctctrl campaign --workers 1`` makes it
(in this process) and as ``--workers 2`` makes it (a local Dask cluster of two
worker processes, :func:`hctctrl.sim.batch.batch_client`), ``--repeat`` times,
alternating, so that both see the same machine load. The kernels are compiled
(or loaded from the disk cache) by a short run before any timing; a worker
process loads them from the cache on its first run, which is in its time.

What is timed is :func:`hctctrl.sim.campaign.run_campaign`, from the first
run submitted to the last row handled; the cluster's start and close are
printed apart. The rows of the two are compared (without the wall-clock
column ``real_time_factor``): the same seeds give the same rows wherever they
run. The last table turns the measured speed into the wall time of the
documented 1,000-run campaign of 30 s runs (``hctctrl campaign --runs 1000
--duration 30 --workers 2``) at the load of this sitting.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from typing import Any

from benchmarks._results import add_results_options, headline, quick_sizes, results_page
from benchmarks._timing import machine
from hctctrl import models
from hctctrl.sim.batch import batch_client
from hctctrl.sim.campaign import run_campaign
from hctctrl.sim.config import SimConfig
from hctctrl.sim.environment import ContactParams

#: The task force of ``hctctrl campaign`` [N].
FORCE = 150.0


def _config(duration: float) -> SimConfig:
    return SimConfig(truth="perturbed", actuator_model="real", sensor_model="navigation",
                     duration=duration, contact=ContactParams(force=FORCE))


def _comparable(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows without the wall-clock column, NaN written as a string (NaN != NaN)."""
    return [{k: "nan" if isinstance(v, float) and math.isnan(v) else v
             for k, v in r.items() if k != "real_time_factor"} for r in rows]


def timed_campaign(workers: int, runs: int, seed: int, duration: float,
                   ) -> tuple[float, float, float, list[dict[str, Any]]]:
    """``(start_s, campaign_s, close_s, rows)`` of one campaign with ``workers`` workers.

    Parameters
    ----------
    workers : int
        1: in this process; more: a local cluster of that many worker processes.
    runs : int
        Seeds (each runs both systems).
    seed : int
        First seed.
    duration : float
        Simulated time of each run [s].
    """
    system = models.paper_planar()
    t0 = time.perf_counter()
    with batch_client("processes", workers) as client:
        t1 = time.perf_counter()
        rows = run_campaign(system, runs, seed, _config(duration), client)
        t2 = time.perf_counter()
    t3 = time.perf_counter()
    return t1 - t0, t2 - t1, t3 - t2, rows


@results_page("campaign", "Campaign wall time with 1 and 2 workers")
def main(argv: list[str] | None = None) -> int:
    """Time the campaign with 1 and 2 workers and print the ratio (module notes).

    Parameters
    ----------
    argv : list of str, optional
        Command line (None: ``sys.argv``).
    """
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=8, help="seeds (each runs both systems)")
    parser.add_argument("--duration", type=float, default=30.0,
                        help="simulated time of each run [s]")
    parser.add_argument("--seed", type=int, default=0, help="first seed")
    parser.add_argument("--repeat", type=int, default=1,
                        help="campaigns per worker count, alternating")
    add_results_options(parser)
    args = parser.parse_args(argv)
    quick_sizes(args, parser, runs=2, duration=2.0)
    if args.runs < 1 or args.repeat < 1 or not args.duration > 0:
        parser.error("--runs, --repeat and --duration must be positive")
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f} at the start")
    timed_campaign(1, 1, args.seed, 0.2)  # kernels compiled or loaded here, before any timing
    times: dict[int, list[float]] = {1: [], 2: []}
    starts: dict[int, list[float]] = {1: [], 2: []}
    closes: dict[int, list[float]] = {1: [], 2: []}
    results: dict[int, list[dict[str, Any]]] = {}
    for _ in range(args.repeat):
        for w in (1, 2):
            start, took, close, rows = timed_campaign(w, args.runs, args.seed, args.duration)
            times[w].append(took)
            starts[w].append(start)
            closes[w].append(close)
            results[w] = rows
    n_runs = 2 * args.runs
    simulated = n_runs * args.duration
    print(f"\n{args.runs} seeds x 2 systems = {n_runs} runs of {args.duration:g} s simulated, "
          f"median of {args.repeat}\n")
    print("| workers | cluster start [s] | campaign [s] | close [s] | runs/min | "
          "simulated s per wall s | vs 1 worker |")
    print("|---|---|---|---|---|---|---|")
    med = {w: statistics.median(t) for w, t in times.items()}
    for w in (1, 2):
        print(f"| {w} | {statistics.median(starts[w]):.2f} | {med[w]:.1f} | "
              f"{statistics.median(closes[w]):.2f} | {60 * n_runs / med[w]:.1f} | "
              f"{simulated / med[w]:.2f} | {med[1] / med[w]:.2f}x |")
    same = _comparable(results[1]) == _comparable(results[2])
    print(f"\nrows of 1 and 2 workers equal (without real_time_factor): {same}")
    print("\n| campaign | runs | estimated wall time at this speed (2 workers) |")
    print("|---|---|---|")
    rate = simulated / med[2]  # simulated seconds per wall second
    for runs, duration in ((1000, 30.0),):
        est = 2 * runs * duration / rate
        print(f"| --runs {runs} --duration {duration:g} --workers 2 | {2 * runs} | "
              f"{est / 60:.0f} min |")
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end")
    headline("2 / 1 workers", f"{med[1] / med[2]:.2f}x")
    headline("2 workers", f"{60 * n_runs / med[2]:.1f} runs/min of {args.duration:g} s")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
