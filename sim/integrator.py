"""The plant's fixed-step integrators for ``qdd = f(q, qd)``: their names and the Python one.

* ``"rk4"`` (default, :data:`DEFAULT_INTEGRATOR`): classical fourth order, four
  model calls per step, all in one compiled call of the model's own RK4
  (:meth:`hctctrl.model.evaluator.TermsEvaluator.rk4_step`, the one RK4 of the
  package, for planar and spatial chains alike). On the conservative paper
  system (drag, current, gravity and buoyancy off, no actuation) it keeps the
  energy to about 1e-11 over 100 s at 1 ms (tests/sim/test_integrator_energy.py).
* :func:`semi_implicit_euler`: ``qd += dt qdd(q, qd); q += dt qd``. First
  order, one model call per step. It is *not* symplectic here: the map is
  symplectic only for separable Hamiltonians ``T(p) + V(q)``, and M depends on
  q. On the same conservative system it gains about 7 % energy in 100 s at 1 ms.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Accel = Callable[[np.ndarray, np.ndarray], np.ndarray]


def semi_implicit_euler(
    acc: Accel, q: np.ndarray, qd: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """One semi-implicit Euler step of ``dt`` [s] (not symplectic when M depends on q).

    Parameters
    ----------
    acc : Accel
        Acceleration function ``acc(q, qd) -> qdd`` [m/s^2, rad/s^2].
    q : np.ndarray
        Configuration (n_q,) [m, rad].
    qd : np.ndarray
        Generalized velocity (n_q,) [m/s, rad/s].
    dt : float
        Time step [s].
    """
    qd_new = qd + dt * acc(q, qd)
    return q + dt * qd_new, qd_new


DEFAULT_INTEGRATOR = "rk4"
"""The integrator a run uses unless told otherwise (passes the energy test)."""

INTEGRATORS: tuple[str, ...] = ("rk4", "semi_implicit_euler")
"""The integrators a plant accepts: ``rk4`` is the model's compiled step, the other
:func:`semi_implicit_euler` on the evaluator's accelerations."""
