"""Actuator dynamics: what the plant actually receives from the commands.

* thrusters: first-order lag (time constant ``tau_thruster``) then saturation;
* winches: tension tracks the command with a first-order lag
  (``tau_winch``); a cable can only pull, so the tension never goes below 0
  whatever is commanded, and never above its rated maximum;
* joint motors: first-order lag ``tau_joint``, saturated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hctctrl.model.system import HCTSystem


@dataclass(frozen=True)
class ActuatorParams:
    """Time constants [s] of the actuator lags."""

    tau_thruster: float = 0.05
    tau_winch: float = 0.10
    tau_joint: float = 0.005


class Actuators:
    """First-order lagged actuators with saturation; state ``f`` is the applied f_a."""

    def __init__(self, system: HCTSystem, params: ActuatorParams, f0: np.ndarray) -> None:
        kinds = np.array(system.actuator_kinds)
        tau = np.where(kinds == "thruster", params.tau_thruster,
                       np.where(kinds == "cable", params.tau_winch, params.tau_joint))
        self.tau = tau
        lo, hi = system.actuator_bounds()
        self.lower = np.where(kinds == "cable", 0.0, lo)  # a cable never pushes
        self.upper = hi.copy()
        self.f = np.clip(np.asarray(f0, dtype=float), self.lower, self.upper)
        self._alpha: np.ndarray | None = None
        self._dt = -1.0

    def step(self, command: np.ndarray, dt: float) -> np.ndarray:
        """Advance the lags by ``dt`` [s] towards ``command``; returns the applied forces."""
        if dt != self._dt:
            self._alpha = 1.0 - np.exp(-dt / self.tau)  # exact discretisation of the lag
            self._dt = dt
        self.f += self._alpha * (command - self.f)
        np.clip(self.f, self.lower, self.upper, out=self.f)
        return self.f
