"""Thruster model: thrust map with forward/reverse asymmetry, dead band, slew limit, motor lag.

Per thruster, each control tick (``hctctrl.sim.actuators._kernels.thruster_step``; the
constants in :attr:`ThrusterModel.model`, what a step writes in :attr:`ThrusterModel.data`,
one record per thruster each):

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
   know (:mod:`hctctrl.sim.truth`).

The parameters are the description's, per thruster
(:class:`hctctrl.model.actuator_dynamics.ThrusterDynamics`, ``Thruster.dynamics``:
reverse/forward ratio, dead band, slew rate, motor lag), with defaults typical
of an electric ROV thruster of the 50-100 N class, sources named there; the
description's symmetric limits are read as the *allowed* range, so with the
default ratio 0.8 full reverse gives 75 N and full forward 75 / 0.8 = 93.75 N,
of which the allocator uses 75.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hctctrl.model.actuator_dynamics import ThrusterDynamics
from hctctrl.sim.plants.base import PlantState


class ThrusterModel:
    """The thrusters' slice of ``f_a`` (an :class:`hctctrl.sim.actuators.base.ActuatorModel`).

    Parameters
    ----------
    lower, upper : numpy.ndarray
        Allowed thrust per thruster [N] (the description's, the allocator's bounds).
    dynamics : sequence of ThrusterDynamics
        Per thruster (``Thruster.dynamics`` of the description).
    gain : numpy.ndarray, optional
        True gain per thruster (default 1).
    """

    def __init__(self, lower: np.ndarray, upper: np.ndarray,
                 dynamics: Sequence[ThrusterDynamics], gain: np.ndarray | None = None) -> None:
        from hctctrl.sim.actuators import _kernels  # lazy: numba only when a loop runs

        lower, upper = np.array(lower, dtype=float), np.array(upper, dtype=float)
        n = lower.shape[0]
        if len(dynamics) != n:
            raise ValueError(f"dynamics has {len(dynamics)} entries for {n} thrusters; give "
                             "one ThrusterDynamics per thruster")
        r = np.array([d.reverse_ratio for d in dynamics], dtype=float)
        #: The thrusters' constants, one :data:`~hctctrl.sim.actuators._kernels.THRUSTER_MODEL`
        #: record per thruster (built here, only read by the steps).
        self.model = np.zeros(n, dtype=_kernels.THRUSTER_MODEL)
        m = self.model
        m["lower"], m["upper"] = lower, upper
        m["dead_band"] = [d.dead_band for d in dynamics]
        m["slew"] = [d.slew_rate for d in dynamics]
        # full forward K_f, full reverse K_r = r K_f; both allowed limits reachable
        k_fwd = np.maximum(np.maximum(upper, 0.0), np.maximum(-lower, 0.0) / r)
        m["k_fwd"] = np.maximum(k_fwd, 1e-9)
        m["k_rev"] = r * m["k_fwd"]
        m["gain"] = 1.0 if gain is None else np.array(gain, dtype=float)
        #: Motor and propeller lag per thruster [s] (``alpha`` in :attr:`data` follows it).
        self.tau = np.array([d.time_constant for d in dynamics], dtype=float)
        #: What a step writes, one :data:`~hctctrl.sim.actuators._kernels.THRUSTER_DATA`
        #: record per thruster: the slew-limited speed command, the speed, the lag's alpha.
        self.data = np.zeros(n, dtype=_kernels.THRUSTER_DATA)
        # named views of the fields (writing one writes the record)
        self.lower, self.upper = m["lower"], m["upper"]
        self.k_fwd, self.k_rev, self.gain = m["k_fwd"], m["k_rev"], m["gain"]
        self.dead_band, self.slew = m["dead_band"], m["slew"]
        self.u_slew, self.speed = self.data["u_slew"], self.data["speed"]
        self.f = np.zeros(n)
        self._dt = -1.0  # the step whose alpha the data holds
        self._kernel = _kernels.thruster_step
        ro = np.zeros(n)
        ro.setflags(write=False)
        for cmd in (np.zeros(n), ro):  # compile now for both kinds of command arrays
            self._kernel(self.model, np.zeros(n, dtype=_kernels.THRUSTER_DATA), cmd, 1e-3,
                         np.zeros(n))

    def speed_for(self, thrust: np.ndarray) -> np.ndarray:
        """Normalised propeller speed that gives ``thrust`` on the nominal map [-].

        Parameters
        ----------
        thrust : np.ndarray
            Thrust (n_t,) [N].
        """
        t = np.clip(np.asarray(thrust, dtype=float), self.lower, self.upper)
        return np.where(t >= 0, np.sqrt(np.maximum(t, 0) / self.k_fwd),
                        -np.sqrt(np.maximum(-t, 0) / self.k_rev))

    def reset(self, applied0: np.ndarray) -> np.ndarray:
        """Start spinning at the speed of ``applied0`` (nominal map); the true thrust then.

        Parameters
        ----------
        applied0 : np.ndarray
            Applied values at the start (n,) [N, N m].
        """
        n = self.speed_for(applied0)
        self.u_slew[:] = n
        self.speed[:] = n
        k = np.where(n >= 0, self.k_fwd, self.k_rev)
        self.f = self.gain * k * n * np.abs(n)
        return self.f

    def step(self, command: np.ndarray, dt: float, state: PlantState) -> np.ndarray:
        """Advance by ``dt`` [s] towards ``command`` [N]; the applied thrust [N].

        Parameters
        ----------
        command : np.ndarray
            Commanded values (n,) [N, N m].
        dt : float
            Time step [s].
        state : PlantState
            The plant's true state.
        """
        if dt != self._dt:
            self.data["alpha"] = 1.0 - np.exp(-dt / self.tau)
            self._dt = dt
        self._kernel(self.model, self.data, command, dt, self.f)
        return self.f
