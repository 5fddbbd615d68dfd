"""The lightweight plant: planar HCT-UVMS dynamics (eq. 2) with contact and current.

``M(q) qdd + C qd + D(q, qd, zeta) + Q(q) + J_e^T f_e = J_a^T(q) f_applied``, where
``f_applied`` comes from :mod:`hctctrl.sim.actuators` (through the loop) and ``f_e`` is
the force the tip applies to the pad of :mod:`hctctrl.sim.environment`, along ``s``.
A joint with limits stops at them (:mod:`hctctrl.sim.joint_limits`).
The model is the controller's own (:meth:`hctctrl.HCTSystem.dynamics_evaluator`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hctctrl.exceptions import ConfigurationError
from hctctrl.model.system import HCTSystem
from hctctrl.sim.environment import CurrentParams, MovingContact, current_at
from hctctrl.sim.frames import PLANAR, TaskFrame
from hctctrl.sim.integrator import DEFAULT_INTEGRATOR, INTEGRATORS, semi_implicit_euler
from hctctrl.sim.joint_limits import JointStops
from hctctrl.sim.plants.base import PlantState
from hctctrl.sim.plants.catenary import CatenaryCables


class LightweightPlant:
    """State ``(q, qd)`` integrated with a fixed step (a :class:`hctctrl.sim.plants.base.Plant`).

    Parameters
    ----------
    system : HCTSystem
        A planar system (its dynamics are the plant's).
    contact : MovingContact
        The pad the tip presses.
    current : CurrentParams
        Optional slow variation of the description's sea current.
    integrator : str
        One of :data:`hctctrl.sim.integrator.INTEGRATORS`. ``"rk4"`` runs the four
        stages in one compiled call (:meth:`hctctrl.model.evaluator.TermsEvaluator.rk4_step`),
        with the actuator and contact forces held over the step (a zero-order
        hold, like the commands); ``"semi_implicit_euler"`` calls the model once
        per step (:func:`hctctrl.sim.integrator.semi_implicit_euler`).
    frame : TaskFrame
        Task direction of the contact force.
    current_schedule : callable, optional
        ``t -> (x, z)`` water current [m/s] (e.g. :meth:`hctctrl.sim.truth.SlowCurrent.at`);
        replaces ``current``'s variation.
    cables : CatenaryCables, optional
        The ropes' catenaries (:mod:`hctctrl.sim.plants.catenary`): their columns
        replace the straight cables' in the plant's J_a^T; None: straight (eq. 6).
    """

    name = "lightweight"

    def __init__(self, system: HCTSystem, contact: MovingContact, current: CurrentParams,
                 integrator: str = DEFAULT_INTEGRATOR, frame: TaskFrame = PLANAR,
                 current_schedule: Callable[[float], tuple[float, float]] | None = None,
                 cables: CatenaryCables | None = None) -> None:
        if integrator not in INTEGRATORS:
            raise ConfigurationError(f"integrator = {integrator!r} is unknown; use "
                                     f"{sorted(INTEGRATORS)}")
        self.system = system
        self.frame = frame
        self.ev = system.dynamics_evaluator()
        self.contact = contact
        self.current_params = current
        self.base_current = np.array(system.description.environment.current, dtype=float)
        # RK4 in one compiled call (planar and spatial evaluators)
        self.compiled_rk4 = integrator == "rk4"
        self.current_schedule = current_schedule
        self.cables = cables
        self._tau = np.zeros(system.n_q)
        # J_a^T: the constant entries once; also compiles the kernel before the loop
        self._actuation = system.actuation  # the public per-tick J_a^T interface
        self._jat = np.empty((system.n_q, system.n_a))
        self._actuation.fill_constant(self._jat)
        self._actuation.fill(system.default_configuration(), self._jat)
        self.f_applied = np.zeros(system.n_a)
        # joint stops (hctctrl.sim.joint_limits): applied after each step when a joint has limits
        self._stops = JointStops(system, np.arange(system.n_q)[frame.joints])
        self.reset(system.default_configuration())

    def reset(self, q: np.ndarray, qd: np.ndarray | None = None, t: float = 0.0) -> None:
        """Start from ``q`` [m, rad] and ``qd`` (default zero) at time ``t`` [s].

        Parameters
        ----------
        q : np.ndarray
            Initial configuration (n_q,) [m, rad].
        qd : np.ndarray | None, optional
            Initial velocity (n_q,) [m/s, rad/s]; None: zero.
        t : float, optional
            Simulated time [s].
        """
        self.q = np.array(q, dtype=float)
        self.qd = np.zeros(self.system.n_q) if qd is None else np.array(qd, dtype=float)
        self._t0 = float(t)
        self._steps = 0
        self.t = self._t0
        self._cache: tuple | None = None
        self._state: PlantState | None = None
        if self.current_schedule is not None:
            self.ev.current = self.current_schedule(self.t)

    def state(self) -> PlantState:
        """Tip position, velocity and contact force at the current state and time.

        The model evaluation is kept for the next :meth:`step` (semi-implicit
        Euler then costs one evaluation per step).
        """
        if self._state is None:
            q, qd = self.q, self.qd
            out = self.ev.evaluate(q, qd)
            x_e, j_e = out[2], out[3]
            v_e = j_e @ qd
            f_e = self.frame.force_vector(self.contact.force(self.t, x_e, v_e))
            self._cache = (q, qd, out, f_e)
            self._state = PlantState(self.t, q, qd, x_e, v_e, f_e)
        return self._state

    def _acc(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        c = self._cache
        if c is not None and c[0] is q and c[1] is qd:
            terms, f_e = c[2], c[3]
        else:
            terms = self.ev.evaluate(q, qd)
            f_e = self.frame.force_vector(self.contact.force(self.t, terms[2], terms[3] @ qd))
        self._actuation.fill(q, self._jat)
        if self.cables is not None:
            self.cables.patch(q, self.f_applied, self._jat)
        return self.ev.acceleration(terms, self._jat, self.f_applied, f_e)

    def step(self, applied: np.ndarray, dt: float) -> None:
        """Advance by ``dt`` [s] under the applied actuator forces (n_a,) [N, N m].

        Parameters
        ----------
        applied : np.ndarray
            Applied actuator forces (n_a,) [N, N m], in f_a order.
        dt : float
            Time step [s].
        """
        if self.current_schedule is None and self.current_params.amplitude:
            cur = current_at(self.base_current, self.current_params, self.t)
            self.ev.current = tuple(cur)
            self._cache = None
            self._state = None
        self.f_applied = applied
        if self.compiled_rk4:
            st = self.state()  # contact force at the start of the step
            terms = self._cache[2]  # type: ignore[index] # evaluate(q, qd), this step's water
            self.system.actuation_matrix_into(self.q, self._jat)
            if self.cables is not None:
                self.cables.patch(self.q, applied, self._jat)
            np.dot(self._jat, applied, out=self._tau)
            self._tau -= terms[3].T @ st.contact  # tau = J_a^T f_a - J_e^T f_e
            # RK4, its first stage from the terms state() evaluated (the same numbers)
            self.q, self.qd = self.ev.rk4_step_from(self.q, self.qd, self._tau, dt, terms)
        else:
            self.q, self.qd = semi_implicit_euler(self._acc, self.q, self.qd, dt)
        if self._stops.active:
            self._stops.apply(self.q, self.qd)
        self._cache = None
        self._state = None
        self._steps += 1
        self.t = self._t0 + self._steps * dt  # exact multiples: the task reference is cached
        if self.current_schedule is not None:  # the water of the next step
            self.ev.current = self.current_schedule(self.t)
