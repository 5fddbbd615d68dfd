"""Compiled (numba) kernels of the model's control-loop paths (J_a^T fills, planar dynamics).

Imported lazily, on the first call that needs it, so that ``import hctctrl``
does not import numba; each kernel is compiled once and cached on disk
(``cache=True``), so later processes load it in milliseconds. The kernels do
no validation: their callers (:class:`~hctctrl.model.actuation.ActuationModel`)
check inputs and turn the integer codes they return into errors.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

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
    if not pose_is_finite(q, False):
        return -2
    if rot is None:
        rot = np.empty((2, 2))
    if u is None:
        u = np.empty(2)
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
    if not pose_is_finite(q, True):
        return -2
    if rot is None:
        rot = np.empty((3, 3))
    if t is None:
        t = np.empty((3, 3))
    if u is None:
        u = np.empty(3)
    if mom is None:
        mom = np.empty(3)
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


class ChainData(NamedTuple):
    """Per-system constants of a planar chain for :func:`planar_terms`, built once.

    ``n`` bodies (vehicle, then the links), ``n_q`` coordinates; the
    ``2n + 1`` model points are the COMs, the COBs and the tip, as complex
    numbers ``x + i z`` in their body frame.
    """

    mount: np.ndarray  # (3,) arm mount x, z in the vehicle frame [m] and its angle [rad]
    current: np.ndarray  # (2,) world water current (x, z) [m/s]; writable (a varying current)
    lengths: np.ndarray  # (n,) segment lengths [m]
    link_joint: np.ndarray  # (n-1,) int64 coordinate of each link's joint, -1 if none
    joint_offsets: np.ndarray  # (n-1,) joint angle offsets [rad]
    local: np.ndarray  # (2n+1,) complex body-frame points [m]
    mask: np.ndarray  # (2n+1, n_q) 1.0 where coordinate c moves the point
    angle_coeff: np.ndarray  # (n, n_q) body angle = angle_coeff @ q (minus constants)
    m_rot: np.ndarray  # (n_q, n_q) rotational inertia plus rotational added mass [kg m^2]
    mass: np.ndarray  # (n,) [kg]
    added_x: np.ndarray  # (n,) added mass along the body x axis [kg]
    added_z: np.ndarray  # (n,) added mass along the body z axis [kg]
    drag_u: np.ndarray  # (n,) X_uu [N s^2/m^2], <= 0
    drag_w: np.ndarray  # (n,) Z_ww [N s^2/m^2], <= 0
    drag_rot: np.ndarray  # (n,) M_qq [N m s^2], <= 0
    weight: np.ndarray  # (n,) m g [N]
    buoyancy: np.ndarray  # (n,) rho V g [N]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def planar_terms(chain, q, qd, full, mm, nonlin, x_e, j_e, jd_qd):  # pragma: no cover - compiled
    """``M``, ``C qd + D + Q``, ``x_e``, ``J_e``, ``Jdot_e qd`` of a planar chain, in place.

    The arithmetic of :class:`hctctrl.model.dynamics.PlanarTermsEvaluator`
    (whose docstring derives it) in scalar loops over complex numbers.

    Parameters
    ----------
    chain : ChainData
        The system's constants.
    q, qd : numpy.ndarray
        (n_q,) configuration and velocity.
    full : bool
        False: only the end-effector outputs (``mm``, ``nonlin`` untouched).
    mm, nonlin, x_e, j_e, jd_qd : numpy.ndarray
        Outputs (n_q, n_q), (n_q,), (2,), (2, n_q), (2,).
    """
    lengths, local, mask = chain.lengths, chain.local, chain.mask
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
    o = base + ub * complex(chain.mount[0], chain.mount[1])
    phi = th + chain.mount[2]
    for b in range(1, n):
        if b > 1:
            o += lengths[b - 1] * ub
        k = chain.link_joint[b - 1]
        if k >= 0:
            phi += q[k] + chain.joint_offsets[b - 1]
            piv[npiv] = o
            npiv += 1
        ub = complex(math.cos(phi), -math.sin(phi))
        us[b], org[b] = ub, o
    # bias acceleration coefficients: a = -sum_s omega_s^2 w_s
    coef = np.empty(nq)
    coef[0], coef[1] = 0.0, 0.0
    w, prev = 0.0, 0.0
    for c in range(2, nq):
        w += qd[c]
        coef[c] = w * w - prev
        prev = w * w
    # point positions, Jacobians (jac), velocities (vel) and bias accelerations (acc)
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
    cur = complex(chain.current[0], chain.current[1])
    for c in range(nq):
        for d in range(nq):
            mm[c, d] = chain.m_rot[c, d]
        nonlin[c] = 0.0
    jb = np.empty(nq, dtype=np.complex128)
    for b in range(n):
        mass, ax, az = chain.mass[b], chain.added_x[b], chain.added_z[b]
        iso, aniso, d_a = 0.5 * (ax + az), 0.5 * (ax - az), az - ax
        uc = us[b].conjugate()
        i = n + b  # the COB point of body b
        for c in range(nq):
            jb[c] = jac[i, c] * uc
        # M += m J_c^T J_c + J_b^T diag(A_x, A_z) J_b (body frame at the COB)
        for c in range(nq):
            jr, ji, br, bi = jac[b, c].real, jac[b, c].imag, jb[c].real, jb[c].imag
            for d in range(c, nq):
                v = mass * (jr * jac[b, d].real + ji * jac[b, d].imag) \
                    + ax * br * jb[d].real + az * bi * jb[d].imag
                mm[c, d] += v
                if d != c:
                    mm[d, c] += v
        # body-frame COB velocity relative to the water (Fossen's nu_r); added mass
        # and drag act on it, the rigid body on the absolute velocity
        nu = (vel[i] - cur) * uc
        acc_b = acc[i] * uc
        omega = 0.0
        for c in range(nq):
            omega += chain.angle_coeff[b, c] * qd[c]
        f_body = -(iso * acc_b + aniso * acc_b.conjugate())
        f_body += omega * d_a * 1j * nu.conjugate()
        f_body -= complex(chain.drag_u[b] * abs(nu.real) * nu.real,
                          chain.drag_w[b] * abs(nu.imag) * nu.imag)
        f_com = -mass * acc[b] - 1j * chain.weight[b]
        f_cob = f_body * us[b] + 1j * chain.buoyancy[b]
        # Munk moment of the added mass, rotational drag
        rot = d_a * (nu.real * nu.imag) + chain.drag_rot[b] * abs(omega) * omega
        for c in range(nq):
            nonlin[c] += (f_com * jac[b, c].conjugate()).real \
                + (f_cob * jac[i, c].conjugate()).real - rot * chain.angle_coeff[b, c]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def solve_spd(mm, rhs, out):  # pragma: no cover - compiled
    """``M out = rhs`` for a symmetric positive definite ``M`` (Cholesky in a scratch copy).

    Returns False if M is not positive definite (``out`` then undefined).
    """
    n = mm.shape[0]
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
            v -= low[i, k] * out[k]
        out[i] = v / low[i, i]
    for i in range(n - 1, -1, -1):  # L^T out = y
        v = out[i]
        for k in range(i + 1, n):
            v -= low[k, i] * out[k]
        out[i] = v / low[i, i]
    return True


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
    return solve_spd(mm, rhs, qdd)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _stage(chain, q, qd, tau, mm, nonlin, x_e, j_e, jd, qdd):  # pragma: no cover - compiled
    planar_terms(chain, q, qd, True, mm, nonlin, x_e, j_e, jd)
    return acceleration_from_terms(mm, nonlin, tau, qdd)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def acceleration_from_terms(mm, nonlin, tau, qdd):  # pragma: no cover - compiled
    """``qdd`` of ``M qdd = tau - (C qd + D + Q)``, in place; False if M is not SPD."""
    rhs = np.empty(tau.shape[0])
    for i in range(tau.shape[0]):
        rhs[i] = tau[i] - nonlin[i]
    return solve_spd(mm, rhs, qdd)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def rk4_step(chain, q, qd, tau, dt, q_out, qd_out):  # pragma: no cover - compiled
    """One classical RK4 step of ``M qdd + C qd + D + Q = tau`` with ``tau`` held over the step.

    ``tau`` (n_q,) is the generalized input ``J_a^T f_a - J_e^T f_e`` [N, N m]
    at the start of the step (a zero-order hold, like the actuator forces).
    Returns False if M is not positive definite at a stage.
    """
    n = q.shape[0]
    mm, nonlin = np.empty((n, n)), np.empty(n)
    x_e, j_e, jd = np.empty(2), np.empty((2, n)), np.empty(2)
    k1 = np.empty(n)
    if not _stage(chain, q, qd, tau, mm, nonlin, x_e, j_e, jd, k1):
        return False
    return _rk4_stages(chain, q, qd, tau, dt, k1, q_out, qd_out)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def rk4_step_from(chain, q, qd, tau, dt, mm0, nonlin0, q_out,
                  qd_out):  # pragma: no cover - compiled
    """:func:`rk4_step` with the first stage's ``M`` and ``C qd + D + Q`` at ``(q, qd)`` given.

    The same numbers as :func:`rk4_step` when ``mm0, nonlin0`` are
    :func:`planar_terms` at ``(q, qd)`` (a simulator has them already: the
    tip's state at the start of the step needs the same evaluation).
    """
    k1 = np.empty(q.shape[0])
    if not acceleration_from_terms(mm0, nonlin0, tau, k1):
        return False
    return _rk4_stages(chain, q, qd, tau, dt, k1, q_out, qd_out)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _rk4_stages(chain, q, qd, tau, dt, k1, q_out, qd_out):  # pragma: no cover - compiled
    """Stages 2-4 of :func:`rk4_step` and the combination, from stage 1's acceleration ``k1``."""
    n = q.shape[0]
    mm, nonlin = np.empty((n, n)), np.empty(n)
    x_e, j_e, jd = np.empty(2), np.empty((2, n)), np.empty(2)
    k2, k3, k4 = np.empty(n), np.empty(n), np.empty(n)
    qs, vs = np.empty(n), np.empty(n)
    v2, v3 = np.empty(n), np.empty(n)
    for i in range(n):
        qs[i] = q[i] + 0.5 * dt * qd[i]
        vs[i] = qd[i] + 0.5 * dt * k1[i]
        v2[i] = vs[i]
    if not _stage(chain, qs, vs, tau, mm, nonlin, x_e, j_e, jd, k2):
        return False
    for i in range(n):
        qs[i] = q[i] + 0.5 * dt * v2[i]
        vs[i] = qd[i] + 0.5 * dt * k2[i]
        v3[i] = vs[i]
    if not _stage(chain, qs, vs, tau, mm, nonlin, x_e, j_e, jd, k3):
        return False
    for i in range(n):
        qs[i] = q[i] + dt * v3[i]
        vs[i] = qd[i] + dt * k3[i]
    if not _stage(chain, qs, vs, tau, mm, nonlin, x_e, j_e, jd, k4):
        return False
    for i in range(n):
        q_out[i] = q[i] + dt / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + vs[i])
        qd_out[i] = qd[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return True
