"""The MuJoCo plant against the lightweight one: speed in the loop, and the fluid models.

Run: ``python -m benchmarks.mujoco_plant [--duration S] [--repeat N]`` (the
``[mujoco]`` extra). Three measurements on the paper system:

1. **Real-time factor** of the closed loop at 1 kHz (HCT system, ``--duration``
   simulated seconds, the median of ``--repeat`` runs per plant, alternated in
   one process) with the models ``hctctrl simulate`` runs by default (perturbed
   truth, real actuators, navigation sensors: :data:`hctctrl.sim.config.HONEST_MODELS`;
   RK4 on both plants), and where a tick's time goes: one more run per plant
   with its ``step`` and ``state`` calls timed (:class:`TimedPlant`), the
   allocator's solve time from the log, the rest of the loop (sensors, filter,
   controller, actuator models, log, hooks), and for MuJoCo ``mj_step`` alone
   (on a copy of the run's final data, contact active), so the plant's own
   Python around ``mj_step`` is the difference. The machine's load average is
   printed before and after.
2. **Drift with MuJoCo's fluid model on**: the same open-loop actuator forces
   (the allocator's static hold plus a seeded push of 2 % of each range) on
   both plants from rest, hctctrl's full model (added mass, drag, current)
   against MuJoCo's (ellipsoid fluid model, the current as ``wind``); the
   vehicle position gap after 1, 2 and 5 s. With the fluid off on both sides
   the gap is ~1e-10 (tests/sim/test_mujoco_crosscheck.py).
3. **Why**: each model's hydrodynamic force on the vehicle-arm system moving
   at 0.5 m/s in surge through still water (drag), and the surge acceleration
   under a 100 N surge force from rest, also for hctctrl's model without
   added mass (MuJoCo's equals it: its fluid model adds no added mass).
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import os
import time
from collections.abc import Callable

import numpy as np

from benchmarks._results import add_results_options, headline, quick_sizes, results_page
from benchmarks._timing import machine
from benchmarks.closed_loop import CpuClock
from hctctrl import HCTSystem, models
from hctctrl.allocation.baselines import make_allocator
from hctctrl.model.rigid import without_added_mass
from hctctrl.sim.config import HONEST_MODELS, SimConfig
from hctctrl.sim.environment import ContactParams, CurrentParams, MovingContact
from hctctrl.sim.frames import TaskFrame
from hctctrl.sim.loop import Components, build, configured_plant
from hctctrl.sim.plants.base import Plant, PlantState
from hctctrl.sim.plants.lightweight import LightweightPlant
from hctctrl.sim.plants.mujoco import MujocoModel, MujocoPlant
from hctctrl.sim.runner import RunResult, run

Q = np.array([25.0, 10.0, -0.175, 0.5, -0.5])


def _far() -> MovingContact:
    return MovingContact(ContactParams(), lambda t: (-1e3, 0.0))


def _still(system: HCTSystem) -> HCTSystem:
    d = system.description
    env = dataclasses.replace(d.environment, current=(0.0, 0.0))
    return HCTSystem(dataclasses.replace(d, environment=env))


class TimedPlant:
    """A plant that adds up the wall time of its own ``step`` and ``state`` calls.

    Parameters
    ----------
    plant : Plant
        The plant timed (its ``name`` and ``current_schedule`` pass through).
    """

    def __init__(self, plant: Plant) -> None:
        self.plant = plant
        self.name = getattr(plant, "name", type(plant).__name__)
        self.seconds = 0.0  # [s] inside step and state
        self.steps = 0

    @property
    def current_schedule(self) -> Callable[[float], tuple[float, ...]] | None:
        """The timed plant's water current schedule (``hctctrl.sim.loop.build`` sets it)."""
        return getattr(self.plant, "current_schedule", None)

    @current_schedule.setter
    def current_schedule(self, value: Callable[[float], tuple[float, ...]] | None) -> None:
        self.plant.current_schedule = value  # type: ignore[attr-defined]

    def reset(self, q: np.ndarray, qd: np.ndarray | None = None, t: float = 0.0) -> None:
        """Reset the timed plant (not timed)."""
        self.plant.reset(q, qd, t)

    def step(self, applied: np.ndarray, dt: float) -> None:
        """Step the timed plant, timed."""
        t0 = time.perf_counter()
        self.plant.step(applied, dt)
        self.seconds += time.perf_counter() - t0
        self.steps += 1

    def state(self) -> PlantState:
        """The timed plant's state, timed."""
        t0 = time.perf_counter()
        st = self.plant.state()
        self.seconds += time.perf_counter() - t0
        return st


def mj_step_alone(plant: MujocoPlant, steps: int = 2000) -> float:
    """Mean wall time [s] of ``mj_step`` on copies of ``plant``'s data (its model, ctrl).

    Blocks of 100 steps, each from a fresh copy of the data now, so the state
    (and the contact) stays near the one the loop left.
    """
    import mujoco

    m, d = plant.mm.model, plant.mm.data
    work = copy.copy(d)
    total = 0.0
    for _ in range(steps // 100):
        mujoco.mj_copyData(work, m, d)
        t0 = time.perf_counter()
        for _ in range(100):
            mujoco.mj_step(m, work)
        total += time.perf_counter() - t0
    return total / (steps // 100 * 100)


def timed_run(system: HCTSystem, config: SimConfig) -> tuple[RunResult, TimedPlant]:
    """``run(system, config)`` on the plant of :func:`hctctrl.sim.loop.configured_plant`, timed."""
    timed: list[TimedPlant] = []

    def plant(sys_: HCTSystem, cfg: SimConfig, contact: MovingContact,
              frame: TaskFrame) -> Plant:
        timed.append(TimedPlant(configured_plant(sys_, cfg, contact, frame)))
        return timed[-1]

    res = run(system, config, components=Components(plant=plant))
    return res, timed[0]


def _load() -> str:
    return "load average " + ", ".join(f"{v:.2f}" for v in os.getloadavg())


def real_time(duration: float, repeat: int) -> None:
    """Closed-loop real-time factor of both plants, and where a tick's time goes."""
    system = models.paper_planar()
    names = ("lightweight", "mujoco")
    settle = min(7.0, duration / 2)

    def config(plant: str) -> SimConfig:
        return SimConfig(duration=duration, settle=settle, plant=plant, **HONEST_MODELS)

    print(f"real-time part: {_load()} (start)")
    rtf: dict[str, list[float]] = {name: [] for name in names}
    cpu: dict[str, list[float]] = {name: [] for name in names}
    for _ in range(repeat):
        for name in names:
            clock = CpuClock()
            res = build(system, config(name), label="hct").run([clock])
            rtf[name].append(res.summary["real_time_factor"])
            cpu[name].append(len(res.log["t"]) * 1e-3 / (clock.end - clock.start))
    print("| plant | closed-loop real-time factor at 1 kHz, wall (median) | runs | "
          "on CPU time (median) | runs |")
    print("|---|---|---|---|---|")
    headline("closed loop at 1 kHz on MuJoCo / on the lightweight plant: real-time factor",
             " / ".join(f"{np.median(rtf[n]):.2f}" for n in ("mujoco", "lightweight")
                        if n in rtf))
    for name in names:
        w, c = rtf[name], cpu[name]
        print(f"| {name} | {np.median(w):.2f} | {', '.join(f'{v:.2f}' for v in w)} | "
              f"{np.median(c):.2f} | {', '.join(f'{v:.2f}' for v in c)} |")
    print()
    print("one more run per plant, its plant calls timed (the wrapper adds ~0.2 us a call):")
    print("| plant | real-time factor | tick [us] | plant step + state [us] | of it mj_step "
          "alone [us] | allocator solve [us] | rest of the loop [us] | infeasible ticks |")
    print("|---|---|---|---|---|---|---|---|")
    for name in names:
        res, timed = timed_run(system, config(name))
        n = len(res.log["t"])
        tick = 1e-3 / res.summary["real_time_factor"] * 1e6  # wall per simulated ms
        plant_us = timed.seconds / n * 1e6
        alloc_us = float(np.sum(res.log["alloc_time"])) / n * 1e6
        inner = timed.plant
        step_alone = (f"{mj_step_alone(inner) * 1e6:.1f}" if isinstance(inner, MujocoPlant)
                      else "")
        print(f"| {name} | {res.summary['real_time_factor']:.2f} | {tick:.1f} | "
              f"{plant_us:.1f} | {step_alone} | {alloc_us:.1f} | "
              f"{tick - plant_us - alloc_us:.1f} | {res.summary['infeasible_ticks']} |")
    print(f"real-time part: {_load()} (end)")


def drift() -> None:
    """Open-loop gap between hctctrl's full model and MuJoCo with its fluid model."""
    system = models.paper_planar()
    lo, hi = system.actuator_bounds()
    rng = np.random.default_rng(13)
    hold = make_allocator("qp", system, None).allocate(Q, system.bias(Q)).f_a
    f_a = np.clip(hold + 0.02 * (hi - lo) * rng.uniform(-1, 1, system.n_a), lo, hi)
    ours = LightweightPlant(system, _far(), CurrentParams(), integrator="rk4")
    ours.reset(Q)
    mm = MujocoModel(system, fluid=True, timestep=1e-3, integrator="implicitfast")
    mm.set_state(Q, np.zeros(system.n_q))
    mm.data.ctrl[:] = f_a
    import mujoco

    print("| t [s] | vehicle position gap [m] | pitch gap [rad] | vehicle moved (ours) [m] |")
    print("|---|---|---|---|")
    for k in range(1, 5001):
        ours.step(f_a, 1e-3)
        mujoco.mj_step(mm.model, mm.data)
        if k in (1000, 2000, 5000):
            q_mj, _ = mm.get_state()
            q = ours.state().q
            print(f"| {k / 1000:g} | {np.linalg.norm(q[:2] - q_mj[:2]):.3f} | "
                  f"{abs(q[2] - q_mj[2]):.3f} | {np.linalg.norm(q[:2] - Q[:2]):.3f} |")


def rigid_mass_matrix(system: HCTSystem) -> np.ndarray:
    """M(q) at :data:`Q` without added mass."""
    return without_added_mass(system).mass_matrix(Q)


def why() -> None:
    """Surge drag at 0.5 m/s and surge acceleration under 100 N, both models, still water."""
    system = _still(models.paper_planar())
    qd = np.array([0.5, 0.0, 0.0, 0.0, 0.0])
    mm = MujocoModel(system, fluid=True)
    import mujoco

    mm.set_state(Q, qd)
    mujoco.mj_forward(mm.model, mm.data)
    drag_mj = -(mm.data.qfrc_passive - mm.data.qfrc_gravcomp)[0]
    drag_ours = system.damping(Q, qd)[0]
    # acceleration from rest under 100 N along x, gravity and buoyancy balanced out
    f = np.zeros(system.n_q)
    f[0] = 100.0
    a_ours = np.linalg.solve(system.mass_matrix(Q), f)[0]
    mm.set_state(Q, np.zeros(system.n_q))
    mujoco.mj_forward(mm.model, mm.data)
    base = mm.data.qacc.copy()
    mm.data.qfrc_applied[0] = 100.0
    mujoco.mj_forward(mm.model, mm.data)
    a_mj = (mm.data.qacc - base)[0]
    a_rigid = np.linalg.solve(rigid_mass_matrix(system), f)[0]
    print("| quantity | hctctrl | MuJoCo (fluid on) | hctctrl, rigid bodies only |")
    print("|---|---|---|---|")
    print(f"| surge drag at 0.5 m/s [N] | {drag_ours:.1f} | {drag_mj:.1f} | 0 |")
    print(f"| surge acceleration under 100 N from rest [m/s^2] | {a_ours:.4f} | {a_mj:.4f} | "
          f"{a_rigid:.4f} |")


def drag_ratios(speeds: tuple[float, ...] = (0.1, 0.5, 1.0)) -> None:
    """MuJoCo's fluid force over hctctrl's drag, per coordinate, still water, at :data:`Q`.

    One coordinate moves at a time (surge x, heave z: the flow across the
    vehicle's 1 m side, pitch, each joint); the force is MuJoCo's passive
    generalized force without the buoyancy children's gravity compensation,
    against ``HCTSystem.damping``.

    Parameters
    ----------
    speeds : tuple of float
        Speeds [m/s or rad/s] of the moving coordinate.
    """
    import mujoco

    system = _still(models.paper_planar())
    mm = MujocoModel(system, fluid=True)
    names = ("surge x [N]", "heave z, across the vehicle [N]", "pitch [N m]",
             *(f"{j.name} [N m]" for j in system.description.joints))
    print("| coordinate | speed | hctctrl | MuJoCo (fluid on) | MuJoCo / hctctrl |")
    print("|---|---|---|---|---|")
    for axis, name in enumerate(names):
        for v in speeds:
            qd = np.zeros(system.n_q)
            qd[axis] = v
            mm.set_state(Q, qd)
            mujoco.mj_forward(mm.model, mm.data)
            ours = float(system.damping(Q, qd)[axis])
            theirs = float(-(mm.data.qfrc_passive - mm.data.qfrc_gravcomp)[axis])
            print(f"| {name} | {v:g} | {ours:.3f} | {theirs:.3f} | {theirs / ours:.2f} |")


@results_page("mujoco_plant", "The MuJoCo plant against the lightweight one")
def main(argv: list[str] | None = None) -> int:
    """Run the three measurements and print Markdown tables."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=20.0, help="simulated time per run [s]")
    p.add_argument("--repeat", type=int, default=3, help="runs per plant")
    add_results_options(p)
    args = p.parse_args(argv)
    quick_sizes(args, p, duration=0.5, repeat=1)
    print(machine())
    real_time(args.duration, args.repeat)
    print()
    drift()
    print()
    why()
    print()
    drag_ratios()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
