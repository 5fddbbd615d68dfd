"""Rotation and Euler-rate matrices, written once for numpy and the compiled kernels.

Every function is plain Python in the subset numba compiles (``math`` scalars,
``np.empty`` filled element by element), so the numpy kinematics call them
directly and :mod:`hctctrl.model._compiled` / :mod:`hctctrl.model._compiled_rnea`
compile the very same source with ``numba.njit``; there is no second copy of
the formulas. Importing this module does not import numba.

Conventions: z points down; spatial attitudes are roll-pitch-yaw in the marine
(zyx) convention, ``R = Rz(yaw) Ry(pitch) Rx(roll)`` maps body-frame vectors to
the world; the body angular velocity is ``omega_b = T(roll, pitch) eta_dot``
with ``eta = (roll, pitch, yaw)``.
"""

from __future__ import annotations

import math

import numpy as np

from hctctrl._validation import FloatArray


def rot2(phi: float, out: FloatArray | None = None) -> FloatArray:
    """Planar rotation about y (z down, x forward): ``[[c, s], [-s, c]]`` [-].

    ``out`` (2, 2), when given, receives it and is returned (no allocation:
    the compiled J_a^T fill of the allocator's tick passes its workspace).

    Parameters
    ----------
    phi : float
        Rotation angle [rad].
    out : array_like, optional
        Output array to write into; None: a new one.
    """
    c, s = math.cos(phi), math.sin(phi)
    if out is None:
        out = np.empty((2, 2))
    out[0, 0], out[0, 1] = c, s
    out[1, 0], out[1, 1] = -s, c
    return out


def rpy_matrix(roll: float, pitch: float, yaw: float, out: FloatArray | None = None
               ) -> FloatArray:
    """Rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` (body to world, marine zyx convention) [-].

    ``out`` (3, 3), when given, receives it and is returned (no allocation).

    Parameters
    ----------
    roll : float
        Roll angle [rad].
    pitch : float
        Pitch angle [rad].
    yaw : float
        Yaw angle [rad].
    out : array_like, optional
        Output array to write into; None: a new one.
    """
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    if out is None:
        out = np.empty((3, 3))
    out[0, 0], out[0, 1], out[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    out[1, 0], out[1, 1], out[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    out[2, 0], out[2, 1], out[2, 2] = -sp, cp * sr, cp * cr
    return out


def euler_rate_matrix(roll: float, pitch: float, out: FloatArray | None = None
                      ) -> FloatArray:
    """``T`` (3, 3) with the body angular velocity ``omega_b = T @ (roll, pitch, yaw)_dot``.

    ``out`` (3, 3), when given, receives it (every entry) and is returned (no allocation).

    Parameters
    ----------
    roll : float
        Roll angle [rad].
    pitch : float
        Pitch angle [rad].
    out : array_like, optional
        Output array to write into; None: a new one.
    """
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    if out is None:
        out = np.zeros((3, 3))
    else:
        out[0, 1] = 0.0
        out[1, 0] = 0.0
        out[2, 0] = 0.0
    out[0, 0], out[0, 2] = 1.0, -sp
    out[1, 1], out[1, 2] = cr, sr * cp
    out[2, 1], out[2, 2] = -sr, cr * cp
    return out


def euler_rate_bias(roll: float, pitch: float, rates: FloatArray) -> FloatArray:
    """``Tdot eta_dot`` (3,) [rad/s^2]: the angular acceleration of the Euler rates at rest.

    With ``omega_b = T eta_dot``, ``omega_b_dot = T eta_ddot + Tdot eta_dot``;
    ``rates`` is ``eta_dot = (roll, pitch, yaw)_dot`` [rad/s].

    Parameters
    ----------
    roll : float
        Roll angle [rad].
    pitch : float
        Pitch angle [rad].
    rates : FloatArray
        Euler-angle rates (3,) [rad/s].
    """
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    dr, dp, dy = rates[0], rates[1], rates[2]
    out = np.empty(3)
    out[0] = -cp * dp * dy
    out[1] = dr * (-sr * dp + cr * cp * dy) - sr * sp * dp * dy
    out[2] = dr * (-cr * dp - sr * cp * dy) - cr * sp * dp * dy
    return out


def axis_angle(axis: FloatArray, angle: float) -> FloatArray:
    """Rotation matrix of ``angle`` [rad] about the unit ``axis`` (Rodrigues) [-].

    Parameters
    ----------
    axis : FloatArray
        Unit rotation axis (3,).
    angle : float
        Angle [rad].
    """
    x, y, z = axis[0], axis[1], axis[2]
    c, s = math.cos(angle), math.sin(angle)
    v = 1.0 - c
    out = np.empty((3, 3))
    out[0, 0], out[0, 1], out[0, 2] = c + v * x * x, v * x * y - s * z, v * x * z + s * y
    out[1, 0], out[1, 1], out[1, 2] = v * x * y + s * z, c + v * y * y, v * y * z - s * x
    out[2, 0], out[2, 1], out[2, 2] = v * x * z - s * y, v * y * z + s * x, c + v * z * z
    return out
