"""Dynamics of eq. (2): M(q) qdd + C(q, qd) qd + D(q, qd, zeta) + Q(q) = f_q - J_e^T f_e.

One model for every chain, the dimension as data: :class:`Dynamics` of a
planar system (the paper's: x-z plane, pitch about y, ``q = (x, z, theta,
q_1..q_nm)``, ``n_e = 2``) or of a spatial one (``q = (x, y, z, roll, pitch,
yaw, q_1..q_nm)`` as in :class:`hctctrl.model.kinematics.SpatialChain`,
``n_e = 3``). The terms of eq. (2) are written once on two primitives of the
chain type: its mass matrix and one inverse-dynamics pass with a weight per
term (:meth:`Dynamics.bias`, :meth:`Dynamics.damping`, :meth:`Dynamics.restoring`,
... are that pass with some weights zero). The planar chain computes them from
its point Jacobians and the Christoffel symbols of M (numpy); the spatial
chain by the composite-rigid-body algorithm and recursive Newton-Euler
(compiled, :mod:`hctctrl.model._compiled_rnea`). The compiled kernels of the
simulators (:mod:`hctctrl.model._compiled_dynamics`, one RK4 for both) read
:attr:`Dynamics.chain_data`.

Modelling choices, each an approximation written down because the paper does
not fix it (planar and spatial alike; the planar model is the spatial one
restricted to the plane, which the tests check):

* **Rigid-body inertia**: each body is a point mass at its COM plus a
  rotational inertia about the COM (``Body.inertia``), by default that of a
  box of length L and square section W: ``m (L^2 + W^2) / 12`` about the
  pitch (and yaw) axis, ``m W^2 / 6`` about the roll axis
  (:func:`rotational_inertia`).
* **Added mass** (no values in the paper): a diagonal matrix in the body frame
  acting at the COB; by default that of the body's equivalent ellipsoid with
  Lamb's k-factors (:func:`default_added_mass`,
  :mod:`hctctrl.model.added_mass`, which suits bluff bodies such as the
  paper's vehicle). ``Body.added_mass`` overrides it. Spatially it is moved to
  the body origin as ``X^T diag X`` (:func:`inertia_at_origin`).
* **Current** (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
  Control*, 2011, section 8.3, irrotational current, constant over a model
  evaluation): the rigid body moves with its absolute velocity ``nu``; added
  mass and drag act on the velocity relative to the water ``nu_r = nu - nu_c``:
  ``M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r``.
  In generalized coordinates ``qd_r = qd - (zeta, 0, ...)`` (the current
  shifts only the vehicle's translation rates: the vehicle's body Jacobian
  does not depend on its position). The current's own acceleration
  (``M_A nu_c_dot``) is neglected: the current varies slowly.
* **Coriolis and centrifugal**: those of the rigid-body part of M(q) at
  ``qd`` plus those of the added-mass part at ``qd_r``, so the added mass
  produces its Munk moment, also at rest in a current (Fossen's
  ``C_A(nu_r) nu_r``). :meth:`Dynamics.coriolis` is the Christoffel matrix of
  the full M at the absolute ``qd`` (``dM/dt - 2 C`` skew-symmetric; without
  drag, current and restoring forces energy is conserved); with no current
  its product with ``qd`` is the Coriolis term of :meth:`Dynamics.terms`.
* **Drag**: the quadratic diagonal of ``Body.damping`` (Fossen's sign
  convention, <= 0; Table IV for the paper's system) on the velocity of each
  body's COB relative to the current, in the body frame, plus its angular
  part on the body's angular velocity.
* **Restoring**: gravity ``m g`` down at each COM, buoyancy ``rho V g`` up at
  each COB (z points down); ``Q(q) = dV/dq`` with ``V`` the potential energy.

Algorithms. Planar: ``M = sum m J_c^T J_c + J_b^T K J_b + I a a^T`` over the
bodies (``K = R A R^T``), ``C`` from ``dM/dq`` (the point Hessians). Spatial:
``M`` by the composite-rigid-body algorithm, ``M qdd + C qd + D + Q`` by
recursive Newton-Euler (the vehicle is a 6-DOF root "joint" with motion
subspace ``blockdiag(R^T, T)``), spatial vectors ordered ``(linear,
angular)``, ``C(nu) nu = nu x* (I nu)`` (Kirchhoff). Both: ``C(q, qd)`` as a
matrix from the quadratic form ``c(v) = C(q, v) v`` by polarization, column
``j`` = ``(c(qd + e_j) - c(qd - e_j)) / 4``, exact because ``c`` is quadratic
in v. The tests check all of it against a Lagrangian built from the kinetic
energy by finite differences, the planar Christoffel symbols against the
compiled kernels and the spatial terms against Pinocchio (rigid bodies).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import FloatArray
from hctctrl.model.added_mass import ellipsoid_added_mass
from hctctrl.model.description import Body, SystemDescription
from hctctrl.model.kinematics import S2, PlanarChain, SpatialChain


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


def rotational_inertia(body: Body) -> tuple[float, float, float]:
    """Diagonal rotational inertia about the COM, body frame [kg m^2] (see the module notes).

    Parameters
    ----------
    body : Body
        The body (vehicle or link).
    """
    if body.inertia is not None and isinstance(body.inertia, tuple):
        return (body.inertia[0], body.inertia[1], body.inertia[2])
    m, length, width = body.mass, body.length, body.width
    side = m * (length**2 + width**2) / 12.0
    return (m * width**2 / 6.0, side, side)


def _skew(v: FloatArray) -> FloatArray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def inertia_at_origin(point: ArrayLike, diagonal: ArrayLike) -> FloatArray:
    """6x6 inertia at the body origin of a diagonal one given at ``point`` [kg, kg m, kg m^2].

    ``diagonal`` is ``(m_x, m_y, m_z, I_x, I_y, I_z)`` in body axes at the body-frame
    ``point`` [m]; the result is ``X^T diag X`` with ``X = [[1, -S(p)], [0, 1]]``
    (``(linear, angular)`` order), so the kinetic energy is ``1/2 nu^T I nu``.

    Parameters
    ----------
    point : array_like
        Point (3,) [m] relative to the origin.
    diagonal : array_like
        Principal moments of inertia (3,) [kg m^2].
    """
    x = np.eye(6)
    x[0:3, 3:6] = -_skew(np.asarray(point, dtype=float))
    return x.T @ np.diag(np.asarray(diagonal, dtype=float)) @ x


class _BodyTable:
    """Per-body parameters stacked as arrays, in the system's dimension.

    ``added`` is (n, 3) planar (x, z, pitch) or (n, 6) spatial; ``inertia``
    is (n,) planar (about the pitch axis) or (n, 3) spatial (the diagonal).
    """

    def __init__(self, desc: SystemDescription, planar: bool) -> None:
        bodies: list[Body] = [desc.vehicle, *desc.links]
        env = desc.environment
        self.n = len(bodies)
        self.mass = np.array([b.mass for b in bodies])
        self.volume = np.array([b.volume for b in bodies])
        self.com = np.array([b.com for b in bodies], dtype=float)
        self.cob = np.array([b.cob for b in bodies], dtype=float)
        self.damping = np.array([b.damping for b in bodies], dtype=float)
        self.added = np.array([default_added_mass(b, env.water_density, planar) for b in bodies])
        if planar:
            self.inertia = np.array([
                b.inertia if b.inertia is not None else b.mass * (b.length**2 + b.width**2) / 12.0
                for b in bodies
            ])
        else:
            self.inertia = np.array([rotational_inertia(b) for b in bodies])
        self.rho = env.water_density
        self.g = env.gravity
        self.current = np.array(env.current, dtype=float)
        self.weight = self.mass * self.g
        self.buoyancy = self.rho * self.volume * self.g


class _PlanarTerms:
    """The planar chain's primitives: point Jacobians, the Christoffel symbols of M."""

    def __init__(self, t: _BodyTable, chain: PlanarChain) -> None:
        self.t, self.chain = t, chain
        ids = np.arange(t.n)
        self.ids2 = np.concatenate([ids, ids])  # COMs then COBs
        self.local = np.concatenate([t.com, t.cob])
        self._chain_data: Any = None

    @property
    def chain_data(self) -> Any:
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
        pts = ch.points(origins, angles, self.ids2, self.local)
        jac, hes = ch.point_jacobians(origins, pts, self.ids2, hessian=hessian)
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
        angles, _, jac, _ = self._geometry(q, hessian=False)
        return self._mass(angles, jac)

    def _dmass(self, angles: FloatArray, jac: FloatArray,
               hes: FloatArray) -> tuple[FloatArray, FloatArray]:
        """dM/dq as its rigid-body and added-mass parts (the rotational part is constant).

        ``[i, j, k] = d M_ij / d q_k``.
        """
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
    def _christoffel(dm: FloatArray, qd: FloatArray) -> FloatArray:
        """``C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k``."""
        a = np.einsum("ijk,k->ij", dm, qd)
        b = np.einsum("ikj,k->ij", dm, qd)
        c = np.einsum("jki,k->ij", dm, qd)
        return 0.5 * (a + b - c)

    def _coriolis(self, angles: FloatArray, jac: FloatArray, hes: FloatArray,
                  qd: FloatArray, qd_r: FloatArray) -> FloatArray:
        """``C_RB(q, qd) qd + C_A(q, qd_r) qd_r`` (Fossen's relative-velocity form)."""
        rigid, added = self._dmass(angles, jac, hes)
        return self._christoffel(rigid, qd) @ qd + self._christoffel(added, qd_r) @ qd_r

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

    def inverse(self, q: FloatArray, qd: FloatArray, qdd: FloatArray, w_in: float,
                w_drag: float, w_res: float, relative: bool) -> FloatArray:
        """``w_in (M qdd + C qd) + w_drag D + w_res Q`` from one kinematics evaluation."""
        t = self.t
        at_rest = not (np.any(qd) or np.any(qdd))
        inertial = w_in != 0.0 and not (at_rest and not (relative and np.any(t.current)))
        angles, _, jac, hes = self._geometry(q, hessian=inertial and not at_rest)
        out = np.zeros(self.chain.n_q)
        if w_in != 0.0 and inertial:
            if at_rest:  # of C_A(q, qd_r) qd_r only the current's Munk moment remains
                out = w_in * self._munk_at_rest(angles)
            else:
                qd_r = np.array(qd, dtype=float)
                if relative:
                    qd_r[:2] -= t.current
                cqd = self._coriolis(angles, jac, hes, qd, qd_r)
                out = w_in * (self._mass(angles, jac) @ qdd + cqd)
        if w_drag != 0.0:
            out = out + w_drag * self._drag(angles, jac[t.n :], qd)
        if w_res != 0.0:
            out = out + w_res * self._restoring(jac)
        return out

    def heights(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """World z of the COMs and of the COBs [m]."""
        _, pts, _, _ = self._geometry(q, hessian=False)
        n = self.t.n
        return pts[:n, 1], pts[n:, 1]


class _SpatialTerms:
    """The spatial chain's primitives: CRBA and recursive Newton-Euler (compiled)."""

    def __init__(self, t: _BodyTable, chain: SpatialChain) -> None:
        self.t, self.chain = t, chain
        n = t.n
        rigid = np.empty((n, 6, 6))
        added = np.empty((n, 6, 6))
        for b in range(n):
            rigid[b] = inertia_at_origin(t.com[b], (t.mass[b],) * 3 + tuple(t.inertia[b]))
            added[b] = inertia_at_origin(t.cob[b], t.added[b])
        parent_pos = np.zeros((n, 3))
        pre_rot = np.tile(np.eye(3), (n, 1, 1))
        if n > 1:
            parent_pos[1] = chain.mount
            pre_rot[1] = chain.mount_rot
        for b in range(2, n):
            parent_pos[b, 0] = chain.lengths[b - 1]
        axes = np.zeros((n, 3))
        if n > 1:
            axes[1:] = np.array(chain.axes)
        self._data: dict[str, FloatArray] = {
            "parent_pos": parent_pos,
            "pre_rot": pre_rot,
            "axes": axes,
            "joint": np.array([-1, *chain.link_joint], dtype=np.int64),
            "offsets": np.array([0.0, *chain.offsets]),
            "rigid": rigid,
            "added": added,
            "drag": t.damping,
            "com": t.com,
            "cob": t.cob,
            "weight": t.weight,
            "buoyancy": t.buoyancy,
            "current": t.current,
        }
        self._tip = float(chain.lengths[-1])
        self._kernels: Any = None
        self._chain_data: Any = None

    def _k(self) -> Any:
        if self._kernels is None:
            from hctctrl.model import _compiled_rnea  # lazy: numba only when needed

            self._chain_data = _compiled_rnea.SpatialChainData(
                **{k: np.ascontiguousarray(v) for k, v in self._data.items()},
                tip_length=self._tip,
            )
            self._kernels = _compiled_rnea
        return self._kernels

    @property
    def chain_data(self) -> Any:
        self._k()
        return self._chain_data

    def mass_matrix(self, q: FloatArray) -> FloatArray:
        nq = self.chain.n_q
        mm = np.empty((nq, nq))
        self._k().crba(self.chain_data, q, mm)
        return mm

    def inverse(self, q: FloatArray, qd: FloatArray, qdd: FloatArray, w_in: float,
                w_drag: float, w_res: float, relative: bool) -> FloatArray:
        """``w_in (M qdd + C qd) + w_drag D + w_res Q``, one Newton-Euler pass."""
        out = np.empty(self.chain.n_q)
        self._k().rnea(self.chain_data, q, qd, qdd, w_in, w_drag, w_res, relative, out)
        return out

    def heights(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """World z of the COMs and of the COBs [m]."""
        ch = self.chain
        origins, rots, _ = ch.frames(q)
        ids = np.arange(self.t.n)
        return (ch.points(origins, rots, ids, self.t.com)[:, 2],
                ch.points(origins, rots, ids, self.t.cob)[:, 2])


class Dynamics:
    """M, C, D, Q, the bias and the potential energy of an HCT-UVMS, planar or spatial.

    The chain's type decides the dimension (module notes): ``n_e = 2`` for a
    :class:`~hctctrl.model.kinematics.PlanarChain`, 3 for a
    :class:`~hctctrl.model.kinematics.SpatialChain`. ``PlanarDynamics`` and
    ``SpatialDynamics``, the former names of the two cases, are this class.

    Parameters
    ----------
    desc : SystemDescription
        The system description.
    chain : PlanarChain or SpatialChain
        The kinematic chain of the system.
    """

    def __init__(self, desc: SystemDescription, chain: PlanarChain | SpatialChain) -> None:
        self.chain = chain
        self.n_q: int = chain.n_q
        self.planar = isinstance(chain, PlanarChain)
        self.n_e: int = chain.n_p
        """End-effector dimension: 2 (x, z) planar, 3 (x, y, z) spatial."""
        self.t = _BodyTable(desc, planar=self.planar)
        self._terms: _PlanarTerms | _SpatialTerms
        if isinstance(chain, PlanarChain):
            self._terms = _PlanarTerms(self.t, chain)
        else:
            self._terms = _SpatialTerms(self.t, chain)
        self._zero = np.zeros(self.n_q)

    @property
    def chain_data(self) -> Any:
        """The chain's constants the compiled kernels read, a named tuple of arrays.

        :class:`hctctrl.model._compiled_planar.PlanarChainData` (the ``2n + 1``
        model points, COMs, COBs and tip, as complex numbers ``x + i z`` in
        their body frame) or :class:`hctctrl.model._compiled_rnea.SpatialChainData`.
        Built once (it imports numba).
        """
        return self._terms.chain_data

    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """M(q) (n_q, n_q) [kg, kg m, kg m^2]: rigid body plus added mass.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        return self._terms.mass_matrix(q)

    def coriolis_term(self, q: FloatArray, qd: FloatArray, relative: bool = True) -> FloatArray:
        """``C qd`` (n_q,) [N, N m].

        ``relative=True``: ``C_RB(q, qd) qd + C_A(q, qd_r) qd_r``, the added mass
        on the velocity relative to the water, the term of :meth:`terms`
        (module notes); False: ``C(q, qd) qd`` of the Christoffel matrix, the
        added mass on the absolute velocity.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        relative : bool, optional
            Use the velocity relative to the current (else the absolute one).
        """
        return self._terms.inverse(q, qd, self._zero, 1.0, 0.0, 0.0, relative)

    def coriolis(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        """C(q, qd) (n_q, n_q): Christoffel matrix of the full M(q) at the absolute ``qd``.

        By polarization of the quadratic form ``c(v) = C(q, v) v``: column j is
        ``(c(qd + e_j) - c(qd - e_j)) / 4``. Equals the Coriolis term of
        :meth:`terms` (``C qd``) when there is no current; in a current the
        added mass acts on ``qd_r`` (module notes).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        nq = self.n_q
        cm = np.empty((nq, nq))
        e = np.zeros(nq)
        for j in range(nq):
            e[j] = 1.0
            cm[:, j] = 0.25 * (self.coriolis_term(q, qd + e, False)
                               - self.coriolis_term(q, qd - e, False))
            e[j] = 0.0
        return cm

    def relative_rates(self, qd: FloatArray) -> FloatArray:
        """``qd_r = qd - (zeta, 0, ...)``: generalized velocity relative to the water.

        Parameters
        ----------
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        qd_r = np.array(qd, dtype=float)
        qd_r[: self.t.current.size] -= self.t.current
        return qd_r

    def damping(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        """D(q, qd, zeta) (n_q,) [N, N m]: quadratic drag relative to the current.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        return self._terms.inverse(q, qd, self._zero, 0.0, 1.0, 0.0, True)

    def restoring(self, q: FloatArray) -> FloatArray:
        """Q(q) (n_q,) [N, N m]: gravity and buoyancy, left side of eq. (2).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        return self._terms.inverse(q, self._zero, self._zero, 0.0, 0.0, 1.0, True)

    def potential_energy(self, q: FloatArray) -> float:
        """Gravity-plus-buoyancy potential V(q) with Q = dV/dq [J] (z down).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        z_com, z_cob = self._terms.heights(q)
        return float(self.t.buoyancy @ z_cob - self.t.weight @ z_com)

    def static_bias(self, q: FloatArray) -> FloatArray:
        """Bias h at rest (qd = qdd = 0): Q, current drag, the current's Munk moment [N, N m].

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        return self._terms.inverse(q, self._zero, self._zero, 1.0, 1.0, 1.0, True)

    def terms(
        self, q: FloatArray, qd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(M, C qd, D, Q)`` (for simulators), ``C qd`` with the added mass on ``qd_r``.

        ``C qd`` is ``C_RB(q, qd) qd + C_A(q, qd_r) qd_r`` (module notes).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        return (self.mass_matrix(q), self.coriolis_term(q, qd), self.damping(q, qd),
                self.restoring(q))

    def bias(self, q: FloatArray, qd: FloatArray, qdd: FloatArray) -> FloatArray:
        """H = M qdd + C qd + D + Q (eq. 10) [N, N m], one inverse-dynamics pass.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        qdd : FloatArray
            Generalized acceleration (n_q,) [m/s^2, rad/s^2].
        """
        return self._terms.inverse(q, qd, qdd, 1.0, 1.0, 1.0, True)


#: The former name of :class:`Dynamics` for a planar chain (the same class).
PlanarDynamics = Dynamics

#: The former name of :class:`Dynamics` for a spatial chain (the same class).
SpatialDynamics = Dynamics


__all__ = ["Dynamics", "PlanarDynamics", "SpatialDynamics", "default_added_mass",
           "inertia_at_origin", "rotational_inertia"]
