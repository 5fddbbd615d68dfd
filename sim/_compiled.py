"""Compiled (numba) kernels of the simulator's per-tick paths.

* :func:`motion_force_law`: the controller's law (see :mod:`hctctrl.sim.controller`)
  for any task dimension (planar: the tip's x under position control, z along s
  under force control; spatial: x and y, then z);
* :func:`first_order_lag`: the actuator lag of :mod:`hctctrl.sim.actuators.lag`.

Imported when the first controller or lag is built (not by ``import sim``);
cached on disk by numba.
"""

from __future__ import annotations

import numba as nb
import numpy as np

#: Fields of the gains record the law reads (one element of this dtype; see
#: :func:`hctctrl.sim.controller.law_gains`): task PD [1/s^2, 1/s], force loop
#: [m/s^2/N, m/s^3/N], posture damping [1/s], integral limit [N s], task force [N].
LAW_GAINS = np.dtype([("kp", "f8"), ("kd", "f8"), ("kf", "f8"), ("ki", "f8"),
                      ("kd_posture", "f8"), ("integral_limit", "f8"), ("force", "f8")])


@nb.njit(cache=True, nogil=True, error_model="numpy")
def motion_force_law(q, qd, f_meas, ref, terms_mm, terms_n, x_e, j_e, jd_qd, gains, dt, w_inv,
                     posture, kp_vec, integral, qdd, f_q):  # pragma: no cover - compiled
    """One tick of :class:`hctctrl.sim.controller.MotionForceController`, in place.

    The task has n_e = ``j_e.shape[0]`` coordinates (2 planar, 3 spatial): the
    first n_e - 1 under position control, the last (along s) under force
    control, ``f_e^d = (0, ..., 0, -F_d)``. Steps 1-3 of the controller's notes:
    ``a = xdd_ref + kd (xd_ref - J qd) + kp (x_ref - x)`` (force row: ``+ kf e
    + ki int e``), ``qdd = p + W^-1 J^T (J W^-1 J^T)^-1 (a - Jdot qd - J p)``
    with the posture term ``p``, ``f_q = M qdd + n + J^T f_e^d``.

    Parameters
    ----------
    q, qd : numpy.ndarray
        Estimated state (n_q,).
    f_meas : float
        Estimated contact force along s [N].
    ref : numpy.ndarray
        (3, n_e) reference position, velocity, acceleration [m, m/s, m/s^2].
    terms_mm, terms_n : numpy.ndarray
        M (n_q, n_q) and C qd + D + Q (n_q,) (possibly a few ticks old).
    x_e, j_e, jd_qd : numpy.ndarray
        Tip position (n_e,), Jacobian (n_e, n_q), Jdot_e qd (n_e,) at this tick.
    gains : numpy.ndarray
        One record of :data:`LAW_GAINS` (shape (1,)).
    dt : float
        Control period [s].
    w_inv, posture, kp_vec : numpy.ndarray
        (n_q,) inverse redundancy weights, null-space posture, its gains.
    integral : float
        Force-error integral before this tick [N s].
    qdd, f_q : numpy.ndarray
        (n_q,) outputs: commanded acceleration and generalized force.

    Returns
    -------
    float
        The updated integral [N s].
    """
    g = gains[0]
    kp, kd, kf, ki, kd0, limit, force = (g.kp, g.kd, g.kf, g.ki, g.kd_posture,
                                         g.integral_limit, g.force)
    n, ne = q.shape[0], j_e.shape[0]
    last = ne - 1
    err_f = f_meas - force
    integral = min(max(integral + err_f * dt, -limit), limit)
    r = np.empty(ne)  # a - Jdot qd - J p
    m = np.zeros((ne, ne))  # J W^-1 J^T, upper triangle
    for t in range(ne):
        v = 0.0
        for c in range(n):
            v += j_e[t, c] * qd[c]
        if t < last:
            a = ref[2, t] + kd * (ref[1, t] - v) + kp * (ref[0, t] - x_e[t])
        else:
            a = ref[2, t] + kd * (ref[1, t] - v) + kf * err_f + ki * integral
        r[t] = a - jd_qd[t]
    for c in range(n):
        p = kp_vec[c] * (posture[c] - q[c]) - kd0 * qd[c]
        qdd[c] = p
        w = w_inv[c]
        for t in range(ne):
            r[t] -= j_e[t, c] * p
        for t in range(ne):
            for u in range(t, ne):
                m[t, u] += j_e[t, c] * w * j_e[u, c]
    y = np.empty(ne)
    _solve_small_spd(m, r, y)
    for c in range(n):  # qdd = posture + W^-1 J^T y
        v = 0.0
        for t in range(ne):
            v += j_e[t, c] * y[t]
        qdd[c] += w_inv[c] * v
    for i in range(n):  # f_q = M qdd + n + J_e^T (0, ..., 0, -F_d)
        v = terms_n[i] - force * j_e[last, i]
        for c in range(n):
            v += terms_mm[i, c] * qdd[c]
        f_q[i] = v
    return integral


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _solve_small_spd(m, r, y):  # pragma: no cover - compiled
    """``y = A^-1 r`` for the symmetric (n_e, n_e) ``A`` given by its upper triangle ``m``.

    By Cholesky, ``A = U^T U`` with ``U`` upper triangular written over ``m``
    (no work array), then ``U^T z = r`` and ``U y = z``: the same loops for
    every task dimension (n_e = 2 planar, 3 spatial). ``A`` is positive
    definite away from the arm's singularities; at one the square root of a
    non-positive pivot gives NaN (numpy error model), which the loop's guards
    see.
    """
    ne = r.shape[0]
    for j in range(ne):  # A = U^T U, U over the upper triangle of m
        s = m[j, j]
        for k in range(j):
            s -= m[k, j] * m[k, j]
        d = np.sqrt(s)
        m[j, j] = d
        for i in range(j + 1, ne):
            s = m[j, i]
            for k in range(j):
                s -= m[k, j] * m[k, i]
            m[j, i] = s / d
    for i in range(ne):  # U^T z = r (z in y)
        s = r[i]
        for k in range(i):
            s -= m[k, i] * y[k]
        y[i] = s / m[i, i]
    for i in range(ne - 1, -1, -1):  # U y = z
        s = y[i]
        for k in range(i + 1, ne):
            s -= m[i, k] * y[k]
        y[i] = s / m[i, i]


@nb.njit(cache=True, nogil=True)
def first_order_lag(f, command, alpha, lower, upper):  # pragma: no cover - compiled
    """One step of :class:`hctctrl.sim.actuators.lag.FirstOrderLag`, in place.

    ``f <- clip(f + alpha (command - f), lower, upper)``, element by element
    (the same arithmetic as the numpy expression).

    Parameters
    ----------
    f : numpy.ndarray
        Applied forces (n,) [N, N m], updated.
    command : numpy.ndarray
        Commanded forces (n,).
    alpha : float
        ``1 - exp(-dt / tau)``.
    lower, upper : numpy.ndarray
        Limits (n,).
    """
    for i in range(f.shape[0]):
        v = f[i] + alpha * (command[i] - f[i])
        if v < lower[i]:
            v = lower[i]
        elif v > upper[i]:
            v = upper[i]
        f[i] = v
