"""Compiled (numba) recursive dynamics of a spatial vehicle carrying a serial arm.

The spatial specialisation of :func:`hctctrl.model._compiled_dynamics.chain_terms`
(the planar chain's is :mod:`hctctrl.model._compiled_planar`). The algorithms
of :mod:`hctctrl.model.dynamics` (whose docstring states the model): a
recursive Newton-Euler pass for the bias (:func:`rnea`) and the
composite-rigid-body algorithm for the mass matrix (:func:`crba`), both in
body coordinates with spatial vectors ordered ``(linear, angular)``.

Imported lazily, on the first call that needs it, so that ``import hctctrl``
does not import numba; each kernel is compiled once and cached on disk. The
kernels do no validation: :class:`~hctctrl.model.dynamics.Dynamics`
checks its inputs.

Notation: ``E_b`` rotates body-``b`` vectors into its parent's frame, ``r_b``
is body ``b``'s origin in the parent frame; the motion transform parent ->
body is ``v_b = E^T (v_p + w_p x r)``, ``w_b = E^T w_p``; forces go back as
``f_p = E f``, ``n_p = E n + r x E f``. The spatial cross products are
``nu x m = (w x m_l + v x m_a, w x m_a)`` (motion) and
``nu x* f = (w x f_l, v x f_l + w x f_a)`` (force).
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from hctctrl.model import rotations

rpy_matrix = nb.njit(cache=True, nogil=True)(rotations.rpy_matrix)
euler_rate_matrix = nb.njit(cache=True, nogil=True)(rotations.euler_rate_matrix)
euler_rate_bias = nb.njit(cache=True, nogil=True)(rotations.euler_rate_bias)
axis_angle = nb.njit(cache=True, nogil=True)(rotations.axis_angle)


class SpatialChainData(NamedTuple):
    """Per-body constants of a spatial chain, body 0 the vehicle (arrays, SI units).

    Attributes
    ----------
    parent_pos : numpy.ndarray
        (n, 3) origin of body b in its parent's frame [m] (row 0 unused).
    pre_rot : numpy.ndarray
        (n, 3, 3) fixed rotation parent -> body before the joint turns (mount).
    axes : numpy.ndarray
        (n, 3) joint axis in the body frame (unit; zero for rigid links).
    joint : numpy.ndarray
        (n,) int index of the body's joint coordinate in q, -1 if none.
    offsets : numpy.ndarray
        (n,) joint angle offsets [rad].
    rigid, added : numpy.ndarray
        (n, 6, 6) rigid-body and added-mass inertia at the body origin, body
        frame, ``(linear, angular)`` order [kg, kg m, kg m^2].
    drag : numpy.ndarray
        (n, 6) quadratic drag diagonal (<= 0), linear at the COB, angular.
    com, cob : numpy.ndarray
        (n, 3) centres of mass and buoyancy in the body frame [m].
    weight, buoyancy : numpy.ndarray
        (n,) ``m g`` and ``rho V g`` [N].
    current : numpy.ndarray
        (3,) uniform, irrotational water current in the world frame [m/s].
    tip_length : float
        The end-effector's x on the last body [m].
    """

    parent_pos: np.ndarray
    pre_rot: np.ndarray
    axes: np.ndarray
    joint: np.ndarray
    offsets: np.ndarray
    rigid: np.ndarray
    added: np.ndarray
    drag: np.ndarray
    com: np.ndarray
    cob: np.ndarray
    weight: np.ndarray
    buoyancy: np.ndarray
    current: np.ndarray
    tip_length: float


@nb.njit(cache=True, nogil=True)
def _mv(m, v, out):  # pragma: no cover - compiled
    """``out = m @ v`` in scalar loops (no BLAS call, no temporary)."""
    for i in range(m.shape[0]):
        acc = 0.0
        for j in range(m.shape[1]):
            acc += m[i, j] * v[j]
        out[i] = acc


@nb.njit(cache=True, nogil=True)
def _mtv(m, v, out):  # pragma: no cover - compiled
    """``out = m.T @ v`` in scalar loops."""
    for i in range(m.shape[1]):
        acc = 0.0
        for j in range(m.shape[0]):
            acc += m[j, i] * v[j]
        out[i] = acc


@nb.njit(cache=True, nogil=True)
def _mm(a, b, out):  # pragma: no cover - compiled
    """``out = a @ b`` in scalar loops."""
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            acc = 0.0
            for k in range(a.shape[1]):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc


@nb.njit(cache=True, nogil=True)
def _dot3(a, b):  # pragma: no cover - compiled
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@nb.njit(cache=True, nogil=True)
def _cross(a, b, out):  # pragma: no cover - compiled
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@nb.njit(cache=True, nogil=True)
def _cross_force(nu, f, out):  # pragma: no cover - compiled
    """``out = nu x* f`` (spatial force cross product), ``(linear, angular)`` order."""
    v, w = nu[0:3], nu[3:6]
    fl, fa = f[0:3], f[3:6]
    t = np.empty(3)
    _cross(w, fl, out[0:3])
    _cross(v, fl, out[3:6])
    _cross(w, fa, t)
    out[3:6] += t


@nb.njit(cache=True, nogil=True)
def _relative_rotation(c, b, q):  # pragma: no cover - compiled
    """E_b: parent -> body rotation, mount times the joint turn."""
    k = c.joint[b]
    if k < 0:
        return c.pre_rot[b].copy()
    out = np.empty((3, 3))
    _mm(c.pre_rot[b], axis_angle(c.axes[b], q[k] + c.offsets[b]), out)
    return out


@nb.njit(cache=True, nogil=True)
def frames(c, q, rots, pos, rel):  # pragma: no cover - compiled
    """World rotations (n, 3, 3), origins (n, 3) [m] and E_b (n, 3, 3) of every body."""
    n = c.weight.shape[0]
    rots[0] = rpy_matrix(q[3], q[4], q[5])
    pos[0] = q[0:3]
    rel[0] = np.eye(3)
    for b in range(1, n):
        rel[b] = _relative_rotation(c, b, q)
        _mm(rots[b - 1], rel[b], rots[b])
        _mv(rots[b - 1], c.parent_pos[b], pos[b])
        pos[b] += pos[b - 1]


@nb.njit(cache=True, nogil=True)
def outward(c, q, qd, qdd, rots, pos, rel, vel, acc):  # pragma: no cover - compiled
    """Frames, body velocities ``nu_b`` and spatial accelerations ``a_b`` (n, 6), in place."""
    n = c.weight.shape[0]
    frames(c, q, rots, pos, rel)
    t3 = np.empty(3)
    # vehicle: nu_0 = (R^T pdot, T eta_dot), a_0 = d/dt nu_0
    r0 = rots[0]
    tm = euler_rate_matrix(q[3], q[4])
    _mtv(r0, qd[0:3], vel[0, 0:3])
    _mv(tm, qd[3:6], vel[0, 3:6])
    _mtv(r0, qdd[0:3], acc[0, 0:3])
    _cross(vel[0, 3:6], vel[0, 0:3], t3)
    acc[0, 0:3] -= t3
    _mv(tm, qdd[3:6], acc[0, 3:6])
    acc[0, 3:6] += euler_rate_bias(q[3], q[4], qd[3:6])
    for b in range(1, n):
        e = rel[b]
        r = c.parent_pos[b]
        wp, ap = vel[b - 1, 3:6], acc[b - 1, 3:6]
        _cross(wp, r, t3)
        t3 += vel[b - 1, 0:3]
        _mtv(e, t3, vel[b, 0:3])
        _mtv(e, wp, vel[b, 3:6])
        _cross(ap, r, t3)
        t3 += acc[b - 1, 0:3]
        _mtv(e, t3, acc[b, 0:3])
        _mtv(e, ap, acc[b, 3:6])
        k = c.joint[b]
        if k >= 0:
            s = c.axes[b] * qd[k]
            acc[b, 3:6] += c.axes[b] * qdd[k]
            _cross(vel[b, 0:3], s, t3)  # nu_b x (0, s)
            acc[b, 0:3] += t3
            _cross(vel[b, 3:6], s, t3)
            acc[b, 3:6] += t3
            vel[b, 3:6] += s


@nb.njit(cache=True, nogil=True)
def rnea(c, q, qd, qdd, w_inertial, w_drag, w_restoring, relative,
         out):  # pragma: no cover - compiled
    """Generalized force of eq. (2)'s left side, by recursive Newton-Euler, into ``out``.

    ``out = w_inertial (M qdd + C qd) + w_drag D + w_restoring Q`` (n_q,)
    [N, N m]; weights are 0.0 or 1.0. ``relative``: the added mass acts on the
    velocity relative to the water (Fossen's ``M_A nudot_r + C_A(nu_r) nu_r``);
    False: on the absolute velocity (the Christoffel part of M alone).
    """
    n = c.weight.shape[0]
    nq = q.shape[0]
    rots = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    rel = np.empty((n, 3, 3))
    vel = np.empty((n, 6))
    acc = np.empty((n, 6))
    outward(c, q, qd, qdd, rots, pos, rel, vel, acc)
    force = np.empty((n, 6))
    t3 = np.empty(3)
    r0 = rots[0]
    tm = euler_rate_matrix(q[3], q[4])
    cx = np.empty(6)
    h6 = np.empty(6)
    a_r = np.empty(6)
    nu_r = np.empty(6)
    vc = np.empty(3)
    u = np.empty(3)
    fd = np.empty(3)
    for b in range(n):  # each body's net force (body frame, at its origin)
        f = force[b]
        f[:] = 0.0
        nu, a = vel[b], acc[b]
        rot = rots[b]
        _mtv(rot, c.current, vc)  # water velocity in the body frame
        for i in range(3):
            nu_r[i] = nu[i] - vc[i]
            nu_r[3 + i] = nu[3 + i]
        if w_inertial != 0.0:
            # rigid body on nu: I_RB a + nu x* (I_RB nu)
            _mv(c.rigid[b], a, h6)
            f += h6
            _mv(c.rigid[b], nu, h6)
            _cross_force(nu, h6, cx)
            f += cx
            if relative:
                # added mass on nu_r: M_A nudot_r + nu_r x* (M_A nu_r),
                # nudot_r = a - d/dt (R^T v_c) = a + (w x R^T v_c, 0)
                _cross(nu[3:6], vc, t3)
                for i in range(3):
                    a_r[i] = a[i] + t3[i]
                    a_r[3 + i] = a[3 + i]
                _mv(c.added[b], a_r, h6)
                f += h6
                _mv(c.added[b], nu_r, h6)
                _cross_force(nu_r, h6, cx)
            else:
                _mv(c.added[b], a, h6)
                f += h6
                _mv(c.added[b], nu, h6)
                _cross_force(nu, h6, cx)
            f += cx
        if w_drag != 0.0:
            # quadratic drag at the COB on the relative velocity, angular drag
            _cross(nu[3:6], c.cob[b], t3)
            for i in range(3):
                u[i] = nu_r[i] + t3[i]
                fd[i] = c.drag[b, i] * abs(u[i]) * u[i]
                f[i] -= fd[i]
                w = nu[3 + i]
                f[3 + i] -= c.drag[b, 3 + i] * abs(w) * w
            _cross(c.cob[b], fd, t3)
            f[3:6] -= t3
        if w_restoring != 0.0:
            # gravity (world +z, down) at the COM, buoyancy (up) at the COB
            wg, wb = c.weight[b], c.buoyancy[b]
            for i in range(3):
                down = rot[2, i]  # world +z in the body frame
                u[i] = down * wg
                fd[i] = -down * wb
                f[i] -= u[i] + fd[i]
            _cross(c.com[b], u, t3)
            f[3:6] -= t3
            _cross(c.cob[b], fd, t3)
            f[3:6] -= t3
    for i in range(nq):
        out[i] = 0.0
    fl = np.empty(3)
    for b in range(n - 1, 0, -1):  # inward: joint torques, forces to the parent
        f = force[b]
        k = c.joint[b]
        if k >= 0:
            out[k] = _dot3(c.axes[b], f[3:6])
        e = rel[b]
        _mv(e, f[0:3], fl)
        force[b - 1, 0:3] += fl
        _cross(c.parent_pos[b], fl, t3)
        force[b - 1, 3:6] += t3
        _mv(e, f[3:6], t3)
        force[b - 1, 3:6] += t3
    _mv(r0, force[0, 0:3], out[0:3])
    _mtv(tm, force[0, 3:6], out[3:6])
    return out


@nb.njit(cache=True, nogil=True)
def _motion_transform(e, r, x):  # pragma: no cover - compiled
    """6x6 parent -> body motion transform ``[[E^T, -E^T S(r)], [0, E^T]]`` into ``x``."""
    x[:, :] = 0.0
    et = e.T
    sr = np.zeros((3, 3))
    sr[0, 1], sr[0, 2] = -r[2], r[1]
    sr[1, 0], sr[1, 2] = r[2], -r[0]
    sr[2, 0], sr[2, 1] = -r[1], r[0]
    x[0:3, 0:3] = et
    x[3:6, 3:6] = et
    _mm(et, sr, x[0:3, 3:6])
    for i in range(3):
        for j in range(3):
            x[i, 3 + j] = -x[i, 3 + j]


@nb.njit(cache=True, nogil=True)
def crba(c, q, mm):  # pragma: no cover - compiled
    """M(q) (n_q, n_q) by the composite-rigid-body algorithm, into ``mm``."""
    n = c.weight.shape[0]
    rots = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    rel = np.empty((n, 3, 3))
    frames(c, q, rots, pos, rel)
    xs = np.empty((n, 6, 6))
    comp = np.empty((n, 6, 6))
    for b in range(n):
        comp[b] = c.rigid[b] + c.added[b]
        if b > 0:
            _motion_transform(rel[b], c.parent_pos[b], xs[b])
    tmp = np.empty((6, 6))
    for b in range(n - 1, 0, -1):  # composite inertias: I_p += X^T I_b X
        _mm(comp[b], xs[b], tmp)
        x = xs[b]
        for i in range(6):
            for j in range(6):
                acc = 0.0
                for k in range(6):
                    acc += x[k, i] * tmp[k, j]
                comp[b - 1, i, j] += acc
    mm[:, :] = 0.0
    # vehicle "joint": S_0 = blockdiag(R^T, T)
    s0 = np.zeros((6, 6))
    s0[0:3, 0:3] = rots[0].T
    s0[3:6, 3:6] = euler_rate_matrix(q[3], q[4])
    f = np.empty(6)
    g = np.empty(6)
    s6 = np.zeros(6)
    for i in range(n - 1, 0, -1):
        k = c.joint[i]
        if k < 0:
            continue
        s6[3:6] = c.axes[i]
        _mv(comp[i], s6, f)
        mm[k, k] = _dot3(c.axes[i], f[3:6])
        j = i
        while j > 0:
            _mtv(xs[j], f, g)
            f[:] = g
            j -= 1
            kj = c.joint[j] if j > 0 else -1
            if kj >= 0:
                mm[k, kj] = mm[kj, k] = _dot3(c.axes[j], f[3:6])
        _mtv(s0, f, g)
        for r in range(6):
            mm[k, r] = mm[r, k] = g[r]
    _mm(comp[0], s0, tmp)
    for i in range(6):
        for j in range(6):
            acc = 0.0
            for k in range(6):
                acc += s0[k, i] * tmp[k, j]
            mm[i, j] = acc
    return mm


@nb.njit(cache=True, nogil=True)
def spatial_terms(c, q, qd, full, mm, nonlin, x_e, j_e, jd_qd):  # pragma: no cover - compiled
    """``M``, ``C qd + D + Q``, ``x_e``, ``J_e``, ``Jdot_e qd`` of a spatial chain, in place.

    The tip is ``(L, 0, 0)`` on the last body; its velocity is ``R (v + w x r)``,
    so at ``qdd = 0`` its acceleration, ``Jdot_e qd``, is
    ``R (a_l + alpha x r + w x (v + w x r))`` with ``(a_l, alpha)`` the last
    body's spatial bias acceleration. ``full=False``: only the tip outputs.
    """
    n = c.weight.shape[0]
    nq = q.shape[0]
    rots = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    rel = np.empty((n, 3, 3))
    vel = np.empty((n, 6))
    acc = np.empty((n, 6))
    zero = np.zeros(nq)
    outward(c, q, qd, zero, rots, pos, rel, vel, acc)
    last = n - 1
    r = np.zeros(3)
    r[0] = c.tip_length
    _mv(rots[last], r, x_e)
    x_e += pos[last]
    t3 = np.empty(3)
    t4 = np.empty(3)
    w = vel[last, 3:6]
    _cross(w, r, t3)
    t3 += vel[last, 0:3]  # v + w x r
    _cross(w, t3, t4)
    _cross(acc[last, 3:6], r, t3)
    t3 += acc[last, 0:3] + t4
    _mv(rots[last], t3, jd_qd)
    # J_e: translation, Euler rates (world omega per rate x lever), joints
    lever = x_e - pos[0]
    wr = np.empty((3, 3))
    _mm(rots[0], euler_rate_matrix(q[3], q[4]), wr)
    for i in range(3):
        for j in range(3):
            j_e[i, j] = 1.0 if i == j else 0.0
        _cross(wr[:, i], lever, t3)
        j_e[:, 3 + i] = t3
    for b in range(1, n):
        k = c.joint[b]
        if k >= 0:
            _mv(rots[b], c.axes[b], t4)
            _cross(t4, x_e - pos[b], t3)
            j_e[:, k] = t3
    if full:
        crba(c, q, mm)
        rnea(c, q, qd, zero, 1.0, 1.0, 1.0, True, nonlin)


@nb.njit(cache=True, nogil=True)
def spatial_inertia_bias(c, q, qd, mm, nonlin):  # pragma: no cover - compiled
    """``M`` (CRBA) and ``C qd + D + Q`` (Newton-Euler, relative velocity) only, in place."""
    crba(c, q, mm)
    rnea(c, q, qd, np.zeros(q.shape[0]), 1.0, 1.0, 1.0, True, nonlin)
