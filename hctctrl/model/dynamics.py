"""Dynamics of eq. (2): M(q) qdd + C(q, qd) qd + D(q, qd, zeta) + Q(q) = f_q - J_e^T f_e.

Planar systems (the spatial model is :mod:`hctctrl.model.spatial_dynamics`).

Modelling choices, each an approximation written down because the paper does
not fix it:

* **Rigid-body inertia**: each body is a point mass at its COM plus, for planar
  systems, a rotational inertia about the COM, by default that of a uniform box
  ``m (L^2 + W^2) / 12`` (``Body.inertia`` overrides it).
* **Added mass** (no values in the paper): a diagonal matrix in the body frame
  acting at the COB; by default that of the body's equivalent ellipsoid with
  Lamb's k-factors (:mod:`hctctrl.model.added_mass`, which suits bluff bodies
  such as the paper's vehicle). ``Body.added_mass`` overrides it.
* **Current** (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
  Control*, 2011, section 8.3, irrotational current, constant over a model
  evaluation): the rigid body moves with its absolute velocity ``nu``; added
  mass and drag act on the velocity relative to the water ``nu_r = nu - nu_c``:
  ``M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r``.
  In generalized coordinates ``qd_r = qd - (zeta, 0, ...)`` (the current
  shifts only the vehicle's translation rates). The current's own acceleration
  (``M_A nu_c_dot``) is neglected: the current varies slowly.
* **Coriolis and centrifugal**: Christoffel symbols of the rigid-body part of
  M(q) at ``qd`` plus those of the added-mass part at ``qd_r``, so the added
  mass produces its Munk moment, also at rest in a current (Fossen's
  ``C_A(nu_r) nu_r``). :meth:`PlanarDynamics.coriolis` is the Christoffel
  matrix of the full M (``dM/dt - 2 C`` skew-symmetric); with no current its
  product with ``qd`` is the Coriolis term of :meth:`PlanarDynamics.terms`.
* **Drag**: Table IV's quadratic coefficients (Fossen's sign convention, <= 0)
  on the velocity of each body's COB relative to the current, in the body
  frame, plus ``M_qq |omega| omega`` on its angular velocity.
* **Restoring**: gravity ``m g`` down at each COM, buoyancy ``rho V g`` up at
  each COB (z points down).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.model.added_mass import ellipsoid_added_mass
from hctctrl.model.description import Body, SystemDescription
from hctctrl.model.kinematics import S2, PlanarChain


def default_added_mass(body: Body, rho: float, planar: bool) -> tuple[float, ...]:
    """Added-mass diagonal of a body [kg, kg m^2]: ``Body.added_mass`` or the equivalent ellipsoid.

    See :func:`hctctrl.model.added_mass.ellipsoid_added_mass`.

    Parameters
    ----------
    body : Body
        The body (vehicle or link).
    rho : float
        Water density [kg/m^3].
    planar : bool
        True for a planar system (x-z plane, pitch about y).
    """
    if body.added_mass is not None:
        return body.added_mass
    return ellipsoid_added_mass(body.length, body.width, body.volume, rho, planar)


class _BodyTable:
    """Per-body parameters stacked as arrays."""

    def __init__(self, desc: SystemDescription, planar: bool) -> None:
        bodies: list[Body] = [desc.vehicle, *desc.links]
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
    """M, C, D, Q and the potential energy of a planar HCT-UVMS.

    Parameters
    ----------
    desc : SystemDescription
        The system description.
    chain : PlanarChain
        The kinematic chain of the system.
    """

    n_e = 2
    """End-effector dimension (x, z)."""

    def __init__(self, desc: SystemDescription, chain: PlanarChain) -> None:
        self.chain = chain
        self.n_q = chain.n_q
        self.t = _BodyTable(desc, planar=True)
        self.local = np.concatenate([self.t.com, self.t.cob])
        self._chain_data: Any = None

    @property
    def chain_data(self) -> Any:
        """The :class:`hctctrl.model._compiled_planar.PlanarChainData` the kernels read.

        Built once (it imports numba). The ``2n + 1`` model points are the
        COMs, the COBs and the tip, as complex numbers ``x + i z`` in their
        body frame.
        """
        if self._chain_data is None:
            from hctctrl.model._compiled_planar import PlanarChainData  # lazy: numba

            ch, t = self.chain, self.t
            n = t.n
            ids = np.concatenate([np.arange(n), np.arange(n), [n - 1]])  # COMs, COBs, tip
            loc = np.concatenate([t.com, t.cob, [[ch.lengths[-1], 0.0]]])
            a = np.ascontiguousarray(ch.angle_coeff, dtype=float)  # (n, nq)

            def arr(x: object) -> FloatArray:
                return np.ascontiguousarray(x, dtype=float)

            self._chain_data = PlanarChainData(
                mount=arr([ch.mount[0], ch.mount[1], ch.mount_angle]),
                current=np.array(t.current[:2], dtype=float),
                lengths=arr(ch.lengths),
                link_joint=np.array(ch.link_joint, dtype=np.int64),
                joint_offsets=arr(ch.offsets),
                local=np.ascontiguousarray(loc[:, 0] + 1j * loc[:, 1]),
                mask=arr(ch.affects[ids]),
                angle_coeff=a,
                m_rot=arr((a.T * (t.inertia + t.added[:, 2])) @ a),
                mass=arr(t.mass),
                added_x=arr(t.added[:, 0]),
                added_z=arr(t.added[:, 1]),
                drag_u=arr(t.damping[:, 0]),
                drag_w=arr(t.damping[:, 1]),
                drag_rot=arr(t.damping[:, 2]),
                weight=arr(t.weight),
                buoyancy=arr(t.buoyancy),
            )
        return self._chain_data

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
        """M(q) (n_q, n_q) [kg, kg m, kg m^2]: rigid body plus added mass.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        angles, _, jac, _ = self._geometry(q, hessian=False)
        return self._mass(angles, jac)

    def mass_matrix_derivative(self, q: FloatArray) -> FloatArray:
        """dM/dq (n_q, n_q, n_q) with ``[i, j, k] = d M_ij / d q_k``.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        angles, _, jac, hes = self._geometry(q, hessian=True)
        rigid, added = self._dmass(angles, jac, hes)
        return rigid + added

    def _dmass(self, angles: FloatArray, jac: FloatArray,
               hes: FloatArray) -> tuple[FloatArray, FloatArray]:
        """dM/dq as its rigid-body and added-mass parts (the rotational part is constant)."""
        n = self.t.n
        jc, jb = jac[:n], jac[n:]
        hc, hb = hes[:n], hes[n:]
        kb = self._k(angles)
        dk = np.einsum("ij,bjk->bik", S2, kb) - np.einsum("bij,jk->bik", kb, S2)
        a = self.chain.angle_coeff
        t1 = np.einsum("b,bink,bim->nmk", self.t.mass, hc, jc)
        t2 = np.einsum("bij,bink,bjm->nmk", kb, hb, jb)
        rigid = t1 + np.transpose(t1, (1, 0, 2))
        added = t2 + np.transpose(t2, (1, 0, 2))
        added += np.einsum("bij,bin,bjm,bk->nmk", dk, jb, jb, a)
        return rigid, added

    @staticmethod
    def christoffel(dm: FloatArray, qd: FloatArray) -> FloatArray:
        """C(q, qd) from dM/dq: ``C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k``.

        Parameters
        ----------
        dm : FloatArray
            Derivatives dM/dq_k (n_q, n_q, n_q).
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        a = np.einsum("ijk,k->ij", dm, qd)
        b = np.einsum("ikj,k->ij", dm, qd)
        c = np.einsum("jki,k->ij", dm, qd)
        return 0.5 * (a + b - c)

    def coriolis(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        """C(q, qd) (n_q, n_q): Christoffel matrix of the full M(q) at the absolute ``qd``.

        Equals the Coriolis term of :meth:`terms` (``C qd``) when there is no
        current; in a current the added mass acts on ``qd_r`` (module notes).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        return self.christoffel(self.mass_matrix_derivative(q), qd)

    def relative_rates(self, qd: FloatArray) -> FloatArray:
        """``qd_r = qd - (zeta, 0, ...)``: generalized velocity relative to the water.

        Parameters
        ----------
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        qd_r = np.array(qd, dtype=float)
        qd_r[:2] -= self.t.current
        return qd_r

    def _coriolis_terms(self, angles: FloatArray, jac: FloatArray, hes: FloatArray,
                        qd: FloatArray) -> FloatArray:
        """``C_RB(q, qd) qd + C_A(q, qd_r) qd_r`` (Fossen's relative-velocity form)."""
        rigid, added = self._dmass(angles, jac, hes)
        qd_r = self.relative_rates(qd)
        return self.christoffel(rigid, qd) @ qd + self.christoffel(added, qd_r) @ qd_r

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
        """D(q, qd, zeta) (n_q,) [N, N m]: quadratic drag relative to the current.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        angles, _, jac, _ = self._geometry(q, hessian=False)
        return self._drag(angles, jac[self.t.n :], qd)

    def restoring(self, q: FloatArray) -> FloatArray:
        """Q(q) (n_q,) [N, N m]: gravity and buoyancy, left side of eq. (2).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        _, _, jac, _ = self._geometry(q, hessian=False)
        return self._restoring(jac)

    def potential_energy(self, q: FloatArray) -> float:
        """Gravity-plus-buoyancy potential V(q) with Q = dV/dq [J].

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        _, pts, _, _ = self._geometry(q, hessian=False)
        n = self.t.n
        return float(self.t.buoyancy @ pts[n:, 1] - self.t.weight @ pts[:n, 1])

    def _munk_at_rest(self, angles: FloatArray) -> FloatArray:
        """Munk moment of the current on bodies at rest, left side: ``(A_x - A_z) u_r w_r``.

        At rest ``qd_r = -(zeta, 0, ...)`` has no angular rate, so of
        ``C_A(q, qd_r) qd_r`` only this moment on each body angle remains.
        """
        t = self.t
        c, s = np.cos(angles), np.sin(angles)
        u = -(c * t.current[0] - s * t.current[1])  # body-frame velocity relative to the water
        w = -(s * t.current[0] + c * t.current[1])
        return ((t.added[:, 0] - t.added[:, 1]) * u * w) @ self.chain.angle_coeff

    def static_bias(self, q: FloatArray) -> FloatArray:
        """Bias h at rest (qd = qdd = 0): Q, current drag, the current's Munk moment [N, N m].

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        zero = np.zeros(self.chain.n_q)
        angles, _, jac, _ = self._geometry(q, hessian=False)
        return (self._munk_at_rest(angles) + self._drag(angles, jac[self.t.n :], zero)
                + self._restoring(jac))

    def terms(
        self, q: FloatArray, qd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(M, C qd, D, Q)`` at once, sharing one kinematics evaluation (for simulators).

        ``C qd`` is ``C_RB(q, qd) qd + C_A(q, qd_r) qd_r`` (module notes).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        angles, _, jac, hes = self._geometry(q, hessian=True)
        mm = self._mass(angles, jac)
        cqd = self._coriolis_terms(angles, jac, hes, qd)
        return mm, cqd, self._drag(angles, jac[self.t.n :], qd), self._restoring(jac)

    def bias(self, q: FloatArray, qd: FloatArray, qdd: FloatArray) -> FloatArray:
        """H = M qdd + C qd + D + Q (eq. 10).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        qdd : FloatArray
            Generalized acceleration (n_q,) [m/s^2, rad/s^2]; None: zero.
        """
        mm, cqd, d, r = self.terms(q, qd)
        return mm @ qdd + cqd + d + r
