"""Dynamics of eq. (2): M(q) qdd + C(q, qd) qd + D(q, qd, zeta) + Q(q) = f_q - J_e^T f_e.

Planar systems get the full model; spatial systems get the static terms that
the force sets need (restoring forces and current drag at rest).

Modelling choices, each an approximation written down because the paper does
not fix it:

* **Rigid-body inertia**: each body is a point mass at its COM plus, for planar
  systems, a rotational inertia about the COM, by default that of a uniform box
  ``m (L^2 + W^2) / 12`` (``Body.inertia`` overrides it).
* **Added mass** (no values in the paper): a diagonal matrix in the body frame
  acting at the COB; by default strip theory for a cylinder of length L and
  diameter W along the body x axis: transverse ``rho pi (W/2)^2 L``, axial
  ``0.1 rho V`` (the order of an elongated body's axial coefficient), rotational
  ``rho pi (W/2)^2 L^3 / 12``. ``Body.added_mass`` overrides it. Added mass acts
  on the absolute velocity; the current only enters the drag.
* **Coriolis and centrifugal** C(q, qd) are the Christoffel symbols of the full
  M(q), so ``dM/dt - 2 C`` is skew-symmetric and the added mass produces its
  Munk moment.
* **Drag**: Table IV's quadratic coefficients (Fossen's sign convention, <= 0)
  on the velocity of each body's COB relative to the current, in the body
  frame, plus ``M_qq |omega| omega`` on its angular velocity.
* **Restoring**: gravity ``m g`` down at each COM, buoyancy ``rho V g`` up at
  each COB (z points down).
"""

from __future__ import annotations

import math

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.exceptions import ModelError
from hctctrl.model.description import Body, SystemDescription
from hctctrl.model.kinematics import S2, PlanarChain, SpatialChain


def default_added_mass(body: Body, rho: float, planar: bool) -> tuple[float, ...]:
    """Strip-theory added-mass diagonal of a body (see the module notes) [kg, kg m^2]."""
    if body.added_mass is not None:
        return body.added_mass
    area = math.pi * (0.5 * body.width) ** 2
    trans = rho * area * body.length
    axial = 0.1 * rho * body.volume
    rot = rho * area * body.length**3 / 12.0
    if planar:
        return (axial, trans, rot)
    return (axial, trans, trans, 0.0, rot, rot)


class _BodyTable:
    """Per-body parameters stacked as arrays."""

    def __init__(self, desc: SystemDescription, planar: bool) -> None:
        bodies: list[Body] = [desc.vehicle, *desc.arm.links]
        env = desc.environment
        self.n = len(bodies)
        self.mass = np.array([b.mass for b in bodies])
        self.volume = np.array([b.volume for b in bodies])
        self.com = np.array([b.com for b in bodies])
        self.cob = np.array([b.cob for b in bodies])
        self.damping = np.array([b.damping for b in bodies])
        self.added = np.array([default_added_mass(b, env.water_density, planar) for b in bodies])
        self.inertia = np.array(
            [
                b.inertia if b.inertia is not None else b.mass * (b.length**2 + b.width**2) / 12.0
                for b in bodies
            ]
        )
        self.rho = env.water_density
        self.g = env.gravity
        self.current = np.array(env.current)
        self.weight = self.mass * self.g
        self.buoyancy = self.rho * self.volume * self.g
        ids = np.arange(self.n)
        self.ids2 = np.concatenate([ids, ids])  # COMs then COBs


class PlanarDynamics:
    """M, C, D, Q and the potential energy of a planar HCT-UVMS."""

    def __init__(self, desc: SystemDescription, chain: PlanarChain) -> None:
        self.chain = chain
        self.t = _BodyTable(desc, planar=True)
        self.local = np.concatenate([self.t.com, self.t.cob])

    def _geometry(self, q: FloatArray, hessian: bool):
        ch = self.chain
        origins, angles = ch.frames(q)
        pts = ch.points(origins, angles, self.t.ids2, self.local)
        jac, hes = ch.point_jacobians(origins, pts, self.t.ids2, hessian=hessian)
        return angles, pts, jac, hes

    def _k(self, angles: FloatArray) -> FloatArray:
        """Translational added mass in the world frame, R A R^T per body (n, 2, 2)."""
        c, s = np.cos(angles), np.sin(angles)
        ax, az = self.t.added[:, 0], self.t.added[:, 1]
        k = np.empty((self.t.n, 2, 2))
        k[:, 0, 0] = ax * c * c + az * s * s
        k[:, 1, 1] = ax * s * s + az * c * c
        k[:, 0, 1] = k[:, 1, 0] = (az - ax) * c * s
        return k

    def _mass(self, angles: FloatArray, jac: FloatArray) -> FloatArray:
        n = self.t.n
        jc, jb = jac[:n], jac[n:]
        a = self.chain.angle_coeff  # (n, n_q)
        kb = self._k(angles)
        mm = np.einsum("b,bin,bim->nm", self.t.mass, jc, jc)
        mm += np.einsum("bij,bin,bjm->nm", kb, jb, jb)
        mm += np.einsum("b,bn,bm->nm", self.t.inertia + self.t.added[:, 2], a, a)
        return mm

    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """M(q) (n_q, n_q) [kg, kg m, kg m^2]: rigid body plus added mass."""
        angles, _, jac, _ = self._geometry(q, hessian=False)
        return self._mass(angles, jac)

    def mass_matrix_derivative(self, q: FloatArray) -> FloatArray:
        """dM/dq (n_q, n_q, n_q) with ``[i, j, k] = d M_ij / d q_k``."""
        angles, _, jac, hes = self._geometry(q, hessian=True)
        return self._dmass(angles, jac, hes)

    def _dmass(self, angles: FloatArray, jac: FloatArray, hes: FloatArray) -> FloatArray:
        n = self.t.n
        jc, jb = jac[:n], jac[n:]
        hc, hb = hes[:n], hes[n:]
        kb = self._k(angles)
        dk = np.einsum("ij,bjk->bik", S2, kb) - np.einsum("bij,jk->bik", kb, S2)
        a = self.chain.angle_coeff
        t1 = np.einsum("b,bink,bim->nmk", self.t.mass, hc, jc)
        t2 = np.einsum("bij,bink,bjm->nmk", kb, hb, jb)
        dm = t1 + np.transpose(t1, (1, 0, 2)) + t2 + np.transpose(t2, (1, 0, 2))
        dm += np.einsum("bij,bin,bjm,bk->nmk", dk, jb, jb, a)
        return dm

    @staticmethod
    def christoffel(dm: FloatArray, qd: FloatArray) -> FloatArray:
        """C(q, qd) from dM/dq: ``C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k``."""
        a = np.einsum("ijk,k->ij", dm, qd)
        b = np.einsum("ikj,k->ij", dm, qd)
        c = np.einsum("jki,k->ij", dm, qd)
        return 0.5 * (a + b - c)

    def coriolis(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        """C(q, qd) (n_q, n_q): Coriolis and centrifugal matrix, C qd in eq. (2)."""
        return self.christoffel(self.mass_matrix_derivative(q), qd)

    def _drag(self, angles: FloatArray, jac_b: FloatArray, qd: FloatArray) -> FloatArray:
        t = self.t
        v = jac_b @ qd - t.current  # (n, 2) world relative velocity at the COBs
        c, s = np.cos(angles), np.sin(angles)
        # body frame: nu = R^T v, R = [[c, s], [-s, c]]
        u = c * v[:, 0] - s * v[:, 1]
        w = s * v[:, 0] + c * v[:, 1]
        fu = t.damping[:, 0] * np.abs(u) * u
        fw = t.damping[:, 1] * np.abs(w) * w
        fx = c * fu + s * fw
        fz = -s * fu + c * fw
        omega = self.chain.angle_coeff @ qd
        mom = t.damping[:, 2] * np.abs(omega) * omega
        gen = np.einsum("bi,bin->n", np.stack([fx, fz], axis=1), jac_b)
        gen += mom @ self.chain.angle_coeff
        return -gen  # D is on the left of eq. (2)

    def _restoring(self, jac: FloatArray) -> FloatArray:
        n = self.t.n
        return jac[n:, 1, :].T @ self.t.buoyancy - jac[:n, 1, :].T @ self.t.weight

    def damping(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        """D(q, qd, zeta) (n_q,) [N, N m]: quadratic drag relative to the current."""
        angles, _, jac, _ = self._geometry(q, hessian=False)
        return self._drag(angles, jac[self.t.n :], qd)

    def restoring(self, q: FloatArray) -> FloatArray:
        """Q(q) (n_q,) [N, N m]: gravity and buoyancy, left side of eq. (2)."""
        _, _, jac, _ = self._geometry(q, hessian=False)
        return self._restoring(jac)

    def potential_energy(self, q: FloatArray) -> float:
        """Gravity-plus-buoyancy potential V(q) with Q = dV/dq [J]."""
        _, pts, _, _ = self._geometry(q, hessian=False)
        n = self.t.n
        return float(self.t.buoyancy @ pts[n:, 1] - self.t.weight @ pts[:n, 1])

    def terms(
        self, q: FloatArray, qd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(M, C qd, D, Q)`` at once, sharing one kinematics evaluation (for simulators)."""
        angles, _, jac, hes = self._geometry(q, hessian=True)
        mm = self._mass(angles, jac)
        cqd = self.christoffel(self._dmass(angles, jac, hes), qd) @ qd
        return mm, cqd, self._drag(angles, jac[self.t.n :], qd), self._restoring(jac)

    def bias(self, q: FloatArray, qd: FloatArray, qdd: FloatArray) -> FloatArray:
        """H = M qdd + C qd + D + Q (eq. 10)."""
        mm, cqd, d, r = self.terms(q, qd)
        return mm @ qdd + cqd + d + r


class SpatialStatics:
    """Static bias of a spatial system: restoring forces and current drag at rest."""

    def __init__(self, desc: SystemDescription, chain: SpatialChain) -> None:
        self.chain = chain
        self.t = _BodyTable(desc, planar=False)
        self.local = np.concatenate([self.t.com, self.t.cob])

    def _geometry(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        ch, t = self.chain, self.t
        origins, rots, axes = ch.frames(q)
        pts = ch.points(origins, rots, t.ids2, self.local)
        return rots, ch.point_jacobians(q, origins, axes, pts, t.ids2)

    def _restoring(self, jac: FloatArray) -> FloatArray:
        n, t = self.t.n, self.t
        return jac[n:, 2, :].T @ t.buoyancy - jac[:n, 2, :].T @ t.weight

    def _drag_at_rest(self, rots: FloatArray, jac: FloatArray) -> FloatArray:
        t = self.t
        rel = -np.einsum("bji,j->bi", rots, t.current)  # body-frame velocity relative to water
        f_body = t.damping[:, :3] * np.abs(rel) * rel
        f_world = np.einsum("bij,bj->bi", rots, f_body)
        return -np.einsum("bi,bin->n", f_world, jac[t.n :])

    def restoring(self, q: FloatArray) -> FloatArray:
        """Q(q) (n_q,) [N, N m]: gravity at the COMs, buoyancy at the COBs."""
        return self._restoring(self._geometry(q)[1])

    def static_bias(self, q: FloatArray) -> FloatArray:
        """Q(q) + D(q, 0, zeta) (n_q,) [N, N m]."""
        rots, jac = self._geometry(q)
        return self._restoring(jac) + self._drag_at_rest(rots, jac)


class PlanarTermsEvaluator:
    """Fast ``(M, n, x_e, J_e, Jdot_e qd)``, ``n = C qd + D + Q``, for simulators and controllers.

    Same model as :class:`PlanarDynamics`, organised for speed: planar vectors
    are complex numbers ``x + i z`` (a body-frame vector ``b`` is ``e^{-i phi} b``
    in the world; ``S r = -i r``) and no Hessian is formed. With ``v = J qd``
    the velocity of a point and ``a = Jdot qd`` its bias acceleration (for a
    planar chain ``a = -sum_s omega_s^2 w_s`` over the world segment vectors
    from the vehicle origin to the point), Lagrange's equations give

    * point masses: ``C qd = sum m J_c^T a_c``;
    * added mass ``K = R diag(A_x, A_z) R^T`` at the COB, body-frame velocity
      ``(nu_u, nu_w)``: ``J_b^T (K a_b + omega (A_z - A_x)(nu_w u + nu_u w))
      - a_b (A_z - A_x) nu_u nu_w`` (the last term is the Munk moment);
    * rotational inertia: constant, no Coriolis term.

    The arithmetic runs in one compiled call
    (:func:`hctctrl.model._compiled.planar_terms`, about 3 us for the paper's
    system), compiled or loaded from numba's cache when the evaluator is
    built. The tests check the result against the Christoffel symbols of
    :class:`PlanarDynamics` on the paper's system and on random chains.
    """

    def __init__(self, dyn: PlanarDynamics) -> None:
        ch, t = dyn.chain, dyn.t
        self.t = t
        n, nq = t.n, ch.n_q
        self.n, self.nq = n, nq
        ids = np.concatenate([np.arange(n), np.arange(n), [n - 1]])  # COMs, COBs, tip
        loc = np.concatenate([t.com, t.cob, [[ch.lengths[-1], 0.0]]])
        self._local = np.ascontiguousarray(loc[:, 0] + 1j * loc[:, 1])
        self._mask = np.ascontiguousarray(ch.affects[ids], dtype=float)  # (2n+1, nq)
        self._a = np.ascontiguousarray(ch.angle_coeff, dtype=float)  # (n, nq)
        self._m_rot = np.ascontiguousarray((self._a.T * (t.inertia + t.added[:, 2])) @ self._a)
        self._lengths = np.ascontiguousarray(ch.lengths, dtype=float)
        self._link_joint = np.array(ch.link_joint, dtype=np.int64)
        self._joint_offsets = np.array(ch.offsets, dtype=float)
        ax, az = t.added[:, 0], t.added[:, 1]
        self._body = np.ascontiguousarray(np.vstack([
            t.mass, ax, az, 0.5 * (ax + az), 0.5 * (ax - az), az - ax,
            t.damping[:, 2], t.damping[:, 0], t.damping[:, 1], t.weight, t.buoyancy,
        ]), dtype=float)
        self._geo = np.array([ch.mount[0], ch.mount[1], ch.mount_angle,
                              t.current[0], t.current[1]], dtype=float)
        self._dummy_m = np.zeros((0, 0))
        self._dummy_v = np.zeros(0)
        from hctctrl.model import _compiled  # lazy: numba only when a loop needs it

        self._kernel = _compiled.planar_terms
        self._forward = _compiled.forward_dynamics
        # compile (or load from numba's cache) now, not in the caller's loop
        terms = self.evaluate(np.zeros(nq), np.zeros(nq))
        self.end_effector(np.zeros(nq), np.zeros(nq))
        self._forward(terms[0], terms[1], np.zeros((nq, 1)), np.zeros(1), terms[3],
                      np.zeros(2), np.empty(nq))

    @property
    def current(self) -> tuple[float, float]:
        """Water current (x, z) in the world frame [m/s] (settable: a varying current)."""
        return float(self._geo[3]), float(self._geo[4])

    @current.setter
    def current(self, value: tuple[float, float]) -> None:
        self._geo[3], self._geo[4] = float(value[0]), float(value[1])

    def end_effector(self, q: FloatArray, qd: FloatArray):
        """``(x_e, J_e, Jdot_e qd)`` only (no validation)."""
        x_e, j_e, jd = np.empty(2), np.empty((2, self.nq)), np.empty(2)
        self._kernel(q, qd, self._geo, self._lengths, self._link_joint, self._joint_offsets,
                     self._local, self._mask, self._a, self._m_rot, self._body, False,
                     self._dummy_m, self._dummy_v, x_e, j_e, jd)
        return x_e, j_e, jd

    def evaluate(self, q: FloatArray, qd: FloatArray):
        """``(M, C qd + D + Q, x_e, J_e, Jdot_e qd)`` at ``(q, qd)`` (no validation; new arrays)."""
        nq = self.nq
        mm, nonlin = np.empty((nq, nq)), np.empty(nq)
        x_e, j_e, jd = np.empty(2), np.empty((2, nq)), np.empty(2)
        self._kernel(q, qd, self._geo, self._lengths, self._link_joint, self._joint_offsets,
                     self._local, self._mask, self._a, self._m_rot, self._body, True,
                     mm, nonlin, x_e, j_e, jd)
        return mm, nonlin, x_e, j_e, jd

    def acceleration(self, terms: tuple, jat: FloatArray, f_a: FloatArray,
                     f_e: FloatArray) -> FloatArray:
        """``qdd`` from eq. (2) with the terms of :meth:`evaluate` (one compiled call).

        Parameters
        ----------
        terms : tuple
            ``evaluate(q, qd)`` at the same state.
        jat : numpy.ndarray
            J_a^T(q) (n_q, n_a).
        f_a : numpy.ndarray
            Applied actuator forces (n_a,) [N, N m].
        f_e : numpy.ndarray
            Force the end-effector applies to the environment (2,) [N].
        """
        mm, nonlin, _, j_e, _ = terms
        qdd = np.empty(self.nq)
        if not self._forward(mm, nonlin, jat, f_a, j_e, f_e, qdd):
            raise ModelError("the mass matrix is not positive definite at this state; "
                             "check the body masses and added masses of the description")
        return qdd

