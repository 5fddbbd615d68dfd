"""The spatial loop's sensor sets and filters, on both plants.

Run: ``python -m benchmarks.spatial_disturbance [--duration S] [--plants P,P]
[--configs C,C]`` (MuJoCo needs the ``[mujoco]`` extra). Three measurements
on the spatial example, HCT system, the spatial settings of ``hctctrl
simulate`` (nominal truth, lags, ideal sensors, 150 N, seed 0):

1. **Tracking**: force and path RMS error after settling, infeasible ticks,
   the largest speed, for each configuration of :data:`CONFIGS` (the sensor
   set: the pose sensor alone, or with the DVL and the gyro,
   ``spatial_components(velocity=...)``; the filter: plain, or with the
   lumped disturbance state, ``disturbance=...``; and the observer inertia
   of its feed-forward, ``ControllerParams.disturbance_inertia``: the
   model's M or the rigid bodies' M_RB), on each plant.
2. **Inertia ratio**: the eigenvalues of ``M_RB^-1 M`` at the start posture,
   ``M`` the controller's mass matrix (added mass included) and ``M_RB`` the
   rigid bodies' alone, which is MuJoCo's (its fluid model adds no added
   mass; ``tests/sim/test_mujoco_crosscheck.py`` checks ``M_RB`` against
   ``mj_fullM``), for the spatial and the paper systems. A disturbance
   observer that feeds ``-M a_d`` forward with a model inertia above the
   plant's turns the inertia error into a lagged copy of its own command.
3. **Diagnosis on our own plant**: the lightweight plant with the added mass
   removed (drag and current kept; the controller's model unchanged), each
   configuration: whether the inertia error alone reproduces what MuJoCo
   shows.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
from typing import Any

import numpy as np

from benchmarks._results import add_results_options, quick_sizes, results_page
from benchmarks._timing import machine
from hctctrl import HCTSystem, models
from hctctrl.model.rigid import without_added_mass
from hctctrl.sim.components import spatial_components
from hctctrl.sim.config import SimConfig
from hctctrl.sim.controller import ControllerParams
from hctctrl.sim.environment import MovingContact
from hctctrl.sim.frames import TaskFrame
from hctctrl.sim.plants.base import Plant
from hctctrl.sim.plants.lightweight import LightweightPlant
from hctctrl.sim.runner import run

#: name -> (velocity sensors, disturbance state, observer inertia)
CONFIGS: dict[str, tuple[bool, bool, str]] = {
    "pose, plain": (False, False, "model"),
    "pose, disturbance M": (False, True, "model"),
    "pose, disturbance M_RB": (False, True, "rigid"),
    "pose+dvl+gyro, plain": (True, False, "model"),
    "pose+dvl+gyro, disturbance M": (True, True, "model"),
    "pose+dvl+gyro, disturbance M_RB": (True, True, "rigid"),
}


def _setup(name: str, duration: float | None, **config: Any) -> tuple[SimConfig, Any]:
    """``(SimConfig, Components)`` of the configuration ``name`` of :data:`CONFIGS`."""
    velocity, disturbance, inertia = CONFIGS[name]
    cfg = SimConfig(duration=duration, controller=ControllerParams(disturbance_inertia=inertia),
                    **config)
    return cfg, spatial_components(disturbance=disturbance, velocity=velocity)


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


def tracking(plants: list[str], configs: list[str], duration: float | None) -> None:
    """Each configuration on each plant."""
    system = models.spatial_example()
    _header("plant, sensors, filter")
    for plant in plants:
        for name in configs:
            cfg, comp = _setup(name, duration, plant=plant)
            res = run(system, cfg, "hct", components=comp)
            print(_row(f"{plant}, {name}", res), flush=True)


def inertia_ratio() -> None:
    """Eigenvalues of ``M_RB^-1 M`` at each system's start posture."""
    from hctctrl.sim.loop import build

    for name, system, comp in (("spatial_example", models.spatial_example(),
                                spatial_components()),
                               ("paper_planar", models.paper_planar(), None)):
        q = build(system, SimConfig(duration=0.01), comp).q0
        ev = np.linalg.eigvals(np.linalg.solve(without_added_mass(system).mass_matrix(q),
                                               system.mass_matrix(q))).real
        print(f"{name}: eig(M_RB^-1 M) at the start posture = "
              f"{', '.join(f'{v:.2f}' for v in np.sort(ev))} (largest {ev.max():.2f})")


def diagnosis(configs: list[str], duration: float | None) -> None:
    """The lightweight plant without added mass, each configuration."""
    system = models.spatial_example()
    true = without_added_mass(system)

    def plant(s: HCTSystem, c: SimConfig, ct: MovingContact, f: TaskFrame) -> Plant:
        return LightweightPlant(true, ct, c.current, c.integrator, f)

    _header("lightweight without added mass: sensors, filter")
    for name in configs:
        cfg, comp = _setup(name, duration)
        res = run(system, cfg, "hct", components=dataclasses.replace(comp, plant=plant))
        print(_row(name, res), flush=True)


@results_page("spatial_disturbance", "The spatial loop's sensor sets and filters")
def main(argv: list[str] | None = None) -> int:
    """Run the three measurements and print Markdown tables."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=None,
                   help="simulated time per run [s] (default: the task's, 50 s)")
    p.add_argument("--plants", default="lightweight,mujoco",
                   help="comma-separated plants (lightweight, mujoco)")
    p.add_argument("--configs", default=",".join(str(i) for i in range(len(CONFIGS))),
                   help="comma-separated indices into CONFIGS (default all: "
                   + "; ".join(f"{i} {n}" for i, n in enumerate(CONFIGS)) + ")")
    add_results_options(p)
    args = p.parse_args(argv)
    quick_sizes(args, p, duration=0.5, plants="lightweight", configs="0,5")
    names = list(CONFIGS)
    configs = [names[int(i)] for i in args.configs.split(",") if i]
    print(machine(), f"load average {os.getloadavg()[0]:.2f}")
    tracking([s for s in args.plants.split(",") if s], configs, args.duration)
    print()
    inertia_ratio()
    print()
    diagnosis(configs, args.duration)
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
