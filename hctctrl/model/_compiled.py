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
import numpy as np


@nb.njit(cache=True, nogil=True, error_model="numpy")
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


@nb.njit(cache=True, nogil=True, error_model="numpy")
def spatial_fill(q, thruster_wrench, anchors, attach, out):  # pragma: no cover - compiled
    """Write the configuration-dependent entries of a spatial J_a^T (eq. 8) into ``out``.

    Forces are rotated to the world frame by ``R = Rz(yaw) Ry(pitch) Rx(roll)``;
    body-frame moments ``m`` become Euler-angle generalized forces ``T^T m``
    (``omega_b = T eta_dot``, :func:`hctctrl.model.kinematics.euler_rate_matrix`).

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

    Returns
    -------
    int
        As :func:`planar_fill`.
    """
    for i in range(6):
        if not math.isfinite(q[i]):
            return -2
    cr, sr = math.cos(q[3]), math.sin(q[3])
    cp, sp = math.cos(q[4]), math.sin(q[4])
    cy, sy = math.cos(q[5]), math.sin(q[5])
    rot = np.empty((3, 3))
    rot[0, 0], rot[0, 1], rot[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    rot[1, 0], rot[1, 1], rot[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    rot[2, 0], rot[2, 1], rot[2, 2] = -sp, cp * sr, cp * cr
    t = np.zeros((3, 3))  # Euler-rate matrix
    t[0, 0], t[0, 2] = 1.0, -sp
    t[1, 1], t[1, 2] = cr, sr * cp
    t[2, 1], t[2, 2] = -sr, cr * cp
    nt = thruster_wrench.shape[1]
    for k in range(nt):
        for i in range(3):
            f, m = 0.0, 0.0
            for j in range(3):
                f += rot[i, j] * thruster_wrench[j, k]
                m += t[j, i] * thruster_wrench[3 + j, k]
            out[i, k] = f
            out[3 + i, k] = m
    u = np.empty(3)
    mom = np.empty(3)
    for c in range(anchors.shape[1]):
        length = 0.0
        for i in range(3):  # R^T (A - p) - r_b
            v = -attach[i, c]
            for j in range(3):
                v += rot[j, i] * (anchors[j, c] - q[j])
            u[i] = v
            length += v * v
        length = math.sqrt(length)
        if length < 1e-9:
            return c
        for i in range(3):
            u[i] /= length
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


@nb.njit(cache=True, nogil=True, error_model="numpy")
def planar_terms(q, qd, geo, lengths, link_joint, joint_offsets, local, mask, a, m_rot,
                 body, full, mm, nonlin, x_e, j_e, jd_qd):  # pragma: no cover - compiled
    """``M``, ``C qd + D + Q``, ``x_e``, ``J_e``, ``Jdot_e qd`` of a planar chain, in place.

    The arithmetic of :class:`hctctrl.model.dynamics.PlanarTermsEvaluator`
    (whose docstring derives it) in scalar loops over complex numbers.

    Parameters
    ----------
    q, qd : numpy.ndarray
        (n_q,) configuration and velocity.
    geo : numpy.ndarray
        ``(mount_x, mount_z, mount_angle, current_x, current_z)`` [m, rad, m/s].
    lengths : numpy.ndarray
        (n,) segment lengths [m]; ``link_joint`` (n-1,) int and
        ``joint_offsets`` (n-1,) [rad] per link.
    local : numpy.ndarray
        (2n+1,) complex body-frame points: COMs, COBs, tip.
    mask, a, m_rot : numpy.ndarray
        (2n+1, n_q) which coordinates move each point, (n, n_q) angle
        coefficients, (n_q, n_q) rotational inertia.
    body : numpy.ndarray
        (11, n) per body: mass, added x, added z, iso, aniso, dA, rotational
        drag, drag x, drag z, weight, buoyancy [SI].
    full : bool
        False: only the end-effector outputs (``mm``, ``nonlin`` untouched).
    """
    n, nq = lengths.shape[0], q.shape[0]
    m = 2 * n + 1
    # walk the chain: body x axes, origins, pivots
    us = np.empty(n, dtype=np.complex128)
    org = np.empty(n, dtype=np.complex128)
    piv = np.empty(nq, dtype=np.complex128)
    th = q[2]
    base = complex(q[0], q[1])
    ub = complex(math.cos(th), -math.sin(th))
    us[0], org[0] = ub, base
    piv[0], piv[1], piv[2] = base, base, base
    npiv = 3
    o = base + ub * complex(geo[0], geo[1])
    phi = th + geo[2]
    for b in range(1, n):
        if b > 1:
            o += lengths[b - 1] * ub
        k = link_joint[b - 1]
        if k >= 0:
            phi += q[k] + joint_offsets[b - 1]
            piv[npiv] = o
            npiv += 1
        ub = complex(math.cos(phi), -math.sin(phi))
        us[b], org[b] = ub, o
    coef = np.empty(nq)
    coef[0], coef[1] = 0.0, 0.0
    w, prev = 0.0, 0.0
    for c in range(2, nq):
        w += qd[c]
        coef[c] = w * w - prev
        prev = w * w
    first = 0 if full else m - 1
    jac = np.zeros((m, nq), dtype=np.complex128)
    acc = np.zeros(m, dtype=np.complex128)
    vel = np.zeros(m, dtype=np.complex128)
    for i in range(first, m):
        bi = i % n if i < 2 * n else n - 1
        p = org[bi] + us[bi] * local[i]
        if i == m - 1:
            x_e[0], x_e[1] = p.real, p.imag
        jac[i, 0], jac[i, 1] = 1.0, 1j
        vel[i] = qd[0] + 1j * qd[1]
        for c in range(2, nq):
            if mask[i, c] != 0.0:
                r = p - piv[c]
                acc[i] += r * coef[c]
                jac[i, c] = -1j * r
                vel[i] += jac[i, c] * qd[c]
    for c in range(nq):
        j_e[0, c], j_e[1, c] = jac[m - 1, c].real, jac[m - 1, c].imag
    jd_qd[0], jd_qd[1] = -acc[m - 1].real, -acc[m - 1].imag
    if not full:
        return
    cur = complex(geo[3], geo[4])
    for c in range(nq):
        for d in range(nq):
            mm[c, d] = m_rot[c, d]
        nonlin[c] = 0.0
    jb = np.empty(nq, dtype=np.complex128)
    for b in range(n):
        mass, ax, az = body[0, b], body[1, b], body[2, b]
        uc = us[b].conjugate()
        i = n + b  # the COB point of body b
        for c in range(nq):
            jb[c] = jac[i, c] * uc
        for c in range(nq):
            jr, ji, br, bi = jac[b, c].real, jac[b, c].imag, jb[c].real, jb[c].imag
            for d in range(c, nq):
                v = mass * (jr * jac[b, d].real + ji * jac[b, d].imag) \
                    + ax * br * jb[d].real + az * bi * jb[d].imag
                mm[c, d] += v
                if d != c:
                    mm[d, c] += v
        nu_abs = vel[i] * uc
        nu = nu_abs - uc * cur
        acc_b = acc[i] * uc
        omega = 0.0
        for c in range(nq):
            omega += a[b, c] * qd[c]
        f_body = -(body[3, b] * acc_b + body[4, b] * acc_b.conjugate())
        f_body += omega * body[5, b] * 1j * nu_abs.conjugate()
        f_body -= complex(body[7, b] * abs(nu.real) * nu.real, body[8, b] * abs(nu.imag) * nu.imag)
        f_com = -mass * acc[b] - 1j * body[9, b]
        f_cob = f_body * us[b] + 1j * body[10, b]
        rot = body[5, b] * (nu_abs.real * nu_abs.imag) + body[6, b] * abs(omega) * omega
        for c in range(nq):
            nonlin[c] += (f_com * jac[b, c].conjugate()).real \
                + (f_cob * jac[i, c].conjugate()).real - rot * a[b, c]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def forward_dynamics(mm, nonlin, jat, f_a, j_e, f_e, qdd):  # pragma: no cover - compiled
    """Eq. (2) solved for ``qdd``: ``M qdd = J_a^T f_a - (C qd + D + Q) - J_e^T f_e``, in place.

    ``M`` is symmetric positive definite: a Cholesky factorisation (in a
    scratch copy; ``mm`` is not modified). Returns False if M is not positive
    definite (``qdd`` then undefined).
    """
    n = mm.shape[0]
    rhs = np.empty(n)
    for i in range(n):
        v = -nonlin[i] - j_e[0, i] * f_e[0] - j_e[1, i] * f_e[1]
        for k in range(jat.shape[1]):
            v += jat[i, k] * f_a[k]
        rhs[i] = v
    low = np.zeros((n, n))
    for j in range(n):
        d = mm[j, j]
        for k in range(j):
            d -= low[j, k] * low[j, k]
        if not d > 0.0:
            return False
        d = math.sqrt(d)
        low[j, j] = d
        for i in range(j + 1, n):
            v = mm[i, j]
            for k in range(j):
                v -= low[i, k] * low[j, k]
            low[i, j] = v / d
    for i in range(n):  # L y = rhs
        v = rhs[i]
        for k in range(i):
            v -= low[i, k] * qdd[k]
        qdd[i] = v / low[i, i]
    for i in range(n - 1, -1, -1):  # L^T qdd = y
        v = qdd[i]
        for k in range(i + 1, n):
            v -= low[k, i] * qdd[k]
        qdd[i] = v / low[i, i]
    return True
