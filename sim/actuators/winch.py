"""Winch model: a tension loop of finite bandwidth on a winch with inertia and an elastic cable.

Per cable (``hctctrl.sim.actuators._kernels.winch_tick``, ``substeps`` semi-implicit
Euler steps per control tick; the constants in :attr:`WinchModel.model`, what a step
writes in :attr:`WinchModel.data`, one record per cable each):

* **cable**: a linear spring of axial stiffness ``EA / L0`` on the unstretched
  free length ``L0`` paid out; tension ``T = EA (L - L0) / L0`` when taut,
  0 when slack, with ``L`` the geometric length from the winch exit A_j to
  the attachment B_j of the *true* system (linear in time over a tick, from
  the plant's state);
* **winch**: drum radius ``r``, inertia ``J`` (drum, gearbox and motor
  reflected to the drum), viscous friction ``b``:
  ``J omega_dot = r T - tau_m - b omega``, ``L0_dot = r omega`` (positive
  omega pays out);
* **tension loop**: ``tau_m = r (T_d + K_p e + K_i int e + K_d de/dt)``,
  ``e = T_d - T`` on the measured tension (a load cell at the exit), with the
  motor torque limited to ``torque_factor * r * f_max`` (the integral stops
  while the torque is saturated); ``T_d`` is the command clipped to
  ``[0, f_max]``.

For a fixed vehicle the loop is a second-order system with natural
frequency ``sqrt(EA r^2 (1 + K_p) / (L0 J))``: about 45 rad/s (7 Hz) for the
paper's 27 m cables with the defaults, damping ratio about 0.7.

The winch, drive and rope parameters are the description's, per cable
(:class:`hctctrl.model.actuator_dynamics.WinchDynamics`, ``Cable.winch``: EA,
drum radius and inertia, friction, tension-loop gains, torque factor), with
defaults typical of a 1 kN electric winch on 6 mm wire rope, sources named
there (1.9 cm of stretch at 1 kN on 27 m). Only the number of integration
substeps, a property of the simulation, is :class:`WinchParams`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hctctrl.model.system import HCTSystem
from hctctrl.sim.plants.base import PlantState


@dataclass(frozen=True)
class WinchParams:
    """Simulation of the winches: semi-implicit Euler substeps per control tick [-]."""

    substeps: int = 4


class WinchModel:
    """The cables' slice of ``f_a`` (implements :class:`hctctrl.sim.actuators.base.ActuatorModel`).

    Parameters
    ----------
    system : HCTSystem
        The *true* planar system (its cable anchors and attachments, and each
        cable's ``winch`` dynamics).
    params : WinchParams
    """

    def __init__(self, system: HCTSystem, params: WinchParams) -> None:
        from hctctrl.sim.actuators import _kernels  # lazy: numba only when a loop runs

        self.p = params
        cables = system.description.cables
        n = len(cables)
        w = [c.winch for c in cables]  # the description's winch dynamics, per cable

        def row(name: str) -> np.ndarray:
            return np.array([getattr(x, name) for x in w], dtype=float)

        #: The winches' constants, one :data:`~hctctrl.sim.actuators._kernels.WINCH_MODEL`
        #: record per cable (built here, only read by the steps).
        self.model = np.zeros(n, dtype=_kernels.WINCH_MODEL)
        m = self.model
        m["upper"] = [c.f_max for c in cables]
        m["ea"], m["radius"], m["inertia"] = (row("axial_stiffness"), row("drum_radius"),
                                              row("inertia"))
        m["friction"], m["kp"], m["ki"], m["kd"] = (row("friction"), row("kp"), row("ki"),
                                                    row("kd"))
        m["torque_max"] = row("torque_factor") * m["radius"] * m["upper"]
        m["anchor"] = np.array([c.anchor for c in cables], dtype=float).reshape(n, 2)
        m["attach"] = np.array([c.attachment for c in cables], dtype=float).reshape(n, 2)
        #: What a step writes, one :data:`~hctctrl.sim.actuators._kernels.WINCH_DATA` record
        #: per cable: free length, drum rate, tension-loop integral, tension, geometric length
        #: and its rate.
        self.data = np.zeros(n, dtype=_kernels.WINCH_DATA)
        # named views of the fields (writing one writes the record)
        self.anchor, self.attach = (np.ascontiguousarray(m["anchor"]),
                                    np.ascontiguousarray(m["attach"]))
        self.upper, self.ea, self.radius = m["upper"], m["ea"], m["radius"]
        self.free, self.omega = self.data["free"], self.data["omega"]
        self.integ, self.tension = self.data["integ"], self.data["tension"]
        self.f = np.zeros(n)
        self._lengths = _kernels.cable_lengths
        self._kernel = _kernels.winch_tick
        self._pending = True  # the free lengths are set at the first step, from the state
        ro_q, ro_cmd = np.zeros(system.n_q), np.zeros(n)
        ro_q.setflags(write=False)
        ro_cmd.setflags(write=False)
        scratch = np.zeros(n, dtype=_kernels.WINCH_DATA)
        scratch["free"] = 1.0
        # compile now for writable and read-only state and command arrays
        for v in (np.zeros(system.n_q), ro_q):
            for cmd in (np.zeros(n), ro_cmd):
                self._kernel(self.model, scratch.copy(), v, v, cmd, 1e-3, params.substeps,
                             np.zeros(n))
            self.lengths(v, np.zeros(system.n_q))

    def lengths(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Geometric cable lengths [m] and their rates [m/s] at ``(q, qd)`` (vehicle pose).

        The attachment's world point is ``p + R b``, ``R = [[c, s], [-s, c]]``
        (:func:`hctctrl.sim.actuators._kernels.cable_lengths`).

        Parameters
        ----------
        q : np.ndarray
            Configuration (n_q,) [m, rad].
        qd : np.ndarray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        n = self.anchor.shape[0]
        length, rate = np.empty(n), np.empty(n)
        self._lengths(np.asarray(q, dtype=float), np.asarray(qd, dtype=float), self.anchor,
                      self.attach, length, rate)
        return length, rate

    def reset(self, applied0: np.ndarray) -> np.ndarray:
        """Unreachable without a state: call :meth:`reset_at`; here the tension is only stored.

        Parameters
        ----------
        applied0 : np.ndarray
            Applied values at the start (n,) [N, N m].
        """
        self.tension[:] = np.clip(np.asarray(applied0, dtype=float), 0.0, self.upper)
        self._pending = True
        self.f = self.tension.copy()
        return self.f

    def _settle(self, q: np.ndarray) -> None:
        length, _ = self.lengths(q, np.zeros(len(q)))
        # L0 with EA (L - L0) / L0 = T  ->  L0 = EA L / (EA + T)
        self.free[:] = self.ea * length / (self.ea + self.tension)
        self.omega[:] = 0.0
        self.integ[:] = 0.0
        self._pending = False

    def step(self, command: np.ndarray, dt: float, state: PlantState) -> np.ndarray:
        """Advance by ``dt`` [s] towards the commanded tensions [N]; the applied tensions [N].

        Parameters
        ----------
        command : np.ndarray
            Commanded values (n,) [N, N m].
        dt : float
            Time step [s].
        state : PlantState
            The plant's true state.
        """
        if self._pending:
            self._settle(state.q)
        # the lengths at (q, qd), then the substeps: one compiled call
        self._kernel(self.model, self.data, state.q, state.qd, command, dt, self.p.substeps,
                     self.f)
        return self.f
