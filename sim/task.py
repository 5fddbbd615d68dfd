"""The circular force-contact task and the choice of a capable posture, in any task dimension.

Reference: the end-effector goes once around a circle of radius ``radius``,
starting at its initial position (the circle's centre is ``radius`` behind it
along -x, as in :func:`hctctrl.capability.circle_path`), after a hold of
``t_hold`` seconds; the angular speed ramps up smoothly over ``t_ramp``
seconds, so the reference has continuous velocity. The circle lies in the
plane of the frame's ``tangent_axis`` and ``second_axis``
(:class:`hctctrl.sim.frames.TaskFrame`): the x-z plane of the planar task,
the horizontal x-y plane of the spatial one, whose z stays constant. The task
force is ``F_d`` along ``s`` (up) everywhere.

Redundancy (n_q - n_e = 3 planar) is resolved with the force capability
(:mod:`hctctrl.capability`): :func:`capable_posture` searches the vehicle pitch
and the joint angles, within an attitude envelope, for the posture with the
largest alpha_M along s whose range also contains F_d, among the postures
where no link collides and the system can hover; the controller then
holds that posture in the null space of the task while the vehicle translates.
The grid's size is the frame's (:data:`hctctrl.sim.frames.LAYOUTS`): every
joint on 9 values planar, the first three joints on 5 values spatial (roll and
yaw held at the start).
"""

from __future__ import annotations

import itertools
import math
import pickle
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from hctctrl.capability import end_effector_force_set
from hctctrl.exceptions import FlatForceSet
from hctctrl.model.collision import check_collisions
from hctctrl.model.system import HCTSystem
from hctctrl.sim.frames import PLANAR, TaskFrame


@dataclass(frozen=True)
class TaskParams:
    """Circle and timing [m, s]; attitude envelope of the posture search [rad]."""

    radius: float = 1.0
    period: float = 40.0
    t_hold: float = 2.0
    t_ramp: float = 4.0
    pitch_limit: float = 0.35
    joint_limit: float = 2.0


class CircleTask:
    """Reference position, velocity and acceleration on the circle (module notes).

    Parameters
    ----------
    start : np.ndarray
        End-effector position where the circle starts (n_e,) [m].
    params : TaskParams
        Circle, timing and attitude envelope of the task.
    frame : TaskFrame, optional
        The frame of the task: its dimension, the circle's plane, the axis along s.
    """

    def __init__(self, start: np.ndarray, params: TaskParams, frame: TaskFrame = PLANAR
                 ) -> None:
        self.p = params
        self.frame = frame
        self.centre = np.array(start, dtype=float)
        self.centre[frame.tangent_axis] -= params.radius
        self.omega = 2.0 * math.pi / params.period
        self._ne = len(self.centre)
        self._axes = (frame.tangent_axis, frame.second_axis)
        self._t_cached = math.nan
        self._cached = self._reference(0.0)

    def angle(self, t: float) -> tuple[float, float, float]:
        """Circle parameter, its rate and acceleration at time ``t``.

        Parameters
        ----------
        t : float
            Time since the start of the task [s].
        """
        p = self.p
        s = t - p.t_hold
        if s <= 0.0:
            return 0.0, 0.0, 0.0
        if s < p.t_ramp:  # smooth ramp of the rate: w(s) = omega (3 x^2 - 2 x^3), x = s / T
            x = s / p.t_ramp
            rate = self.omega * (3 * x * x - 2 * x**3)
            ang = self.omega * p.t_ramp * (x**3 - 0.5 * x**4)
            acc = self.omega * (6 * x - 6 * x * x) / p.t_ramp
            return ang, rate, acc
        ang0 = self.omega * p.t_ramp * 0.5
        return ang0 + self.omega * (s - p.t_ramp), self.omega, 0.0

    def reference(self, t: float) -> np.ndarray:
        """(3, n_e) rows ``x_ref, xd_ref, xdd_ref`` at time ``t`` [m, m/s, m/s^2].

        The last one is cached (the pad and the controller ask for the same
        time): do not modify it.

        Parameters
        ----------
        t : float
            Time since the start of the task [s].
        """
        if t == self._t_cached:
            return self._cached
        self._t_cached = t
        self._cached = self._reference(t)
        return self._cached

    def _reference(self, t: float) -> np.ndarray:
        a, w, al = self.angle(t)
        r = self.p.radius
        c, s = math.cos(a), math.sin(a)
        ne, (i, j) = self._ne, self._axes
        # Python floats (the centre's float64 values, the same arithmetic), one flat list:
        # the circle's two axes move, the others stay at the centre with no rate
        ref = [0.0] * (3 * ne)
        for k in range(ne):
            ref[k] = float(self.centre[k])
        ref[i] += r * c
        ref[j] += r * s
        ref[ne + i], ref[ne + j] = -r * w * s, r * w * c
        ref[2 * ne + i] = -r * al * s - r * w * w * c
        ref[2 * ne + j] = r * al * c - r * w * w * s
        return np.array(ref).reshape(3, ne)

    def z_ref(self, t: float) -> tuple[float, float]:
        """Reference along the axis of s (z) and its rate (drive the contact surface).

        Parameters
        ----------
        t : float
            Time since the start of the task [s].
        """
        ref = self.reference(t)
        axis = self.frame.normal_axis
        return float(ref[0, axis]), float(ref[1, axis])


@dataclass(frozen=True)
class PostureSearch:
    """Result of :func:`search_posture`.

    Attributes
    ----------
    q : numpy.ndarray
        The chosen configuration [m, rad].
    alpha_max, alpha_min : float
        Force range along s at ``q`` [N] (static, with the current).
    contains_force : bool
        ``alpha_min <= force <= alpha_max``.
    hovers : bool
        The static bias alone (f_e = 0) is feasible at ``q``.
    collision_free : bool
        No link inside the vehicle box or in another link.
    rejected_collision, rejected_hover : int
        Grid points discarded because a link collides / because the system
        could not hover there.
    candidates : int
        Grid points examined.
    rejected_flat : int
        Grid points where F_q is flat (an actuator set without an interior, e.g.
        a joint motor lost): no force range there, the point is skipped.
    """

    q: np.ndarray
    alpha_max: float
    alpha_min: float
    contains_force: bool
    hovers: bool
    collision_free: bool
    rejected_collision: int
    rejected_hover: int
    candidates: int
    rejected_flat: int = 0

    @property
    def status(self) -> str:
        """``capable`` (hovers, holds the force), ``hover_only`` or ``none`` (no valid posture)."""
        if self.collision_free and self.hovers:
            return "capable" if self.contains_force else "hover_only"
        return "none"


def joint_grid(system: HCTSystem, joint_limit: float, steps: int,
               joints: Sequence[int] | None = None) -> list[np.ndarray]:
    """Grid values of each searched joint [rad]: ``steps`` points within its limits.

    Each joint spans ``[-joint_limit, joint_limit]`` cut to its position
    limits, a margin inside them (:meth:`hctctrl.HCTSystem.posture_range`); a
    joint without limits keeps the plain span, so the grid of such a system
    is as before.

    Parameters
    ----------
    system : HCTSystem
        Gives the limits.
    joint_limit : float
        Half-width of the span [rad] (``TaskParams.joint_limit``).
    steps : int
        Grid points per joint.
    joints : sequence of int, optional
        Indices of the searched joints (default all).
    """
    lo, hi = system.posture_range(joint_limit)
    searched = range(system.n_m) if joints is None else [int(j) for j in joints]
    return [np.linspace(float(lo[j]), float(hi[j]), steps) for j in searched]


def clip_to_joint_limits(system: HCTSystem, q: np.ndarray, frame: TaskFrame = PLANAR
                         ) -> np.ndarray:
    """A copy of ``q`` (n_q,) with its joint angles clipped into their position limits [rad].

    Parameters
    ----------
    system : HCTSystem
        Gives the limits.
    q : np.ndarray
        Configuration (n_q,) [m, rad].
    frame : TaskFrame
        Where the joints are in ``q``.
    """
    lower, upper = system.joint_limits()
    out = np.array(q, dtype=float)
    if system.n_m:
        out[frame.joints] = np.clip(out[frame.joints], lower, upper)
    return out


def collision_free(system: HCTSystem, q: np.ndarray) -> bool:
    """No link enters the vehicle box and no two non-neighbour links overlap.

    :func:`hctctrl.model.collision.check_collisions` (links as capsules in 3-D,
    segments in the plane; exact segment distances): the default check of
    :func:`search_posture`.

    Parameters
    ----------
    system : HCTSystem
        The system.
    q : np.ndarray
        Configuration (n_q,) [m, rad].
    """
    return check_collisions(system, q).free


_default_check = collision_free  # search_posture's parameter of that name shadows it


def searched_joints(system: HCTSystem, frame: TaskFrame) -> list[int]:
    """Indices of the arm's joints the posture search puts on its grid by default.

    All of them planar; the first ``frame.posture_joints`` (those that place
    the wrist) spatial, the later ones keeping their start angles.

    Parameters
    ----------
    system : HCTSystem
        The system (its number of joints).
    frame : TaskFrame
        The frame of the task (``posture_joints``).
    """
    n = system.n_m if frame.posture_joints is None else min(system.n_m, frame.posture_joints)
    return list(range(n))


def search_posture(system: HCTSystem, q_start: np.ndarray, force: float,
                   params: TaskParams, steps: int | None = None, frame: TaskFrame = PLANAR,
                   collision_free: Callable[[HCTSystem, np.ndarray], bool] | None = None,
                   available: np.ndarray | None = None,
                   joints: Sequence[int] | None = None) -> PostureSearch:
    """Posture (pitch, joints) with the largest alpha_M along s containing ``force``.

    A grid search over pitch in ``[-pitch_limit, pitch_limit]`` and each joint in
    ``[-joint_limit, joint_limit]`` within its position limits (:func:`joint_grid`;
    the joints not searched keep their ``q_start`` angles clipped into their
    limits), so no proposed posture is outside a limit; F_e at static equilibrium with the current
    (drag and Munk moment). A grid point counts only if no link collides
    (:func:`hctctrl.model.collision.check_collisions`) and the system can hover
    there (0 in F_e: the static bias is feasible with f_e = 0). Among those,
    postures whose range contains ``force`` win, then the largest alpha_M. If
    no grid point is collision-free and hovers, the collision-free one with the
    largest alpha_M is returned with ``status == "none"``. The attitude entry
    searched is ``frame.searched_attitude`` (pitch; roll and yaw of a spatial
    vehicle keep their ``q_start`` values); ``collision_free(system, q)``
    replaces the default check (:func:`collision_free`). ``available`` (n_a,
    bool) leaves failed actuators out of F_e (re-planning after a fault).
    ``joints`` (indices into the arm's joints, default :func:`searched_joints`:
    all planar, the first three spatial) are the joints on the grid; the
    others keep their ``q_start`` angles (``steps ** (1 + len(joints))``
    postures; ``steps`` defaults to the frame's, 9 planar and 5 spatial).

    Parameters
    ----------
    system : HCTSystem
        The system.
    q_start : np.ndarray
        Configuration the task starts from (n_q,) [m, rad].
    force : float
        Desired contact force [N].
    params : TaskParams
        Circle, timing and attitude envelope of the task.
    steps : int, optional
        Grid steps per axis of the posture search; None: ``frame.posture_steps``.
    frame : TaskFrame, optional
        The frame of the task: axes, force direction s, the searched attitude.
    available : np.ndarray | None, optional
        Availability mask (n_a,) bool in f_a order; None: all available.
    collision_free : callable, optional
        ``collision_free(system, q) -> bool`` instead of the default check.
    joints : sequence of int, optional
        Indices of the arm's joints searched; None: :func:`searched_joints`.
    """
    clear = _default_check if collision_free is None else collision_free
    steps = frame.posture_steps if steps is None else int(steps)
    pitches = np.linspace(-params.pitch_limit, params.pitch_limit, steps)
    searched = (searched_joints(system, frame) if joints is None
                else [int(j) for j in joints])
    grid = joint_grid(system, params.joint_limit, steps, searched)
    joint_q = np.arange(system.n_q)[frame.joints][searched]  # their entries of q
    q_start = clip_to_joint_limits(system, q_start, frame)  # the joints not searched too
    s = frame.s
    zero = np.zeros(len(s))
    best: tuple[tuple[bool, bool, float], np.ndarray, float, float] | None = None
    n_coll = n_hover = n_all = n_flat = 0
    for combo in itertools.product(pitches, *grid):
        n_all += 1
        q = q_start.copy()
        q[frame.searched_attitude] = combo[0]
        q[joint_q] = combo[1:]
        if not clear(system, q):
            n_coll += 1
            continue
        try:
            fe = end_effector_force_set(system, q, available=available)
        except FlatForceSet:  # a degenerate actuator set is a state: no range here
            n_flat += 1
            continue
        lo, hi = fe.ray_range(s)
        hovers = fe.contains(zero)
        if not hovers:
            n_hover += 1
        if not np.isfinite(hi):
            continue
        key = (hovers, bool(lo <= force <= hi), float(hi))
        if best is None or key > best[0]:
            best = (key, q, float(lo), float(hi))
    if best is None:
        return PostureSearch(q_start.copy(), -math.inf, math.inf, False, False, False,
                             n_coll, n_hover, n_all, n_flat)
    (hovers, ok, _), q, lo, hi = best
    return PostureSearch(q, hi, lo, ok, hovers, True, n_coll, n_hover, n_all, n_flat)


def capable_posture(system: HCTSystem, q_start: np.ndarray, force: float,
                    params: TaskParams, steps: int | None = None, frame: TaskFrame = PLANAR
                    ) -> tuple[np.ndarray, float]:
    """``(q, alpha_M)`` of :func:`search_posture` (collision-free, hovering, largest alpha_M).

    Parameters
    ----------
    system : HCTSystem
        The system.
    q_start : np.ndarray
        Configuration the task starts from (n_q,) [m, rad].
    force : float
        Desired contact force [N].
    params : TaskParams
        Circle, timing and attitude envelope of the task.
    steps : int, optional
        Grid steps per axis of the posture search; None: the frame's (9 planar, 5 spatial).
    frame : TaskFrame, optional
        The frame of the task: axes, force direction s, the searched attitude.
    """
    # the search depends on these inputs only: a campaign's runs (one nominal system, one
    # task) search once per process, not once per run
    key = (_posture_key(system, q_start, force, params, steps, frame)
           if type(system) is HCTSystem else None)
    known = _POSTURES.get(key) if key is not None else None
    if known is None:
        found = search_posture(system, q_start, force, params, steps, frame)
        known = (np.array(found.q, dtype=float), float(found.alpha_max))
        if key is not None:
            if len(_POSTURES) >= POSTURE_MEMORY:
                del _POSTURES[next(iter(_POSTURES))]  # the oldest
            _POSTURES[key] = known
    return known[0].copy(), known[1]


#: How many answers of :func:`capable_posture` a process keeps (the oldest goes first).
POSTURE_MEMORY = 16
_POSTURES: dict[tuple[object, ...], tuple[np.ndarray, float]] = {}


def _posture_key(system: HCTSystem, q_start: np.ndarray, force: float, params: TaskParams,
                 steps: int | None, frame: TaskFrame) -> tuple[object, ...]:
    """What :func:`capable_posture`'s answer depends on (the system by its description)."""
    q = np.asarray(q_start, dtype=float)
    return (system.description, q.shape, q.tobytes(), float(force), params, steps,
            pickle.dumps(frame))
