"""Configuration paths along the case study's end-effector circle.

Two ways to turn the paper's 1 m circle into configurations (Section V):

* :func:`circle_path`: minimum-norm differential kinematics ``dq = J_e^+ dx_e``
  (what the paper says it used; every coordinate moves);
* :func:`vehicle_circle_path`: the arm and the vehicle's attitude held fixed,
  the vehicle alone translating around the circle (the tip then traces it
  exactly, since the end-effector moves with the vehicle's position one to one).

:func:`posture` builds the start configuration from a depth, a pitch and an arm
posture.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import FloatArray, as_float, as_int, as_vector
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
        (k, 2) end-effector targets on the circle, (x, z) [m].
    angle : numpy.ndarray
        (k,) circle parameter [rad].
    centre : numpy.ndarray
        Circle centre (x, z) [m].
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


def circle_point(centre: FloatArray, radius: float, angle: ArrayLike) -> FloatArray:
    """Points of the circle ``centre + radius (cos a, sin a)`` in the x-z plane [m].

    Parameters
    ----------
    centre : FloatArray
        Centre of the circle (2,) [m].
    radius : float
        Circle radius [m].
    angle : array_like
        Circle parameter(s) [rad].
    """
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


def _circle_args(
    system: HCTSystem, q0: Any, radius: Any, n_points: Any
) -> tuple[FloatArray, float, FloatArray]:
    """Validated start configuration, radius [m] and circle parameters [rad] of a circle path."""
    r = as_float("radius", radius, CapabilityError, low=0.0, low_open=True, unit="m")
    n_points = as_int("n_points", n_points, CapabilityError, low=2)
    q = system.default_configuration().copy() if q0 is None else as_vector(
        "q0", q0, system.n_q, CapabilityError
    ).copy()
    return q, r, np.linspace(0.0, 2.0 * np.pi, int(n_points), endpoint=False)


def circle_path(
    system: HCTSystem,
    q0: ArrayLike | None = None,
    radius: float = 1.0,
    n_points: int = 360,
    substeps: int = 10,
    tol: float = 1e-9,
    plane: tuple[int, int] | None = None,
    progress: Callable[[int], object] | None = None,
    first: int | None = None,
) -> CirclePath:
    """The paper's circular end-effector path turned into configurations (Section V).

    The circle lies in the x-z plane (spatial systems: at the start's y; or in
    the plane of the world axes ``plane``, e.g. ``(0, 1)`` for the horizontal
    x-y circle of the spatial closed-loop task), starts
    at the end-effector position of
    ``q0`` (default: the system's default configuration) and has its centre
    ``radius`` behind it along -x, so ``x_e(a) = centre + radius (cos a, sin a)``
    with ``a`` from 0 to ``2 pi`` (excluded). Each step integrates the
    minimum-norm differential kinematics ``dq = J_e^+ dx_e`` over ``substeps``
    sub-steps, then corrects with minimum-norm Newton steps until the
    end-effector is within ``tol`` [m] of the circle.

    Parameters
    ----------
    system : HCTSystem
        The system.
    q0 : array_like, optional
        Start configuration (n_q,) [m, rad]; None: the system's default.
    radius : float, optional
        Circle radius [m].
    n_points : int, optional
        Number of path points.
    substeps : int, optional
        Inverse-kinematics steps between two path points.
    tol : float, optional
        Tolerance of the inverse kinematics on the end-effector position [m].
    plane : tuple[int, int] | None, optional
        Indices of the two task-space axes the circle lies in.
    progress : callable, optional
        Called with the number of points done since its last call (a progress
        bar's ``update``), as the points are integrated one after the other.
    first : int, optional
        Integrate only the first ``first`` of the ``n_points`` points (an arc at the
        lap's spacing; the same points as the whole lap's first ones); None: all.

    Returns
    -------
    CirclePath
        The ``n_points`` (or ``first``) configurations and their targets.
    """
    q, r, angles = _circle_args(system, q0, radius, n_points)
    if first is not None:
        first = as_int("first", first, CapabilityError, low=1, high=angles.size)
        angles = angles[:first]
    substeps = as_int("substeps", substeps, CapabilityError, low=1)
    tol = as_float("tol", tol, CapabilityError, low=0.0, low_open=True, unit="m")
    start = system.end_effector_position(q)
    if plane is None:
        axes = [0, system.n_e - 1]  # x and z (spatial: y stays at its start value)
    else:
        axes = [int(a) for a in plane]
        if len(axes) != 2 or axes[0] == axes[1] or not all(0 <= a < system.n_e for a in axes):
            raise CapabilityError(f"plane = {plane!r} must be two different world axes in "
                                  f"0..{system.n_e - 1} (e.g. (0, 1) for x-y)")
    centre = start[axes] - np.array([r, 0.0])
    qs = np.empty((angles.size, system.n_q))
    targets = circle_point(centre, r, angles)
    full = np.repeat(start[None, :], angles.size, axis=0)
    full[:, axes] = targets
    qs[0] = q
    worst = 0.0
    tangent = np.zeros(system.n_e)
    for i in range(1, angles.size):
        for a in np.linspace(angles[i - 1], angles[i], substeps + 1)[1:]:
            _, je = system.end_effector(q)
            tangent[axes] = r * np.array([-np.sin(a), np.cos(a)])
            q = q + np.linalg.pinv(je) @ (tangent * (angles[i] - angles[i - 1]) / substeps)
        q = _correct(system, q, full[i], tol)
        qs[i] = q
        worst = max(worst, float(np.linalg.norm(system.end_effector_position(q) - full[i])))
        if progress is not None:
            progress(1 if i > 1 else 2)  # the first call counts the start point too
    return CirclePath(qs, targets, angles, centre, r, worst)


def _vehicle_indices(system: HCTSystem) -> tuple[int, int]:
    """Indices of the vehicle's depth (z) and pitch in q (planar: 1, 2; spatial: 2, 4)."""
    return (1, 2) if system.planar else (2, 4)


def posture(
    system: HCTSystem, depth: float | None = None, pitch: float | None = None,
    arm: ArrayLike | None = None, base: ArrayLike | None = None,
) -> FloatArray:
    """A configuration with the given vehicle depth, pitch and joint angles.

    Parameters
    ----------
    system : HCTSystem
    depth : float, optional
        Vehicle origin's z (positive down) [m]; default: that of ``base``.
    pitch : float, optional
        Vehicle pitch, positive nose up [rad]; default: that of ``base``.
    arm : array_like, optional
        The n_m joint angles [rad]; default: those of ``base``.
    base : array_like, optional
        The configuration to start from (default: the system's default).

    Returns
    -------
    numpy.ndarray
        (n_q,) configuration [m, rad].
    """
    q = (system.default_configuration() if base is None else system.check_q(base, "base")).copy()
    iz, ip = _vehicle_indices(system)
    if depth is not None:
        q[iz] = as_float("depth", depth, CapabilityError)
    if pitch is not None:
        q[ip] = as_float("pitch", pitch, CapabilityError)
    if arm is not None:
        q[system.n_q - system.n_m :] = as_vector("arm", arm, system.n_m, CapabilityError)
    return q


def vehicle_circle_path(
    system: HCTSystem, q0: ArrayLike | None = None, radius: float = 1.0, n_points: int = 360
) -> CirclePath:
    """The circle traced by translating the vehicle, arm and attitude fixed at ``q0``.

    Same circle as :func:`circle_path` (starts at the end-effector position of
    ``q0``, centre ``radius`` behind it along -x, counter-clockwise in x-z),
    but only the vehicle's position coordinates change: ``q(a) = q0 +
    (x_e(a) - x_e(0))`` on the position coordinates (x, z planar; x, y, z
    spatial, y unchanged). Since the end-effector position is the vehicle
    position plus a term in attitude and joints only, the tip is on the
    circle up to rounding (``max_error`` reports it).

    Parameters
    ----------
    system : HCTSystem
        The system.
    q0 : array_like, optional
        Start configuration (n_q,) [m, rad]; None: the system's default.
    radius : float, optional
        Circle radius [m].
    n_points : int, optional
        Number of path points.
    """
    q, r, angles = _circle_args(system, q0, radius, n_points)
    start = system.end_effector_position(q)
    plane = [0, system.n_e - 1]  # x and z
    centre = start[plane] - np.array([r, 0.0])
    targets = circle_point(centre, r, angles)
    qs = np.repeat(q[None, :], angles.size, axis=0)
    qs[:, plane] += targets - start[plane]
    tips = np.stack([system.end_effector_position(qi)[plane] for qi in qs])
    worst = float(np.max(np.linalg.norm(tips - targets, axis=1)))
    return CirclePath(qs, targets, angles, centre, r, worst)
