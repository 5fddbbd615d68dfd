"""Thruster model: thrust map with forward/reverse asymmetry, dead band, slew limit, motor lag.

Per thruster, each control tick (``sim.actuators._kernels.thruster_step``):

1. the commanded thrust ``T_d`` is clipped to the description's limits (the
   allocator's bounds, which it knows);
2. the driver turns it into a normalised speed command ``u`` in [-1, 1] by
   inverting the *nominal* thrust map ``T = K_f u|u|`` (forward) or
   ``K_r u|u|`` (reverse), the quadratic law of a fixed-pitch propeller at
   bollard pull;
3. inside the ESC dead band ``|u| < dead_band`` the motor does not turn;
4. ``u`` is rate limited to ``slew`` per second (the driver's ramp);
5. the propeller speed follows it with a first-order lag ``tau`` (motor and
   propeller inertia);
6. thrust ``= gain * K n|n|`` with ``n`` the speed, ``K = K_f`` or ``K_r`` by
   sign, and ``gain`` the true thruster's gain, which the allocator does not
   know (:mod:`sim.truth`).

Defaults, typical of an electric ROV thruster of the 50-100 N class:

* reverse/forward ratio 0.8 (Blue Robotics T200 performance charts: about
  5.1 kgf forward and 4.1 kgf reverse at 16 V); the paper's symmetric
  +-75 N limits are read as the *allowed* range, so full reverse gives 75 N
  and full forward 75 / 0.8 = 93.75 N, of which the allocator uses 75;
* ESC dead band 6.25 % of the command (T200 Basic ESC: +-25 us around
  1500 us on a +-400 us range), i.e. thrusts under about 0.4 N are lost;
* motor lag 0.1 s (Yoerger, Cooke and Slotine, IEEE J. Oceanic Eng. 15(3),
  1990, measured 0.1-0.3 s thrust responses on ROV thrusters);
* slew limit 4 per second (full reverse to full forward in 0.5 s), a usual
  driver ramp setting, not a datasheet value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hctctrl.sim.plants.base import PlantState


@dataclass(frozen=True)
class ThrusterParams:
    """Thruster model parameters (module notes) [-, 1/s, s]."""

    reverse_ratio: float = 0.8
    dead_band: float = 0.0625
    slew: float = 4.0
    tau: float = 0.1


class ThrusterModel:
    """The thrusters' slice of ``f_a`` (implements :class:`sim.actuators.base.ActuatorModel`).

    Parameters
    ----------
    lower, upper : numpy.ndarray
        Allowed thrust per thruster [N] (the description's, the allocator's bounds).
    params : ThrusterParams
    gain : numpy.ndarray, optional
        True gain per thruster (default 1).
    """

    def __init__(self, lower: np.ndarray, upper: np.ndarray, params: ThrusterParams,
                 gain: np.ndarray | None = None) -> None:
        self.p = params
        self.lower = np.array(lower, dtype=float)
        self.upper = np.array(upper, dtype=float)
        n = self.lower.shape[0]
        r = params.reverse_ratio
        # full forward K_f, full reverse K_r = r K_f; both allowed limits reachable
        self.k_fwd = np.maximum(np.maximum(self.upper, 0.0), np.maximum(-self.lower, 0.0) / r)
        self.k_fwd = np.maximum(self.k_fwd, 1e-9)
        self.k_rev = r * self.k_fwd
        self.gain = np.ones(n) if gain is None else np.array(gain, dtype=float)
        self.u_slew = np.zeros(n)
        self.speed = np.zeros(n)
        self.f = np.zeros(n)
        self._dt = -1.0
        self._alpha = 0.0
        from hctctrl.sim.actuators._kernels import (
            thruster_step,  # lazy: numba only when a loop runs
        )

        self._kernel = thruster_step
        ro = np.zeros(n)
        ro.setflags(write=False)
        for cmd in (np.zeros(n), ro):  # compile now for both kinds of command arrays
            self._kernel(cmd, 1e-3, self.lower, self.upper, self.k_fwd, self.k_rev,
                         params.dead_band, params.slew, 0.0, self.gain, np.zeros(n),
                         np.zeros(n), np.zeros(n))

    def speed_for(self, thrust: np.ndarray) -> np.ndarray:
        """Normalised propeller speed that gives ``thrust`` on the nominal map [-]."""
        t = np.clip(np.asarray(thrust, dtype=float), self.lower, self.upper)
        return np.where(t >= 0, np.sqrt(np.maximum(t, 0) / self.k_fwd),
                        -np.sqrt(np.maximum(-t, 0) / self.k_rev))

    def reset(self, applied0: np.ndarray) -> np.ndarray:
        """Start spinning at the speed of ``applied0`` (nominal map); the true thrust then."""
        n = self.speed_for(applied0)
        self.u_slew[:] = n
        self.speed[:] = n
        k = np.where(n >= 0, self.k_fwd, self.k_rev)
        self.f = self.gain * k * n * np.abs(n)
        return self.f

    def step(self, command: np.ndarray, dt: float, state: PlantState) -> np.ndarray:
        """Advance by ``dt`` [s] towards ``command`` [N]; the applied thrust [N]."""
        if dt != self._dt:
            self._alpha = float(1.0 - np.exp(-dt / self.p.tau))
            self._dt = dt
        self._kernel(command, dt, self.lower, self.upper, self.k_fwd, self.k_rev,
                     self.p.dead_band, self.p.slew, self._alpha, self.gain, self.u_slew,
                     self.speed, self.f)
        return self.f
