"""Your own controller in the loop: a PD that moves the vehicle, no force control.

A controller is anything with the members of
:class:`hctctrl.sim.controller_base.Controller`; :class:`ControllerBase` does the
loop's side (the filter's predicted acceleration from the allocation), so a
controller that only computes f_q writes one method, ``law``. This one holds
gravity and buoyancy, feeds the task force forward open loop and puts every
coordinate on a critically damped PD about a target 5 cm ahead of the start:

    f_q = h(q) + J_e^T f_e^d + M_ii (wn^2 (q_target - q) - 2 wn qd)

It runs in :class:`hctctrl.sim.loop.Loop` through ``Components(controller=...)``,
with the built-in filter, allocator, actuators and plant, and its log has the
same channels as the built-in controller's.

Run: ``python examples/user_controller.py --out out/examples`` (``--quick``: 2 s
instead of 6 s).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from hctctrl import models
from hctctrl.allocation.baselines import AnyAllocator
from hctctrl.model.system import HCTSystem
from hctctrl.sim.config import SimConfig
from hctctrl.sim.controller_base import ControllerBase
from hctctrl.sim.frames import TaskFrame
from hctctrl.sim.loop import Components, build

#: Where the PD takes the vehicle: 5 cm forward of the start posture [m, m, rad, rad, rad].
OFFSET = np.array([0.05, 0.0, 0.0, 0.0, 0.0])


class VehiclePD(ControllerBase):
    """A PD about ``target`` with the static terms fed forward (module notes)."""

    def __init__(self, system: HCTSystem, frame: TaskFrame, target: np.ndarray,
                 force: float, wn: float = 3.0) -> None:
        super().__init__(system, frame)
        self.target = np.array(target, dtype=float)
        self.contact_wrench = frame.force_vector(force)  # f_e^d [N]
        inertia = np.diag(system.mass_matrix(self.target))
        self.kp, self.kd = wn * wn * inertia, 2.0 * wn * inertia  # [N/m, N s/m] per coordinate

    def law(self, q: np.ndarray, qd: np.ndarray, force: float, ref: np.ndarray, dt: float,
            disturbance: np.ndarray | None) -> np.ndarray:
        """f_q [N, N m]: compensation, the task force open loop, the PD."""
        static = self.system.bias(q) + self.system.end_effector_jacobian(q).T @ self.contact_wrench
        return static + self.kp * (self.target - q) - self.kd * qd


def vehicle_pd(system: HCTSystem, config: SimConfig, allocator: AnyAllocator, q0: np.ndarray,
               force: float, frame: TaskFrame) -> VehiclePD:
    """The factory the loop calls (:data:`hctctrl.sim.controller_base.ControllerFactory`)."""
    return VehiclePD(system, frame, q0 + OFFSET, force)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Run the PD and the built-in controller, print and plot the vehicle's x; return both."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/examples"), help="figure folder")
    parser.add_argument("--quick", action="store_true", help="2 s instead of 6 s")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    system = models.paper_planar()
    config = SimConfig(duration=2.0 if args.quick else 6.0)
    runs = {"user PD": build(system, config, Components(controller=vehicle_pd),
                             label="user_pd").run(),
            "built-in": build(system, config, label="builtin").run()}
    for name, res in runs.items():
        q = res.log["q"]
        print(f"{name:9s}: x {q[0, 0]:.3f} -> {q[-1, 0]:.3f} m, |pitch - start| max "
              f"{np.max(np.abs(q[:, 2] - q[0, 2])):.4f} rad, status {res.summary['status']}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.2))
    for name, res in runs.items():
        ax.plot(res.log["t"], res.log["q"][:, 0], label=name)
    q0 = runs["user PD"].log["q"][0]
    ax.axhline(q0[0] + OFFSET[0], color="k", ls="--", lw=0.8, label="PD target")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("vehicle x [m]")
    ax.set_title("A user's controller through the Controller protocol")
    ax.legend(loc="best")
    fig.tight_layout()
    figure = args.out / "user_controller.png"
    fig.savefig(figure, dpi=120)
    plt.close(fig)
    return {"figure": figure, "runs": runs, "offset": OFFSET}


if __name__ == "__main__":
    main()
