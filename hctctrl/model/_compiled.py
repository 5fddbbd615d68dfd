"""Compiled (numba) kernels of the actuation model: the J_a^T fills and the cable geometry.

The dynamics kernels are :mod:`hctctrl.model._compiled_dynamics` (and the
chain types' :mod:`hctctrl.model._compiled_planar`, :mod:`hctctrl.model._compiled_rnea`).

Imported lazily, on the first call that needs it, so that ``import hctctrl``
does not import numba; each kernel is compiled once and cached on disk
(``cache=True``), so later processes load it in milliseconds. The kernels do
no validation: their callers (:class:`~hctctrl.model.actuation.ActuationModel`)
check inputs and turn the integer codes they return into errors.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from hctctrl._borrowed import borrowed
from hctctrl.model import rotations

# The rotation formulas of the numpy kinematics, compiled from the same source.
rpy_matrix = nb.njit(cache=True, nogil=True)(rotations.rpy_matrix)
euler_rate_matrix = nb.njit(cache=True, nogil=True)(rotations.euler_rate_matrix)
rot2 = nb.njit(cache=True, nogil=True)(rotations.rot2)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def vehicle_rotation(q, spatial):  # pragma: no cover - compiled
    """Body-to-world rotation of the vehicle at ``q``.

    Planar ``[[c, s], [-s, c]]`` with ``theta = q[2]`` (z down, pitch positive
    nose up); spatial ``Rz(yaw) Ry(pitch) Rx(roll)`` from ``q[3:6]``
    (:mod:`hctctrl.model.rotations`).
    """
    if not spatial:
        return rot2(q[2])
    return rpy_matrix(q[3], q[4], q[5])


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def cable_unit(q, rot, anchors, attach, c, u):  # pragma: no cover - compiled
    """Unit vector from attachment point B_c to anchor A_c in the vehicle frame, into ``u``.

    ``u = (R^T (A_c - p) - r_c) / length``; returns the cable length [m]
    (``u`` is left unnormalised when the length is below 1e-9 m). The one
    place the cable geometry of eq. (6) is written: the fill kernels and
    :meth:`hctctrl.model.actuation.ActuationModel.cable_directions` call it.
    """
    dim = u.shape[0]
    length = 0.0
    for i in range(dim):
        v = -attach[i, c]
        for j in range(dim):
            v += rot[j, i] * (anchors[j, c] - q[j])
        u[i] = v
        length += v * v
    length = math.sqrt(length)
    if length >= 1e-9:
        for i in range(dim):
            u[i] /= length
    return length


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def pose_is_finite(q, spatial):  # pragma: no cover - compiled
    """Whether the vehicle pose ``q[:3]`` (planar) or ``q[:6]`` (spatial) is finite."""
    for i in range(6 if spatial else 3):
        if not math.isfinite(q[i]):
            return False
    return True


@nb.njit(cache=True, nogil=True, error_model="numpy")
def cable_directions(q, anchors, attach, spatial, u, length):  # pragma: no cover - compiled
    """All cables' unit vectors (dim, n_c) into ``u`` and lengths (n_c,) [m] into ``length``.

    Returns -1 when done, ``j >= 0`` when cable ``j`` has zero length, -2 when
    the vehicle pose is not finite.
    """
    if not pose_is_finite(q, spatial):
        return -2
    rot = vehicle_rotation(q, spatial)
    col = np.empty(u.shape[0])
    for c in range(anchors.shape[1]):
        length[c] = cable_unit(q, rot, anchors, attach, c, col)
        if length[c] < 1e-9:
            return c
        u[:, c] = col
    return -1


@nb.njit(cache=True, nogil=True, error_model="numpy")
def planar_fill(q, thruster_wrench, anchors, attach, out, rot=None, u=None
                ):  # pragma: no cover - compiled
    """Write the configuration-dependent entries of a planar J_a^T (eq. 8) into ``out``.

    Parameters
    ----------
    q : numpy.ndarray
        (n_q,) configuration [m, m, rad, rad...].
    thruster_wrench : numpy.ndarray
        (3, n_t) constant J_t^T in the vehicle frame.
    anchors, attach : numpy.ndarray
        (2, n_c) cable anchors (world) and attachment points (vehicle) [m].
    out : numpy.ndarray
        (n_q, n_a) J_a^T whose constant entries are already written.
    rot, u : numpy.ndarray, optional
        (2, 2) and (2,) scratch, allocated when not given (the allocator's
        compiled tick passes its workspace: no allocation per tick).

    Returns
    -------
    int
        -1 when done; ``j >= 0`` when cable ``j`` has zero length; -2 when
        ``q[:3]`` is not finite (nothing written).
    """
    q, thruster_wrench = borrowed(q), borrowed(thruster_wrench)
    anchors, attach, out = borrowed(anchors), borrowed(attach), borrowed(out)
    if not pose_is_finite(q, False):
        return -2
    if rot is None:
        rot = np.empty((2, 2))
    else:
        rot = borrowed(rot)
    if u is None:
        u = np.empty(2)
    else:
        u = borrowed(u)
    rot2(q[2], rot)
    c, s = rot[0, 0], rot[0, 1]
    nt = thruster_wrench.shape[1]
    for k in range(nt):
        a, b = thruster_wrench[0, k], thruster_wrench[1, k]
        out[0, k] = c * a + s * b  # R(theta) with R = [[c, s], [-s, c]]
        out[1, k] = c * b - s * a
    for j in range(anchors.shape[1]):
        if cable_unit(q, rot, anchors, attach, j, u) < 1e-9:
            return j
        ux, uz = u[0], u[1]
        bx, bz = attach[0, j], attach[1, j]
        k = nt + j
        out[0, k] = c * ux + s * uz
        out[1, k] = c * uz - s * ux
        out[2, k] = bz * ux - bx * uz
    return -1


@nb.njit(cache=True, nogil=True, error_model="numpy")
def spatial_fill(q, thruster_wrench, anchors, attach, out, rot=None, t=None, u=None, mom=None
                 ):  # pragma: no cover - compiled
    """Write the configuration-dependent entries of a spatial J_a^T (eq. 8) into ``out``.

    Forces are rotated to the world frame by ``R = Rz(yaw) Ry(pitch) Rx(roll)``;
    body-frame moments ``m`` become Euler-angle generalized forces ``T^T m``
    (``omega_b = T eta_dot``, :func:`hctctrl.model.rotations.euler_rate_matrix`).

    Parameters
    ----------
    q : numpy.ndarray
        (n_q,) configuration: position [m], roll, pitch, yaw [rad], joints.
    thruster_wrench : numpy.ndarray
        (6, n_t) constant J_t^T in the vehicle frame.
    anchors, attach : numpy.ndarray
        (3, n_c) cable anchors (world) and attachment points (vehicle) [m].
    out : numpy.ndarray
        (n_q, n_a) J_a^T whose constant entries are already written.
    rot, t, u, mom : numpy.ndarray, optional
        (3, 3), (3, 3), (3,), (3,) scratch, allocated when not given (as
        :func:`planar_fill`).

    Returns
    -------
    int
        As :func:`planar_fill`.
    """
    q, thruster_wrench = borrowed(q), borrowed(thruster_wrench)
    anchors, attach, out = borrowed(anchors), borrowed(attach), borrowed(out)
    if not pose_is_finite(q, True):
        return -2
    if rot is None:
        rot = np.empty((3, 3))
    else:
        rot = borrowed(rot)
    if t is None:
        t = np.empty((3, 3))
    else:
        t = borrowed(t)
    if u is None:
        u = np.empty(3)
    else:
        u = borrowed(u)
    if mom is None:
        mom = np.empty(3)
    else:
        mom = borrowed(mom)
    rpy_matrix(q[3], q[4], q[5], rot)
    euler_rate_matrix(q[3], q[4], t)
    nt = thruster_wrench.shape[1]
    for k in range(nt):
        for i in range(3):
            f, m = 0.0, 0.0
            for j in range(3):
                f += rot[i, j] * thruster_wrench[j, k]
                m += t[j, i] * thruster_wrench[3 + j, k]
            out[i, k] = f
            out[3 + i, k] = m
    for c in range(anchors.shape[1]):
        if cable_unit(q, rot, anchors, attach, c, u) < 1e-9:
            return c
        bx, by, bz = attach[0, c], attach[1, c], attach[2, c]
        mom[0] = by * u[2] - bz * u[1]  # r_b x u
        mom[1] = bz * u[0] - bx * u[2]
        mom[2] = bx * u[1] - by * u[0]
        k = nt + c
        for i in range(3):
            f, m = 0.0, 0.0
            for j in range(3):
                f += rot[i, j] * u[j]
                m += t[j, i] * mom[j]
            out[i, k] = f
            out[3 + i, k] = m
    return -1
