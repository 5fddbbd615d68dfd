"""Dynamics of a spatial HCT-UVMS, eq. (2) in full: M qdd + C qd + D + Q = f_q - J_e^T f_e.

``q = (x, y, z, roll, pitch, yaw, q_1..q_nm)`` as in
:class:`hctctrl.model.kinematics.SpatialChain`; ``qd`` is its time derivative
(world-frame position rates and Euler-angle rates), so the vehicle's body
velocity is ``nu_0 = J_v(q) qd_v`` (eq. 4). The model, per body (vehicle and
every link), in its body frame at its origin, spatial vectors ordered
``(linear, angular)``:

* **Rigid-body inertia** ``I_RB`` from the mass at the COM and a diagonal
  rotational inertia about it (``Body.inertia``; by default a box of length L
  and square section W: ``I_xx = m W^2 / 6``, ``I_yy = I_zz = m (L^2 + W^2) /
  12``, the planar default for pitch).
* **Added mass** ``M_A``: the diagonal of ``Body.added_mass`` (or the
  equivalent-ellipsoid default of :func:`hctctrl.model.dynamics.default_added_mass`)
  at the COB in body axes, moved to the origin (``X^T diag X``).
* **Fossen's equations** for a body in a uniform, irrotational current
  ``v_c`` (world frame), with ``nu_r = nu - (R^T v_c, 0)``:
  ``M_RB nudot + C_RB(nu) nu + M_A nudot_r + C_A(nu_r) nu_r + D(nu_r) + g = tau``,
  where ``C(nu) nu = nu x* (I nu)`` (Kirchhoff; for the added mass the Munk
  moment) and ``nudot_r = nudot + (w x R^T v_c, 0)``.
* **Drag** ``D(nu_r)``: the quadratic diagonal of ``Body.damping`` (<= 0) on the
  COB velocity relative to the water in body axes (applied at the COB) and on
  the angular velocity.
* **Restoring** ``g``: gravity ``m g`` down (+z) at the COM, buoyancy
  ``rho V g`` up at the COB.

How the pieces map onto eq. (2), as for the planar model
(:mod:`hctctrl.model.dynamics`): ``M(q)`` belongs to the kinetic energy
``T = 1/2 sum nu^T (I_RB + M_A) nu``; :meth:`SpatialDynamics.coriolis` is its
Christoffel matrix at the absolute ``qd`` (``dM/dt - 2 C`` skew-symmetric;
without drag, current and restoring forces energy is conserved). The ``C qd``
of :meth:`SpatialDynamics.terms` and of the bias applies the added mass to the
relative velocity (``C_RB(nu) nu + M_A (nudot_r - nudot) + C_A(nu_r) nu_r``), so
with no current it is ``C(q, qd) qd`` and at rest in a current it is the
current's Munk moment. ``D(q, qd, zeta)`` is the drag alone, ``Q(q) = dV/dq``
with ``V`` the gravity-buoyancy potential. (In generalized coordinates this is
the planar model's ``C_A(q, qd_r) qd_r`` with ``qd_r = qd - (zeta, 0, ...)``:
the vehicle's body Jacobian does not depend on its position.)

Algorithms (compiled, :mod:`hctctrl.model._compiled_rnea`): M by the
composite-rigid-body algorithm, ``M qdd + C qd + D + Q`` by recursive
Newton-Euler (the vehicle is a 6-DOF root "joint" with motion subspace
``blockdiag(R^T, T)``); ``C(q, qd)`` as a matrix from the quadratic form
``c(v) = C(q, v) v`` by polarization, column ``j`` =
``(c(qd + e_j) - c(qd - e_j)) / 4``, exact because ``c`` is quadratic in v.
The tests check all of it against a Lagrangian built from the kinetic energy
by finite differences and against Pinocchio (rigid bodies).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import FloatArray
from hctctrl.model.description import Body, SystemDescription
from hctctrl.model.dynamics import default_added_mass
from hctctrl.model.kinematics import SpatialChain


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


class SpatialDynamics:
    """M, C, D, Q, the bias and the potential energy of a spatial HCT-UVMS.

    Parameters
    ----------
    desc : SystemDescription
        A spatial description.
    chain : SpatialChain
        Its kinematics (for the potential energy and the chain layout).
    """

    n_e = 3
    """End-effector dimension (x, y, z)."""

    def __init__(self, desc: SystemDescription, chain: SpatialChain) -> None:
        self.chain = chain
        bodies: list[Body] = [desc.vehicle, *desc.links]
        env = desc.environment
        n = len(bodies)
        self.n, self.n_q = n, chain.n_q
        rigid = np.empty((n, 6, 6))
        added = np.empty((n, 6, 6))
        for b, body in enumerate(bodies):
            rigid[b] = inertia_at_origin(body.com, (body.mass,) * 3 + rotational_inertia(body))
            added[b] = inertia_at_origin(
                body.cob, default_added_mass(body, env.water_density, planar=False)
            )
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
        self.com = np.array([b.com for b in bodies], dtype=float)
        self.cob = np.array([b.cob for b in bodies], dtype=float)
        self.weight = np.array([b.mass for b in bodies]) * env.gravity
        self.buoyancy = np.array([b.volume for b in bodies]) * env.water_density * env.gravity
        self._data: dict[str, FloatArray] = {
            "parent_pos": parent_pos,
            "pre_rot": pre_rot,
            "axes": axes,
            "joint": np.array([-1, *chain.link_joint], dtype=np.int64),
            "offsets": np.array([0.0, *chain.offsets]),
            "rigid": rigid,
            "added": added,
            "drag": np.array([b.damping for b in bodies], dtype=float),
            "com": self.com,
            "cob": self.cob,
            "weight": self.weight,
            "buoyancy": self.buoyancy,
            "current": np.array(env.current, dtype=float),
        }
        self._tip = float(chain.lengths[-1])
        self._kernels: Any = None
        self._chain_data: Any = None
        self._zero = np.zeros(self.n_q)

    # ----------------------------------------------------------- compiled part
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
        """The :class:`hctctrl.model._compiled_rnea.SpatialChainData` the kernels read."""
        self._k()
        return self._chain_data

    def _rnea(self, q: FloatArray, qd: FloatArray, qdd: FloatArray, w_in: float,
              w_drag: float, w_res: float, relative: bool = True) -> FloatArray:
        out = np.empty(self.n_q)
        self._k().rnea(self.chain_data, q, qd, qdd, w_in, w_drag, w_res, relative, out)
        return out

    # ------------------------------------------------------------------ terms
    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """M(q) (n_q, n_q) [kg, kg m, kg m^2]: rigid body plus added mass (CRBA).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        mm = np.empty((self.n_q, self.n_q))
        self._k().crba(self.chain_data, q, mm)
        return mm

    def coriolis_term(self, q: FloatArray, qd: FloatArray, relative: bool = True) -> FloatArray:
        """``C qd`` (n_q,) [N, N m] (one Newton-Euler pass).

        ``relative=True``: ``C_RB(nu) nu + M_A nudot_c-part + C_A(nu_r) nu_r``, the
        term of :meth:`terms` (module notes); False: ``C(q, qd) qd`` of the
        Christoffel matrix, the added mass on the absolute velocity.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        relative : bool, optional
            Use the velocity relative to the current (else the absolute one).
        """
        return self._rnea(q, qd, self._zero, 1.0, 0.0, 0.0, relative)

    def coriolis(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        """C(q, qd) (n_q, n_q): Christoffel matrix of M(q) at the absolute ``qd``.

        By polarization of the quadratic form ``c(v) = C(q, v) v``: column j is
        ``(c(qd + e_j) - c(qd - e_j)) / 4``.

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

    def damping(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        """D(q, qd, zeta) (n_q,) [N, N m]: quadratic drag on the velocity relative to the water.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        return self._rnea(q, qd, self._zero, 0.0, 1.0, 0.0)

    def restoring(self, q: FloatArray) -> FloatArray:
        """Q(q) (n_q,) [N, N m]: gravity at the COMs, buoyancy at the COBs.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        return self._rnea(q, self._zero, self._zero, 0.0, 0.0, 1.0)

    def static_bias(self, q: FloatArray) -> FloatArray:
        """The bias at rest (n_q,) [N, N m]: Q, the current's drag and its Munk moment.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        return self._rnea(q, self._zero, self._zero, 1.0, 1.0, 1.0)

    def bias(self, q: FloatArray, qd: FloatArray, qdd: FloatArray) -> FloatArray:
        """The bias h = M qdd + C qd + D + Q (eq. 10) [N, N m], one Newton-Euler pass.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        qdd : FloatArray
            Generalized acceleration (n_q,) [m/s^2, rad/s^2]; None: zero.
        """
        return self._rnea(q, qd, qdd, 1.0, 1.0, 1.0)

    def terms(
        self, q: FloatArray, qd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(M, C qd, D, Q)``, ``C qd`` with the added mass on the relative velocity.

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        return (self.mass_matrix(q), self.coriolis_term(q, qd), self.damping(q, qd),
                self.restoring(q))

    def potential_energy(self, q: FloatArray) -> float:
        """Gravity-plus-buoyancy potential V(q) with Q = dV/dq [J] (z down).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        """
        ch = self.chain
        origins, rots, _ = ch.frames(q)
        ids = np.arange(self.n)
        z_com = ch.points(origins, rots, ids, self.com)[:, 2]
        z_cob = ch.points(origins, rots, ids, self.cob)[:, 2]
        return float(self.buoyancy @ z_cob - self.weight @ z_com)


__all__ = ["SpatialDynamics", "inertia_at_origin", "rotational_inertia"]
