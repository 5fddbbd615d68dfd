"""Compiled (numba) kernels of the planar model's control-loop paths.

Imported lazily, on the first call that needs it, so that ``import hctctrl``
does not import numba; each kernel is compiled once and cached on disk
(``cache=True``), so later processes load it in milliseconds. The kernels do
no validation: their callers (:class:`~hctctrl.model.actuation.Actuation`)
check inputs and turn the integer codes they return into errors.
"""

from __future__ import annotations

import math

import numba as nb


@nb.njit(cache=True, nogil=True)
def planar_fill(q, thruster_wrench, anchors, attach, out):  # pragma: no cover - compiled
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

    Returns
    -------
    int
        -1 when done; ``j >= 0`` when cable ``j`` has zero length; -2 when
        ``q[:3]`` is not finite (nothing written).
    """
    x, z, th = q[0], q[1], q[2]
    if not (math.isfinite(x) and math.isfinite(z) and math.isfinite(th)):
        return -2
    c, s = math.cos(th), math.sin(th)
    nt = thruster_wrench.shape[1]
    for k in range(nt):
        a, b = thruster_wrench[0, k], thruster_wrench[1, k]
        out[0, k] = c * a + s * b  # R(theta) with R = [[c, s], [-s, c]]
        out[1, k] = c * b - s * a
    for j in range(anchors.shape[1]):
        dx, dz = anchors[0, j] - x, anchors[1, j] - z
        bx, bz = attach[0, j], attach[1, j]
        ux = c * dx - s * dz - bx  # R^T (A - p) - r_b
        uz = s * dx + c * dz - bz
        length = math.sqrt(ux * ux + uz * uz)
        if length < 1e-9:
            return j
        ux /= length
        uz /= length
        k = nt + j
        out[0, k] = c * ux + s * uz
        out[1, k] = c * uz - s * ux
        out[2, k] = bz * ux - bx * uz
    return -1
