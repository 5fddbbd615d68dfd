"""The circular force-contact task and the choice of a capable posture.

Reference: the end-effector goes once around a circle of radius ``radius`` in
the x-z plane, starting at its initial position (the circle's centre is
``radius`` behind it along -x, as in :func:`hctctrl.capability.circle_path`),
after a hold of ``t_hold`` seconds; the angular speed ramps up smoothly over
``t_ramp`` seconds, so the reference has continuous velocity. The task force
is ``F_d`` along ``s = (0, -1)`` everywhere.

Redundancy (n_q - n_e = 3 here) is resolved with the force capability
(:mod:`hctctrl.capability`): :func:`capable_posture` searches the vehicle pitch
and the joint angles, within an attitude envelope, for the posture with the
largest alpha_M along s whose range also contains F_d; the controller then
holds that posture in the null space of the task while the vehicle translates.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from hctctrl.capability import end_effector_force_set
from hctctrl.model.system import HCTSystem


@dataclass(frozen=True)
class TaskParams:
    """Circle and timing [m, s]; attitude envelope of the posture search [rad]."""

    radius: float = 1.0
    period: float = 40.0
    t_hold: float = 2.0
    t_ramp: float = 4.0
    pitch_limit: float = 0.35
    joint_limit: float = 2.0


class CircleTask:
    """Reference position, velocity and acceleration on the circle."""

    def __init__(self, start: np.ndarray, params: TaskParams) -> None:
        self.p = params
        self.centre = np.asarray(start, dtype=float) - np.array([params.radius, 0.0])
        self.omega = 2.0 * math.pi / params.period
        self._t_cached = math.nan
        self._cached = self._reference(0.0)

    def angle(self, t: float) -> tuple[float, float, float]:
        """Circle parameter, its rate and acceleration at time ``t``."""
        p = self.p
        s = t - p.t_hold
        if s <= 0.0:
            return 0.0, 0.0, 0.0
        if s < p.t_ramp:  # smooth ramp of the rate: w(s) = omega (3 x^2 - 2 x^3), x = s / T
            x = s / p.t_ramp
            rate = self.omega * (3 * x * x - 2 * x**3)
            ang = self.omega * p.t_ramp * (x**3 - 0.5 * x**4)
            acc = self.omega * (6 * x - 6 * x * x) / p.t_ramp
            return ang, rate, acc
        ang0 = self.omega * p.t_ramp * 0.5
        return ang0 + self.omega * (s - p.t_ramp), self.omega, 0.0

    def reference(self, t: float) -> np.ndarray:
        """(3, 2) rows ``x_ref, xd_ref, xdd_ref`` at time ``t`` [m, m/s, m/s^2].

        The last one is cached (the pad and the controller ask for the same
        time): do not modify it.
        """
        if t == self._t_cached:
            return self._cached
        self._t_cached = t
        self._cached = self._reference(t)
        return self._cached

    def _reference(self, t: float) -> np.ndarray:
        a, w, al = self.angle(t)
        r = self.p.radius
        c, s = math.cos(a), math.sin(a)
        ref = np.array([[self.centre[0] + r * c, self.centre[1] + r * s],
                        [-r * w * s, r * w * c],
                        [-r * al * s - r * w * w * c, r * al * c - r * w * w * s]])
        return ref

    def z_ref(self, t: float) -> tuple[float, float]:
        """Vertical reference and its rate (drives the contact pad)."""
        ref = self.reference(t)
        return float(ref[0, 1]), float(ref[1, 1])


def capable_posture(system: HCTSystem, q_start: np.ndarray, force: float,
                    params: TaskParams, steps: int = 9) -> tuple[np.ndarray, float]:
    """Posture (pitch, joints) with the largest alpha_M along s = (0, -1) containing ``force``.

    A grid search over pitch in ``[-pitch_limit, pitch_limit]`` and each joint in
    ``[-joint_limit, joint_limit]``, F_e at static equilibrium with the current
    drag. Returns the configuration (vehicle position of ``q_start``) and its
    alpha_M [N]; if no posture contains ``force``, the one with the largest
    alpha_M.
    """
    pitches = np.linspace(-params.pitch_limit, params.pitch_limit, steps)
    joints = [np.linspace(-params.joint_limit, params.joint_limit, steps)] * system.n_m
    best_q, best_a, best_ok = q_start.copy(), -np.inf, False
    s = np.array([0.0, -1.0])
    for combo in itertools.product(pitches, *joints):
        q = q_start.copy()
        q[2] = combo[0]
        q[3:] = combo[1:]
        lo, hi = end_effector_force_set(system, q).ray_range(s)
        if not np.isfinite(hi):
            continue
        ok = lo <= force <= hi
        if (ok and not best_ok) or (ok == best_ok and hi > best_a):
            best_q, best_a, best_ok = q, hi, ok
    return best_q, float(best_a)
