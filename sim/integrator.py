"""Fixed-step integrators for ``qdd = f(q, qd)``.

* :func:`semi_implicit_euler` (default): ``qd += dt qdd(q, qd); q += dt qd``.
  First order, symplectic for conservative systems, one model call per step.
* :func:`rk4`: classical fourth order, four model calls per step.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Accel = Callable[[np.ndarray, np.ndarray], np.ndarray]


def semi_implicit_euler(
    acc: Accel, q: np.ndarray, qd: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """One semi-implicit (symplectic) Euler step of ``dt`` [s]."""
    qd_new = qd + dt * acc(q, qd)
    return q + dt * qd_new, qd_new


def rk4(acc: Accel, q: np.ndarray, qd: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """One classical Runge-Kutta step of ``dt`` [s]."""
    k1q, k1v = qd, acc(q, qd)
    k2q, k2v = qd + 0.5 * dt * k1v, acc(q + 0.5 * dt * k1q, qd + 0.5 * dt * k1v)
    k3q, k3v = qd + 0.5 * dt * k2v, acc(q + 0.5 * dt * k2q, qd + 0.5 * dt * k2v)
    k4q, k4v = qd + dt * k3v, acc(q + dt * k3q, qd + dt * k3v)
    return (
        q + dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q),
        qd + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
    )


INTEGRATORS: dict[str, Callable[..., tuple[np.ndarray, np.ndarray]]] = {
    "semi_implicit_euler": semi_implicit_euler,
    "rk4": rk4,
}
