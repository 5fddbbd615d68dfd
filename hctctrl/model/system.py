"""The :class:`HCTSystem` facade: the paper's matrices at any configuration."""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import FloatArray, a_type, as_vector, short_repr
from hctctrl.exceptions import ModelError
from hctctrl.model.actuation import ActuationModel
from hctctrl.model.description import SystemDescription
from hctctrl.model.dynamics import Dynamics
from hctctrl.model.evaluator import TermsEvaluator
from hctctrl.model.kinematics import PlanarChain, SpatialChain
from hctctrl.model.toml_io import read_description, write_description

#: How far inside a joint's position limits a posture search stays [rad] (about 3 degrees).
POSTURE_LIMIT_MARGIN = 0.05


def _readonly(a: FloatArray) -> FloatArray:
    a.setflags(write=False)
    return a


class Bounds(NamedTuple):
    """A ``(lower, upper)`` pair of read-only arrays: one kind of limit of a system.

    :attr:`HCTSystem.actuator_bounds` and :attr:`HCTSystem.joint_limits` are
    attributes, like :attr:`HCTSystem.actuator_names`: ``lower, upper =
    system.actuator_bounds`` or ``system.actuator_bounds.upper``. Calling one,
    ``system.actuator_bounds()`` (the earlier method form, kept as an alias),
    returns the same pair.

    Attributes
    ----------
    lower : numpy.ndarray
        Lower limits, one per actuator or joint [N, N m, rad].
    upper : numpy.ndarray
        Upper limits [N, N m, rad].
    """

    lower: FloatArray
    upper: FloatArray

    def __call__(self) -> Bounds:
        """The same pair: ``system.actuator_bounds()`` is ``system.actuator_bounds``."""
        return self


class HCTSystem:
    """A hybrid cable-thruster actuated UVMS built from a :class:`SystemDescription`.

    Generalized coordinates ``q = (q_v, q_m)``: planar ``q_v = (x, z, theta)``
    [m, m, rad] (theta is the pitch), spatial ``q_v = (x, y, z, roll, pitch, yaw)``;
    ``q_m`` the joint angles [rad]; their names are :attr:`coordinate_names`.
    Actuator order in ``f_a``: thrusters [N], cables [N], joints [N m] (eq. 7).
    End-effector forces ``f_e`` are world-frame forces [N] (n_e = 2 planar, 3 spatial).

    Parameters
    ----------
    description : SystemDescription
        The validated description.
    """

    def __init__(self, description: SystemDescription) -> None:
        if not isinstance(description, SystemDescription):
            raise ModelError(
                f"description = {short_repr(description)} is {a_type(description)}, "
                "not a SystemDescription; build one (hctctrl.model.description) or load a file "
                "with hctctrl.load_system(path)"
            )
        self.description = description
        self.planar = description.dimension == "planar"
        self.chain: PlanarChain | SpatialChain
        if self.planar:
            self.chain = PlanarChain(description)
        else:
            self.chain = SpatialChain(description)
        self._act = ActuationModel(description)
        self.n_t, self.n_c, self.n_m = self._act.n_t, self._act.n_c, self._act.n_m
        self.n_q = self.chain.n_q
        self.n_a = self._act.n_a
        self.n_e = self.chain.n_p
        self.n_v = self.chain.n_v
        self._dynamics = Dynamics(description, self.chain)
        d = description
        lower = [t.f_min for t in d.thrusters] + [c.f_min for c in d.cables]
        upper = [t.f_max for t in d.thrusters] + [c.f_max for c in d.cables]
        lower += [j.torque_min for j in d.joints]
        upper += [j.torque_max for j in d.joints]
        self._lower = _readonly(np.array(lower, dtype=float))
        self._upper = _readonly(np.array(upper, dtype=float))
        self.actuator_names: tuple[str, ...] = tuple(
            [t.name for t in d.thrusters]
            + [c.name for c in d.cables]
            + [j.name for j in d.joints]
        )
        vehicle = ("x", "z", "pitch") if self.planar else ("x", "y", "z", "roll", "pitch", "yaw")
        #: Names of the generalized coordinates (n_q,): the vehicle's, then the joints'.
        self.coordinate_names: tuple[str, ...] = vehicle + tuple(j.name for j in d.joints)
        #: Units of the generalized forces per coordinate (n_q,): ``"N"`` or ``"N m"``.
        self.coordinate_units: tuple[str, ...] = tuple(
            "N" if i < (2 if self.planar else 3) else "N m" for i in range(self.n_q))
        self.actuator_kinds: tuple[str, ...] = tuple(
            ["thruster"] * self.n_t + ["cable"] * self.n_c + ["joint"] * self.n_m
        )
        self.thrusters = slice(0, self.n_t)
        self.cables = slice(self.n_t, self.n_t + self.n_c)
        self.joints = slice(self.n_t + self.n_c, self.n_a)
        lo_q, hi_q = d.joint_limits()
        self._joint_lower = _readonly(np.array(lo_q, dtype=float))
        self._joint_upper = _readonly(np.array(hi_q, dtype=float))
        #: ``(lower, upper)`` (n_a,) each: thrust [N], tension [N], torque [N m];
        #: read-only (:class:`Bounds`; ``actuator_bounds()`` returns the same pair).
        self.actuator_bounds: Bounds = Bounds(self._lower, self._upper)
        #: ``(lower, upper)`` (n_m,) each: joint position limits [rad], ``-inf``/``inf``
        #: if none; read-only (:class:`Bounds`; ``joint_limits()`` returns the same pair).
        self.joint_limits: Bounds = Bounds(self._joint_lower, self._joint_upper)
        self._joint_speed = _readonly(np.array([j.max_velocity for j in d.joints], dtype=float))
        q0 = d.default_configuration
        self._q0 = _readonly(np.array(q0 if q0 is not None else np.zeros(self.n_q), dtype=float))
        if self.n_c:
            self._act.cable_directions(self._q0)  # refuses a zero-length cable at q0

    # ----------------------------------------------------------------- basics
    @property
    def name(self) -> str:
        """System name."""
        return self.description.name

    def __repr__(self) -> str:
        return (
            f"HCTSystem({self.name!r}, {self.description.dimension}, n_q={self.n_q}, "
            f"n_a={self.n_a} (thrusters={self.n_t}, cables={self.n_c}, joints={self.n_m}), "
            f"n_e={self.n_e})"
        )

    def check_q(self, q: ArrayLike, name: str = "q") -> FloatArray:
        """Validate a configuration: finite, length n_q; returns a float64 array.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        name : str, optional
            How messages name the argument.
        """
        return as_vector(name, q, self.n_q, ModelError)

    def default_configuration(self) -> FloatArray:
        """The documented default configuration (n_q,) [m, rad]; read-only."""
        return self._q0

    @property
    def has_arm(self) -> bool:
        """True when the system carries an arm; without one the end-effector is the vehicle origin.

        Without an arm, ``f_e`` is a world-frame force at the vehicle frame
        origin and J_e the translational rows of the vehicle's motion
        (:class:`~hctctrl.model.description.SystemDescription`).
        """
        return self.description.arm is not None

    def joint_speed_limits(self) -> FloatArray:
        """Largest joint speeds (n_m,) [rad/s], ``inf`` where a joint has none; read-only."""
        return self._joint_speed

    def posture_range(self, span: float) -> tuple[FloatArray, FloatArray]:
        """Where a posture search may put each joint: ``[-span, span]`` within its limits [rad].

        Each finite limit is moved :data:`POSTURE_LIMIT_MARGIN` inwards, so a
        chosen posture does not rest on a joint stop; a joint whose limits do
        not meet the span gets its (shrunk) limits, and one whose range is
        narrower than two margins its mid-range. A joint without limits gets
        the plain span.

        Parameters
        ----------
        span : float
            Half-width of the search around zero [rad] (the search's joint limit).

        Returns
        -------
        (numpy.ndarray, numpy.ndarray)
            Lowest and highest angle (n_m,) each [rad].
        """
        lo_lim = np.where(np.isfinite(self._joint_lower),
                          self._joint_lower + POSTURE_LIMIT_MARGIN, -np.inf)
        hi_lim = np.where(np.isfinite(self._joint_upper),
                          self._joint_upper - POSTURE_LIMIT_MARGIN, np.inf)
        narrow = lo_lim > hi_lim
        with np.errstate(invalid="ignore"):  # -inf + inf where a joint has no limits (unused)
            mid = 0.5 * (self._joint_lower + self._joint_upper)
        lo_lim = np.where(narrow, mid, lo_lim)
        hi_lim = np.where(narrow, mid, hi_lim)
        lo, hi = np.maximum(-span, lo_lim), np.minimum(span, hi_lim)
        apart = lo > hi  # the limits do not meet the span
        return np.where(apart, lo_lim, lo), np.where(apart, hi_lim, hi)

    def outside_joint_limits(self, q: ArrayLike) -> tuple[str, ...]:
        """Names of the joints whose angle in ``q`` (n_q,) lies outside their limits.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        qm = self.check_q(q)[self.n_v:]
        bad = (qm < self._joint_lower) | (qm > self._joint_upper)
        return tuple(n for n, b in zip(self.actuator_names[self.joints], bad) if b)

    def without_cables(self) -> HCTSystem:
        """The cable-free version of this system (eq. 9)."""
        return HCTSystem(self.description.without_cables())

    def to_toml(self, path: str | Path) -> Path:
        """Write the description to a TOML file that :func:`load_system` reads back.

        Parameters
        ----------
        path : str | Path
            File to write (``.toml``).
        """
        return write_description(self.description, path)

    # ------------------------------------------------------------- actuation
    @property
    def actuation(self) -> ActuationModel:
        """The actuation model: J_a^T(q) for control loops, J_t^T, cable anchors and attachments.

        The public interface for code that evaluates J_a^T every tick (the
        allocator, a plant): ``fill_constant(out)`` once, then ``fill(q, out)``
        per tick, with no validation and no allocation; see
        :class:`~hctctrl.model.actuation.ActuationModel`.
        """
        return self._act

    def thruster_matrix(self) -> FloatArray:
        """J_t^T (n_w, n_t), eq. (5): thruster wrenches in the vehicle frame; read-only."""
        return self._act.thruster_wrench

    def cable_matrix(self, q: ArrayLike) -> FloatArray:
        """J_c^T(q) (n_w, n_c), eq. (6): cable wrenches in the vehicle frame per newton.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        return self._act.cable_matrix(self.check_q(q))

    def cable_directions(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Unit vectors B_j -> A_j in the vehicle frame (dim, n_c) and cable lengths [m].

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        return self._act.cable_directions(self.check_q(q))

    def actuation_matrix(self, q: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """J_a^T(q) (n_q, n_a), eqs. (8)/(9): maps f_a (thrusters, cables, joints) to f_q.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        out : numpy.ndarray, optional
            Preallocated (n_q, n_a) array to fill (for control loops).
        """
        return self._act.actuation_matrix(self.check_q(q), out)

    def actuation_matrix_into(self, q: FloatArray, out: FloatArray) -> None:
        """Refresh the configuration-dependent entries of J_a^T(q) in ``out``, in place.

        The control-loop path: one compiled call, no validation, no allocation
        (``self.actuation.fill(q, out)``, see :attr:`actuation`). ``out`` must be
        a float64 (n_q, n_a) array that :meth:`actuation_matrix` has filled once
        (``actuation_matrix(q0, out)``): the entries that do not depend on ``q``
        are not rewritten.

        Parameters
        ----------
        q : numpy.ndarray
            Finite configuration (n_q,) [m, rad], float64.
        out : numpy.ndarray
            The (n_q, n_a) array to update.
        """
        self._act.fill(q, out)

    def vehicle_jacobian(self, q: ArrayLike) -> FloatArray:
        """J_v(q) (n_v, n_v), eq. (4): generalized vehicle velocity to body velocity.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        return self.chain.vehicle_jacobian(self.check_q(q))

    # ------------------------------------------------------------ kinematics
    def end_effector_position(self, q: ArrayLike) -> FloatArray:
        """World position of the end-effector (n_e,) [m].

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        return self.chain.end_effector(self.check_q(q))[0]

    def end_effector_jacobian(self, q: ArrayLike) -> FloatArray:
        """J_e(q) (n_e, n_q), eq. (3): maps qd to the end-effector velocity [m/s].

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        return self.chain.end_effector(self.check_q(q))[1]

    def end_effector(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Position (n_e,) [m] and J_e (n_e, n_q) in one evaluation.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        return self.chain.end_effector(self.check_q(q))

    def body_frames(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Frame origins (n_bodies, dim) [m] and link end points (n_bodies, dim) [m].

        Body 0 is the vehicle (its "end" is its origin); the others are the arm
        links, mount first. Useful for drawing the system.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        qq = self.check_q(q)
        if isinstance(self.chain, PlanarChain):
            origins, angles = self.chain.frames(qq)
            ends = origins + self.chain.lengths[:, None] * np.stack(
                [np.cos(angles), -np.sin(angles)], axis=1
            )
        else:
            origins, rots, _ = self.chain.frames(qq)
            ends = origins + rots[:, :, 0] * self.chain.lengths[:, None]
        return origins, ends

    # -------------------------------------------------------------- dynamics
    @property
    def dynamics(self) -> Dynamics:
        """The dynamics model, :class:`hctctrl.model.dynamics.Dynamics` of this chain.

        One class for planar and spatial chains, ``n_e`` (2 or 3) as data; the
        fast evaluator of :meth:`dynamics_evaluator` reads its ``chain_data``.
        """
        return self._dynamics

    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """M(q) (n_q, n_q): rigid-body inertia plus added mass [kg, kg m, kg m^2].

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        return self.dynamics.mass_matrix(self.check_q(q))

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """C(q, qd) (n_q, n_q), Christoffel symbols of M at the absolute qd.

        ``dM/dt - 2 C`` is skew-symmetric. Without current ``C(q, qd) qd`` is the
        Coriolis term of :meth:`dynamics_terms`; in a current that term applies
        the added mass to the velocity relative to the water
        (:mod:`hctctrl.model.dynamics`).

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        qd : array_like
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        return self.dynamics.coriolis(self.check_q(q), as_vector("qd", qd, self.n_q))

    def damping(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """D(q, qd, zeta) (n_q,) [N, N m]: quadratic drag relative to the current.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        qd : array_like
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        return self.dynamics.damping(self.check_q(q), as_vector("qd", qd, self.n_q))

    def restoring(self, q: ArrayLike) -> FloatArray:
        """Q(q) (n_q,) [N, N m]: gravity and buoyancy on the left side of eq. (2).

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        return self.dynamics.restoring(self.check_q(q))

    def dynamics_evaluator(self) -> TermsEvaluator:
        """A fast evaluator of ``(M, C qd + D + Q, x_e, J_e, Jdot_e qd)`` (no validation).

        For simulators and controllers that call the model every tick; same
        model as :meth:`dynamics_terms`, planar or spatial
        (:class:`~hctctrl.model.evaluator.TermsEvaluator`, ``n_e`` 2 or 3).
        """
        return TermsEvaluator(self.dynamics)

    def potential_energy(self, q: ArrayLike) -> float:
        """Gravity-buoyancy potential [J] with Q = dV/dq.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        return self.dynamics.potential_energy(self.check_q(q))

    def dynamics_terms(
        self, q: ArrayLike, qd: ArrayLike
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(M, C qd, D, Q)`` in one call (for simulators).

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        qd : array_like
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        return self.dynamics.terms(self.check_q(q), as_vector("qd", qd, self.n_q))

    def bias(self, q: ArrayLike, qd: ArrayLike | None = None,
             qdd: ArrayLike | None = None) -> FloatArray:
        """h(q, qd, qdd, zeta) = M qdd + C qd + D + Q (eq. 10) [N, N m].

        ``qd`` and ``qdd`` default to zero: static equilibrium, where h reduces to
        gravity, buoyancy, sea-current drag and the current's Munk moment on the
        added mass.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        qd : array_like, optional
            Generalized velocity (n_q,) [m/s, rad/s].
        qdd : array_like, optional
            Generalized acceleration (n_q,) [m/s^2, rad/s^2]; None: zero.
        """
        qq = self.check_q(q)
        if qd is None and qdd is None:
            return self.dynamics.static_bias(qq)
        vd = np.zeros(self.n_q) if qd is None else as_vector("qd", qd, self.n_q)
        va = np.zeros(self.n_q) if qdd is None else as_vector("qdd", qdd, self.n_q)
        return self.dynamics.bias(qq, vd, va)


def load_system(path: str | Path, *, label: str | None = None) -> HCTSystem:
    """Load an :class:`HCTSystem` from a TOML description file.

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.toml`` file (layout in :mod:`hctctrl.model.toml_io`).
    label : str, optional
        How messages about the file itself name it (default ``path = '<path>'``;
        see :func:`hctctrl.model.toml_io.read_description`).
    """
    return HCTSystem(read_description(path, label=label))
