"""Compiled (numba) dynamics terms of a planar chain: the closed-form Lagrangian in complex numbers.

The planar specialisation of :func:`hctctrl.model._compiled_dynamics.chain_terms`
(the generic RK4 and forward dynamics reach it through that function; the
spatial chain's is :mod:`hctctrl.model._compiled_rnea`). Same model as
:class:`hctctrl.model.dynamics.Dynamics` of a planar chain, organised for speed: planar
vectors are complex numbers ``x + i z`` (a body-frame vector ``b`` is
``e^{-i phi} b`` in the world; ``S r = -i r``) and no Hessian is formed. With
``v = J qd`` the velocity of a point and ``a = Jdot qd`` its bias acceleration
(for a planar chain ``a = -sum_s omega_s^2 w_s`` over the world segment vectors
from the vehicle origin to the point), Lagrange's equations give

* point masses: ``C qd = sum m J_c^T a_c``;
* added mass ``K = R diag(A_x, A_z) R^T`` at the COB, body-frame velocity
  relative to the water ``(nu_u, nu_w)`` (Fossen's ``nu_r``):
  ``J_b^T (K a_b + omega (A_z - A_x)(nu_w u + nu_u w))
  - a_b (A_z - A_x) nu_u nu_w`` (the last term is the Munk moment);
* rotational inertia: constant, no Coriolis term.

The tests check the result against the Christoffel symbols of
:class:`~hctctrl.model.dynamics.Dynamics` on the paper's system and on
random chains, and against the spatial formulation restricted to the plane.

Imported lazily, on the first call that needs it, so that ``import hctctrl``
does not import numba; compiled once and cached on disk. No validation.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np


class PlanarChainData(NamedTuple):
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

    The arithmetic of the module notes in scalar loops over complex numbers.

    Parameters
    ----------
    chain : PlanarChainData or its record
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
