"""The plant: planar HCT-UVMS dynamics (eq. 2) with actuators, contact and current.

``M(q) qdd + C qd + D(q, qd, zeta) + Q(q) + J_e^T f_e = J_a^T(q) f_applied``, where
``f_applied`` comes out of :class:`sim.actuators.Actuators` and ``f_e = (0, -F)``
is the force the tip applies to the pad of :mod:`sim.environment`.
"""

from __future__ import annotations

import numpy as np

from hctctrl.model.system import HCTSystem
from sim.actuators import Actuators
from sim.environment import CurrentParams, MovingContact, current_at
from sim.integrator import INTEGRATORS


class Plant:
    """State ``(q, qd)`` integrated with a fixed step."""

    def __init__(self, system: HCTSystem, q0: np.ndarray, actuators: Actuators,
                 contact: MovingContact, current: CurrentParams,
                 integrator: str = "semi_implicit_euler") -> None:
        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator = {integrator!r} is unknown; use {sorted(INTEGRATORS)}")
        self.system = system
        self.ev = system.dynamics_evaluator()
        self.q = np.array(q0, dtype=float)
        self.qd = np.zeros(system.n_q)
        self.act = actuators
        self.contact = contact
        self.current_params = current
        self.base_current = np.array(system.description.environment.current, dtype=float)
        self.step_fn = INTEGRATORS[integrator]
        self._jat = np.zeros((system.n_q, system.n_a))
        system._act.fill_constant(self._jat)
        system._act.fill(self.q, self._jat)  # also compiles the kernel before the loop
        self.t = 0.0
        self.f_applied = actuators.f
        self.contact_force = 0.0
        self.x_e = np.zeros(2)
        self._cache: tuple | None = None
        self._f_e = np.zeros(2)
        self._steps = 0

    def observe(self) -> tuple[np.ndarray, float]:
        """Tip position [m] and contact force along s [N] at the current state and time.

        The model evaluation is kept for the next :meth:`step` (semi-implicit
        Euler then costs one evaluation per step).
        """
        out = self.ev.evaluate(self.q, self.qd)
        self._cache = (self.q, self.qd, out)
        _, _, x_e, j_e, _ = out
        self.x_e = x_e
        self.contact_force = self.contact.force(self.t, x_e, j_e @ self.qd)
        return x_e, self.contact_force

    def _acc(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        c = self._cache
        if c is not None and c[0] is q and c[1] is qd:
            terms = c[2]
            f = self.contact_force
        else:
            terms = self.ev.evaluate(q, qd)
            f = self.contact.force(self.t, terms[2], terms[3] @ qd)
        self.system._act.fill(q, self._jat)
        self._f_e[1] = -f  # the tip pushes the pad along s = (0, -1)
        return self.ev.acceleration(terms, self._jat, self.f_applied, self._f_e)

    def step(self, command: np.ndarray, dt: float) -> None:
        """Advance by ``dt`` [s] with the actuator ``command``."""
        if self.current_params.amplitude:
            cur = current_at(self.base_current, self.current_params, self.t)
            self.ev.current = (cur[0], cur[1])
            self._cache = None
        self.f_applied = self.act.step(command, dt)
        self.q, self.qd = self.step_fn(self._acc, self.q, self.qd, dt)
        self._cache = None
        self._steps += 1
        self.t = self._steps * dt  # exact multiples: the task reference is cached per time
