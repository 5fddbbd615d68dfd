"""Configuration paths: the case study's end-effector circle by minimum-norm kinematics."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hctctrl._validation import FloatArray, as_float, as_vector
from hctctrl.exceptions import CapabilityError
from hctctrl.model.system import HCTSystem


@dataclass(frozen=True)
class CirclePath:
    """A configuration path whose end-effector follows a circle.

    Attributes
    ----------
    q : numpy.ndarray
        (k, n_q) configurations [m, rad].
    x_e : numpy.ndarray
        (k, n_e) end-effector targets on the circle [m].
    angle : numpy.ndarray
        (k,) circle parameter [rad].
    centre : numpy.ndarray
        Circle centre [m].
    radius : float
        [m].
    max_error : float
        Largest end-effector distance to its target after correction [m].
    """

    q: FloatArray
    x_e: FloatArray
    angle: FloatArray
    centre: FloatArray
    radius: float
    max_error: float


def circle_point(centre: FloatArray, radius: float, angle: Any) -> FloatArray:
    """Points of the circle ``centre + radius (cos a, sin a)`` in the x-z plane [m]."""
    a = np.asarray(angle, dtype=float)
    return np.stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)], axis=-1)


def _correct(system: HCTSystem, q: FloatArray, target: FloatArray, tol: float) -> FloatArray:
    for _ in range(50):
        p, je = system.end_effector(q)
        err = target - p
        if float(np.linalg.norm(err)) <= tol:
            return q
        q = q + np.linalg.pinv(je) @ err  # minimum-norm correction
    raise CapabilityError(
        f"the end-effector cannot reach {target.tolist()} from q = {q.tolist()} (error "
        f"{float(np.linalg.norm(err)):.3g} m after 50 corrections); use a smaller radius"
    )


def circle_path(
    system: HCTSystem,
    q0: Any = None,
    radius: float = 1.0,
    n_points: int = 360,
    substeps: int = 10,
    tol: float = 1e-9,
) -> CirclePath:
    """The paper's circular end-effector path turned into configurations (Section V).

    The circle lies in the x-z plane, starts at the end-effector position of
    ``q0`` (default: the system's default configuration) and has its centre
    ``radius`` behind it along -x, so ``x_e(a) = centre + radius (cos a, sin a)``
    with ``a`` from 0 to ``2 pi`` (excluded). Each step integrates the
    minimum-norm differential kinematics ``dq = J_e^+ dx_e`` over ``substeps``
    sub-steps, then corrects with minimum-norm Newton steps until the
    end-effector is within ``tol`` [m] of the circle.
    """
    if system.n_e != 2:
        raise CapabilityError("circle_path is defined for planar systems (n_e = 2)")
    r = as_float("radius", radius, CapabilityError)
    if r <= 0:
        raise CapabilityError(f"radius = {r} m must be positive")
    if int(n_points) < 2:
        raise CapabilityError(f"n_points = {n_points} must be >= 2")
    q = system.default_configuration().copy() if q0 is None else as_vector(
        "q0", q0, system.n_q, CapabilityError
    ).copy()
    start = system.end_effector_position(q)
    centre = start - np.array([r, 0.0])
    angles = np.linspace(0.0, 2.0 * np.pi, int(n_points), endpoint=False)
    qs = np.empty((angles.size, system.n_q))
    targets = circle_point(centre, r, angles)
    qs[0] = q
    worst = 0.0
    for i in range(1, angles.size):
        for a in np.linspace(angles[i - 1], angles[i], substeps + 1)[1:]:
            _, je = system.end_effector(q)
            tangent = r * np.array([-np.sin(a), np.cos(a)])
            q = q + np.linalg.pinv(je) @ (tangent * (angles[i] - angles[i - 1]) / substeps)
        q = _correct(system, q, targets[i], tol)
        qs[i] = q
        worst = max(worst, float(np.linalg.norm(system.end_effector_position(q) - targets[i])))
    return CirclePath(qs, targets, angles, centre, r, worst)
