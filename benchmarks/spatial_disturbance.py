"""The spatial loop with and without the filter's disturbance state, on both plants.

Run: ``python -m benchmarks.spatial_disturbance [--duration S] [--plants P,P]``
(MuJoCo needs the ``[mujoco]`` extra). Three measurements on the spatial
example, HCT system, the spatial defaults of ``hctctrl simulate`` (nominal
truth, lags, ideal sensors, 150 N, seed 0):

1. **Tracking**: force and path RMS error after settling, infeasible ticks,
   the largest speed, for the plain filter (the default,
   ``spatial_components()``) and the one with the lumped disturbance state
   (``spatial_components(disturbance=True)``), on each plant.
2. **Inertia ratio**: the eigenvalues of ``M_RB^-1 M`` at the start posture,
   ``M`` the controller's mass matrix (added mass included) and ``M_RB`` the
   rigid bodies' alone, which is MuJoCo's (its fluid model adds no added
   mass; ``tests/sim/test_mujoco_crosscheck.py`` checks ``M_RB`` against
   ``mj_fullM``), for the spatial and the paper systems. A disturbance
   observer that feeds ``-M a_d`` forward with a model inertia above the
   plant's turns the inertia error into a lagged copy of its own command.
3. **Diagnosis on our own plant**: the lightweight plant with the added mass
   removed (drag and current kept; the controller's model unchanged), both
   filters: whether the inertia error alone reproduces what MuJoCo shows.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
from typing import Any

import numpy as np

from benchmarks._timing import machine
from hctctrl import HCTSystem, models
from hctctrl.sim.config import SimConfig
from hctctrl.sim.environment import MovingContact
from hctctrl.sim.frames import PlanarFrame
from hctctrl.sim.plants.base import Plant
from hctctrl.sim.plants.lightweight import LightweightPlant
from hctctrl.sim.runner import run
from hctctrl.sim.spatial_task import spatial_components

FILTERS = {"plain": False, "disturbance": True}


def rigid_bodies(system: HCTSystem) -> HCTSystem:
    """``system`` with no added mass (drag, buoyancy and current kept)."""

    def rigid(body: Any) -> Any:
        return dataclasses.replace(body, added_mass=(0.0,) * len(body.damping))

    d = system.description
    arm = dataclasses.replace(d.arm, links=tuple(rigid(b) for b in d.arm.links))
    return HCTSystem(dataclasses.replace(d, vehicle=rigid(d.vehicle), arm=arm))


def _row(label: str, res: Any) -> str:
    s = res.summary
    qd = float(np.abs(res.log["qd"]).max()) if len(res.log["qd"]) else float("nan")
    return (f"| {label} | {s['status']} | {s['force_rms_error_N']:.3f} | "
            f"{s['position_rms_error_m'] * 1e3:.2f} | {s['infeasible_ticks']} | {qd:.2f} | "
            f"{s['real_time_factor']:.2f} |")


def _header(first: str) -> None:
    print(f"| {first} | status | force RMS [N] | path RMS [mm] | infeasible ticks | "
          "max abs(qd) | real-time factor |")
    print("|---|---|---|---|---|---|---|")


def tracking(plants: list[str], duration: float | None) -> None:
    """Both filters on each plant."""
    system = models.spatial_example()
    _header("plant, filter")
    for plant in plants:
        for name, dist in FILTERS.items():
            cfg = SimConfig(duration=duration, plant=plant)
            res = run(system, cfg, "hct", components=spatial_components(disturbance=dist))
            print(_row(f"{plant}, {name}", res), flush=True)


def inertia_ratio() -> None:
    """Eigenvalues of ``M_RB^-1 M`` at each system's start posture."""
    from hctctrl.sim.loop import build

    for name, system, comp in (("spatial_example", models.spatial_example(),
                                spatial_components()),
                               ("paper_planar", models.paper_planar(), None)):
        q = build(system, SimConfig(duration=0.01), comp).q0
        ev = np.linalg.eigvals(np.linalg.solve(rigid_bodies(system).mass_matrix(q),
                                               system.mass_matrix(q))).real
        print(f"{name}: eig(M_RB^-1 M) at the start posture = "
              f"{', '.join(f'{v:.2f}' for v in np.sort(ev))} (largest {ev.max():.2f})")


def diagnosis(duration: float | None) -> None:
    """The lightweight plant without added mass, both filters."""
    system = models.spatial_example()
    true = rigid_bodies(system)

    def plant(s: HCTSystem, c: SimConfig, ct: MovingContact, f: PlanarFrame) -> Plant:
        return LightweightPlant(true, ct, c.current, c.integrator, f)

    _header("lightweight without added mass, filter")
    for name, dist in FILTERS.items():
        comp = dataclasses.replace(spatial_components(disturbance=dist), plant=plant)
        res = run(system, SimConfig(duration=duration), "hct", components=comp)
        print(_row(name, res), flush=True)


def main(argv: list[str] | None = None) -> int:
    """Run the three measurements and print Markdown tables."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=None,
                   help="simulated time per run [s] (default: the task's, 50 s)")
    p.add_argument("--plants", default="lightweight,mujoco",
                   help="comma-separated plants (lightweight, mujoco)")
    args = p.parse_args(argv)
    print(machine(), f"load average {os.getloadavg()[0]:.2f}")
    tracking([s for s in args.plants.split(",") if s], args.duration)
    print()
    inertia_ratio()
    print()
    diagnosis(args.duration)
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
