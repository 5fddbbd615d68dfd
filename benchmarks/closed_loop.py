"""Real-time factor of the closed loop, planar against spatial, in one sitting.

Run: ``python -m benchmarks.closed_loop [--duration S] [--repeat N]``. Each run
is ``sim.loop.build`` (posture search, kernels loaded) then ``Loop.run`` on
the HCT system with the default configuration at 1 kHz for ``--duration``
simulated seconds; the real-time factor (simulated time / wall time of
``run``) is the median of ``--repeat`` runs, planar and spatial interleaved so
that both see the same machine load.
"""

from __future__ import annotations

import argparse

import numpy as np

from benchmarks._timing import machine
from hctctrl import models
from hctctrl.sim.config import SimConfig
from hctctrl.sim.loop import build
from hctctrl.sim.spatial_task import spatial_components


def main(argv: list[str] | None = None) -> int:
    """Run and print the Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--repeat", type=int, default=3, help="runs per system")
    args = parser.parse_args(argv)
    cases = [("paper_planar", models.paper_planar(), None),
             ("spatial_example", models.spatial_example(), spatial_components())]
    rtf: dict[str, list[float]] = {name: [] for name, _, _ in cases}
    status: dict[str, str] = {}
    for _ in range(args.repeat):
        for name, system, comp in cases:
            loop = build(system, SimConfig(duration=args.duration), comp, label="hct")
            res = loop.run()
            rtf[name].append(float(res.summary["real_time_factor"]))
            status[name] = res.summary["status"]
    print(f"machine: {machine()}; HCT, 1 kHz, {args.duration:g} s simulated per run, "
          f"median of {args.repeat}\n")
    print("| system | real-time factor (median) | min - max | status |")
    print("|---|---|---|---|")
    for name, _, _ in cases:
        v = np.array(rtf[name])
        print(f"| {name} | {np.median(v):.1f} | {v.min():.1f} - {v.max():.1f} | {status[name]} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
