"""Compliant contact for the circular force task, and the sea current.

The contact is a frictionless compliant pad, normal along ``s = (0, -1)``
(up, z points down), that the end-effector presses from below. Its face
moves vertically with the task's reference so that **the same penetration,
hence the same 150 N, is the task at every point of the circle**:

    z_s(t) = z_ref(t) + F_d / k
    penetration p = z_s - z_e   (> 0 when the tip is pressed in)
    F = max(0, k p + c dp/dt)   force the end-effector applies, along s

The tip is free along x (no friction), so the task splits into position
control along the circle's x and force control along s, the classic hybrid
position/force benchmark. A unilateral pad can only push back: if the tip
leaves it the force is zero.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hctctrl.sim.frames import PLANAR, TaskFrame


@dataclass(frozen=True)
class ContactParams:
    """Stiffness [N/m], damping [N s/m] of the pad and the desired force [N]."""

    stiffness: float = 2000.0
    damping: float = 200.0
    force: float = 150.0


class MovingContact:
    """Pad whose face follows ``z_ref(t)`` shifted by the design penetration.

    Parameters
    ----------
    params : ContactParams
        Stiffness, damping and desired force of the pad.
    z_ref : Callable[[float], tuple[float, float]]
        Rest position of the pad and its rate at time t, ``z_ref(t) -> (z, zdot)``.
    frame : TaskFrame, optional
        The frame of the task (its dimension, axes, force direction s).
    """

    def __init__(
        self, params: ContactParams, z_ref: Callable[[float], tuple[float, float]],
        frame: TaskFrame = PLANAR,
    ) -> None:
        self.p = params
        self.z_ref = z_ref
        self.axis = frame.normal_axis  # the world axis along s (z)
        self.offset = params.force / params.stiffness

    def force(self, t: float, x_e: np.ndarray, v_e: np.ndarray) -> float:
        """Force the end-effector applies to the pad along s [N] (>= 0).

        Parameters
        ----------
        t : float
            Simulated time [s].
        x_e : np.ndarray
            End-effector position (dim,) [m].
        v_e : np.ndarray
            End-effector velocity (dim,) [m/s].
        """
        z, zd = self.z_ref(t)
        pen = z + self.offset - float(x_e[self.axis])
        rate = zd - float(v_e[self.axis])
        return max(0.0, self.p.stiffness * pen + self.p.damping * rate)


@dataclass(frozen=True)
class CurrentParams:
    """Sea current: constant part plus an optional slow sinusoidal variation."""

    amplitude: float = 0.0  # [m/s], added along the constant current's direction
    period: float = 60.0  # [s]


def current_at(base: np.ndarray, params: CurrentParams, t: float) -> np.ndarray:
    """Current velocity at time ``t`` [m/s].

    Parameters
    ----------
    base : np.ndarray
        The nominal current (dim,) [m/s].
    params : CurrentParams
        Amplitude and period of the current's variation.
    t : float
        Simulated time [s].
    """
    if params.amplitude == 0.0:
        return base
    n = float(np.linalg.norm(base))
    direction = base / n if n > 0 else np.array([1.0, 0.0])
    return base + params.amplitude * np.sin(2 * np.pi * t / params.period) * direction
