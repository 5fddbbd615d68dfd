"""The supervisor: keeps the task inside what the vehicle can do, or gives it up safely.

A controller layer (:class:`SupervisedController`, itself a
:class:`hctctrl.sim.controller_base.ReplanningController`) between the loop and
the motion-force controller. From what the controller sees, the filter's
estimated configuration, its lumped disturbance ``a_d`` and the allocator's
answers, it keeps a *capability estimate*: alpha_M along s at the estimated
configuration with the estimated disturbance fed forward, on the actuators
the allocator has (on the face F_q spans when it is degenerate,
:mod:`hctctrl.sim.supervisor_capability`), re-computed every ``every``
seconds with ``a_d`` low-passed over ``tau``. Its modes:

``nominal``
    the task force fits with the margin: ``F_task <= (1 - margin) alpha_M``;
``lowered``
    it does not: the force set-point is lowered to what fits, ``(1 - margin)
    alpha_M``, at once (at ``rate_down`` N/s), and raised only on what has
    fitted for ``hold`` seconds: the target is the *least* of the estimates of
    the last ``hold`` seconds (raised at ``rate_up`` N/s, up to the task force;
    back to ``nominal`` once that least estimate fits the task force with
    ``hysteresis`` to spare). Down at once, up on evidence: the filter's
    disturbance swings while it learns a model error (on the MuJoCo plant the
    estimate went from 140 N to 25 N and back to 148 N within 2 s), and a
    set-point that follows every rise asks the thrusters for what the next
    fall takes away. When the allocator still finds the requests
    infeasible on more than ``infeasible_share`` of the ticks of a
    ``window`` at the lowered set-point, the estimate was optimistic (a model
    error the filter does not see): the set-point comes down by what the
    force can give back of the allocator's miss, the mean over those ticks of
    the miss's least-squares share along the force's direction,
    ``max(0, v^T (f_q - f_q,achieved)) / v^T v`` with ``v = J_e^T s``, at most
    ``learn`` of the task force each time (a miss in a direction the force
    does not reach, the vehicle's position across s, takes nothing off);
``retreat``
    even that fails: what fits stays below ``min_share`` of the task force, or
    no force fits at all (the line of eq. 18 misses F_q), for ``dwell``
    seconds (at once when a lost actuator is reported: that is a step, not a
    swing of the estimate), or the estimated roll/pitch is more than
    ``tilt_limit`` off the attitude of the posture target (the one the
    controller is told to hold; at once). Contact is given up in a controlled
    way: the force set-point goes to zero and the tip's reference moves
    ``retreat_distance`` away from the surface along its normal (``-s``) over
    ``retreat_time``, a smoothstep, then holds there: along the surface at
    the task's reference when the retreat began (the task's path is not
    followed, so the arm is not swung after it), along the normal following
    the surface (it moves with the task: a tip held still there is hit by
    it). The tip is held by a virtual spring of stiffness
    ``retreat_stiffness`` read by the force loop (the surface pad's own
    stiffness by default, so the law's gains are those it was tuned with).
    The vehicle's attitude is held by the posture of the null space, its
    depth by the tip's reference. A vehicle that *leans on the surface*
    (alpha_min > 0 at the estimated state: no smaller force, none included,
    holds it) is not retreated, which would drop it: the set-point is held at
    least at ``alpha_min + margin alpha_M`` (the middle of ``[alpha_min,
    alpha_M]`` when that leaves no margin above), reached at ``rate_down``.

Leaving a retreat, a stated rule with hysteresis: once the back-away is done,
when for ``recover`` seconds on end the estimated attitude stays within half
of ``tilt_limit`` of the commanded one and what fits (the least estimate of
the last ``hold`` seconds) stays at least twice ``min_share`` of the task
force, the supervisor goes back to ``lowered``: the tip's reference returns
to the task's (the back-away reversed, and along the surface from where it
held to the task's reference, over ``retreat_time`` or longer at
``return_speed``; read by the same virtual spring), and the set-point then
rises from zero at ``rate_up``. Each return doubles ``recover`` for the next, so that a task the
vehicle cannot hold is given up for good after a few tries.

The priorities, attitude and depth first, joint limits and the arm next,
position, then force, are the allocator's: the supervisor's
:func:`supervisor_priorities` are the least-squares priorities P of the
run's allocator (:class:`hctctrl.allocation.Allocator`), which decide what
an infeasible request gives up, and the force is what the set-point gives
up before any request is infeasible. Where attitude and depth compete (the
vertical thrusters at their limits make both the heave force and the pitch
moment), attitude wins: its weight is 100 times the depth's, so that a
shortfall in depth moves the attitude's by about 1 % of it (per unit of
coupling): a vehicle that sinks a little is recovered when the set-point
comes down, one that turns over is not. With equal weights the
least-squares answer gave the whole pitch moment up for a few newtons of
heave. Joint limits are the controller's and
the plant's (postures clipped into them; the plant stops a joint there).

Every mode change is a *transition*, logged with its time, the modes, the
estimate and the reason (:attr:`SupervisedController.transitions`, the
summary's ``supervisor`` section, and the console of ``hctctrl simulate``);
the log gets per-tick channels ``supervisor_mode``, ``force_setpoint`` and
``alpha_estimate`` (:class:`SupervisorRecorder`). The per-tick state is one
record of :data:`SUPERVISOR_STATE` (named fields), so that the tick can be
compiled later.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hctctrl.allocation import AllocationResult
from hctctrl.exceptions import ConfigurationError
from hctctrl.model.system import HCTSystem
from hctctrl.sim.controller_base import ReplanningController
from hctctrl.sim.frames import PlanarFrame
from hctctrl.sim.supervisor_capability import estimate_capability

if TYPE_CHECKING:  # pragma: no cover
    from hctctrl.allocation.baselines import AnyAllocator
    from hctctrl.sim.loop import Loop

#: The supervisor's modes, in the order of their codes (the log's ``supervisor_mode``).
MODES = ("nominal", "lowered", "retreat")
NOMINAL, LOWERED, RETREAT = 0, 1, 2

#: The per-tick state of :class:`SupervisedController`, one record: mode, the task force
#: asked [N], the set-point commanded and its target [N], the estimate [N], the learnt
#: extra margin [N], the low-passed M a_d [N, N m] is kept beside it (an array of its own),
#: the infeasible ticks of the window, when the retreat began [s] and the tick count; the
#: least of the recent estimates of what fits [N], since when what fits has been too little
#: [s], since when a retreat's conditions to return have held [s], the dwell they need [s]
#: and when the return to the surface began [s] (nan: none); the window's summed miss along
#: the force's direction [N]; the least force that holds a vehicle leaning on the surface
#: [N] (0: none).
SUPERVISOR_STATE = np.dtype([
    ("mode", "i1"), ("requested", "f8"), ("setpoint", "f8"), ("target", "f8"),
    ("alpha_min", "f8"), ("alpha_max", "f8"), ("learnt", "f8"), ("window_ticks", "i8"),
    ("window_infeasible", "i8"), ("retreat_t0", "f8"), ("tick", "i8"), ("rank", "i8"),
    ("fits_held", "f8"), ("low_since", "f8"), ("good_since", "f8"), ("recover", "f8"),
    ("return_t0", "f8"), ("window_miss", "f8"), ("floor", "f8"),
])


@dataclass(frozen=True)
class SupervisorParams:
    """The supervisor's rules (module notes) [s, -, N, N/s, rad, m, N/m].

    Attributes
    ----------
    every : float
        Period of the capability estimate [s].
    tau : float
        Time constant of the disturbance's low-pass [s].
    margin : float
        Share of alpha_M kept free: the set-point is at most ``(1 - margin)
        alpha_M`` [-].
    hysteresis : float
        Share of the task force the estimate must exceed it by to return to
        ``nominal`` [-].
    rate_down, rate_up : float
        Largest rate of the set-point going down and up [N/s].
    window : float
        Window of the allocator's infeasible ticks [s].
    infeasible_share : float
        Share of infeasible ticks in a window that says the estimate is optimistic [-].
    face_tol : float
        On a degenerate F_q, an infeasible answer counts only when it misses
        more than this share of the request's part inside the span [-].
    learn : float
        Share of the task force taken off each time it is [-].
    unlearn : float
        Share of one ``learn`` step given back after each window with no
        infeasible tick [-].
    grace : float
        The allocator's infeasible ticks are not read before this time (the
        start transient) [s].
    min_share : float
        Below this share of the task force a set-point is not worth holding:
        retreat [-].
    hold : float
        A rise of the estimate counts once it has lasted this long: the target
        is the least estimate of the last ``hold`` seconds [s].
    dwell : float
        How long what fits must stay too little before a retreat [s].
    recover : float
        How long the conditions to leave a retreat must hold (doubled after
        each return) [s].
    return_speed : float
        Largest mean speed of the tip's reference along the surface on the
        return to the task [m/s].
    tilt_limit : float
        Largest estimated roll or pitch excursion from the posture target's before a
        retreat [rad].
    retreat_distance : float
        How far the tip backs away from the surface [m].
    retreat_time : float
        Duration of the back-away [s].
    retreat_stiffness : float
        Stiffness of the virtual spring the force loop reads in a retreat [N/m].
    priorities : tuple of float
        The allocator's least-squares priorities: attitude, depth, joints, position [-];
        attitude 100 times depth (module notes).
    start_granted : bool
        A run whose task force does not fit at its start starts at the set-point
        granted there (:func:`start_setpoint`); off by default: not yet measured on
        every run it changes.
    """

    every: float = 0.05
    tau: float = 0.5
    margin: float = 0.1
    hysteresis: float = 0.05
    rate_down: float = 100.0
    rate_up: float = 10.0
    window: float = 0.5
    infeasible_share: float = 0.5
    face_tol: float = 0.01
    learn: float = 0.05
    unlearn: float = 0.2
    grace: float = 1.0
    min_share: float = 0.1
    hold: float = 2.0
    dwell: float = 1.0
    recover: float = 5.0
    return_speed: float = 0.1
    tilt_limit: float = 0.3
    retreat_distance: float = 0.3
    retreat_time: float = 2.0
    retreat_stiffness: float = 2000.0
    priorities: tuple[float, float, float, float] = (1.0e4, 100.0, 10.0, 1.0)
    start_granted: bool = False

    def __post_init__(self) -> None:
        for name in ("every", "tau", "rate_down", "rate_up", "window", "retreat_time",
                     "retreat_stiffness", "recover", "return_speed"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigurationError(f"SupervisorParams.{name} = {v!r}: give a finite "
                                         "value > 0")
        for name in ("margin", "hysteresis", "infeasible_share", "learn", "min_share",
                     "unlearn", "face_tol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0.0 <= v < 1.0):
                raise ConfigurationError(f"SupervisorParams.{name} = {v!r}: give a share in "
                                         "[0, 1)")
        for name in ("tilt_limit", "retreat_distance", "grace", "hold", "dwell"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ConfigurationError(f"SupervisorParams.{name} = {v!r}: give a finite "
                                         "value >= 0")
        if len(self.priorities) != 4 or not all(math.isfinite(p) and p > 0
                                                for p in self.priorities):
            raise ConfigurationError(f"SupervisorParams.priorities = {self.priorities!r}: give "
                                     "four finite values > 0 (attitude, depth, joints, "
                                     "position)")


def supervisor_priorities(system: HCTSystem, frame: PlanarFrame, params: SupervisorParams
                          ) -> np.ndarray:
    """The allocator's least-squares priorities P (n_q,): attitude, depth, joints, position.

    Parameters
    ----------
    system : HCTSystem
        The system (its coordinates).
    frame : PlanarFrame
        Where the vehicle's position, attitude and joints are in ``q``; the
        depth is the position entry along the task's normal axis.
    params : SupervisorParams
        The four priorities.
    """
    att, depth, joints, position = params.priorities
    p = np.full(system.n_q, position)
    p[frame.attitude] = att
    p[frame.position.start + frame.normal_axis] = depth
    p[frame.joints] = joints
    return p


def start_setpoint(system: HCTSystem, q: np.ndarray, available: np.ndarray, s: np.ndarray,
                   force: float, params: SupervisorParams) -> tuple[float, str, float]:
    """The set-point the supervisor grants at the start, and why: its first estimate's rule.

    The rule :class:`SupervisedController` applies at its first tick, before
    the filter has estimated any disturbance: alpha_M at ``q`` on the
    nominal model, ``(1 - margin) alpha_M`` if the task force does not fit
    with the margin, held at least at ``alpha_min + margin alpha_M`` when
    the vehicle leans on the surface (``alpha_min > 0``). A run whose start
    is granted less than the task force starts there (:func:`hctctrl.sim.loop.build`:
    the posture searched for that force, the pad pressed to it, the
    actuators holding it), instead of in contact at a force the actuators
    cannot hold.

    Parameters
    ----------
    system : HCTSystem
        The controller's (nominal) model.
    q : numpy.ndarray
        (n_q,) The start configuration [m, rad].
    available : numpy.ndarray
        (n_a,) The actuators the allocator has (booleans).
    s : numpy.ndarray
        (n_e,) The unit task-force direction.
    force : float
        The task force [N].
    params : SupervisorParams
        The rules (``margin``).

    Returns
    -------
    tuple of (float, str, float)
        The set-point granted [N] (``force`` when it fits), the reason (empty
        when it fits) and the estimate alpha_M [N] (nan: nothing fits).
    """
    est = estimate_capability(system, np.asarray(q, dtype=float), available, None,
                              np.asarray(s, dtype=float))
    if not math.isfinite(est.alpha_max):
        return float(force), "", math.nan  # nothing fits: the loop's rules decide
    fits = (1.0 - params.margin) * est.alpha_max
    granted = min(float(force), max(0.0, fits))
    why = (f"alpha_M {est.alpha_max:.4g} N at the start posture (nominal model, no "
           f"disturbance estimated yet), margin {100 * params.margin:g} %")
    if est.alpha_min > 0.0:  # leaning on the surface: held at least above alpha_min
        floor = est.alpha_min + params.margin * est.alpha_max
        if fits < floor:
            floor = 0.5 * (est.alpha_min + est.alpha_max)
        granted = max(granted, min(float(force), floor))
        why += f", at least {floor:.4g} N (alpha_m {est.alpha_min:.4g} N > 0)"
    if granted >= float(force):
        return float(force), "", est.alpha_max
    return granted, why, est.alpha_max


def _smoothstep(x: float) -> tuple[float, float]:
    """``3 x^2 - 2 x^3`` on [0, 1] and its derivative."""
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x)


class SupervisedController:
    """The supervisor around a controller with a set-point interface (module notes).

    Parameters
    ----------
    inner : ReplanningController
        The controller supervised (the built-in motion-force controller).
    system : HCTSystem
        The controller's (nominal) model.
    allocator : AnyAllocator
        The run's allocator (the actuators it has).
    frame : PlanarFrame
        The task frame (``s``, the attitude entries).
    force : float
        The task force [N].
    params : SupervisorParams
        The rules.
    dt : float
        Control period [s].
    start : tuple of (float, str, float), optional
        The set-point the run starts at, why and the estimate alpha_M [N]
        (:func:`start_setpoint`), when
        it is below the task force: the supervisor starts ``lowered`` there,
        a transition at 0 s.
    """

    def __init__(self, inner: ReplanningController, system: HCTSystem,
                 allocator: AnyAllocator, frame: PlanarFrame, force: float,
                 params: SupervisorParams, dt: float,
                 start: tuple[float, str, float] | None = None) -> None:
        self.inner, self.system, self.allocator, self.frame = inner, system, allocator, frame
        self.p, self.dt = params, dt
        self.state = np.zeros(1, dtype=SUPERVISOR_STATE)
        st = self.state[0]
        st["mode"] = NOMINAL
        st["requested"] = st["setpoint"] = st["target"] = float(force)
        st["alpha_min"] = st["alpha_max"] = math.nan
        st["retreat_t0"] = st["low_since"] = st["good_since"] = st["return_t0"] = math.nan
        st["fits_held"] = math.nan
        st["recover"] = params.recover
        st["rank"] = system.n_q
        self.task_force = float(force)
        self.disturbance_force = np.zeros(system.n_q)  # low-passed M a_d [N, N m]
        self._every = max(1, int(round(params.every / dt)))
        self._window = max(1, int(round(params.window / dt)))
        self._s = np.asarray(frame.s, dtype=float)
        self._basis: np.ndarray | None = None  # the span of a degenerate F_q (its face)
        # what fits at each of the last ``hold`` seconds' estimates (a ring) [N]
        self._fits = np.full(max(1, int(round(params.hold / params.every)) + 1), math.inf)
        self._n_fits = 0
        self._along = np.eye(self._s.size) - np.outer(self._s, self._s)  # onto the surface
        self._hold: np.ndarray | None = None  # where a retreat holds the tip along it [m]
        self._return_time = params.retreat_time  # the return's duration [s]
        self._v = np.zeros(system.n_q)  # J_e^T s at the last estimate [m/m, m]
        #: the transitions: t [s], from, to, reason, and the numbers they were decided on
        self.transitions: list[dict[str, Any]] = []
        #: called with the time when the allocator finds the requests infeasible on most of
        #: a window at the set-point held (the posture cannot carry them): the loop sets it
        #: to the posture re-planner's request (``PostureReplanner.request`` of
        #: :mod:`hctctrl.sim.posture_replan`); None: nobody to ask
        self.posture_short: Callable[[float], Any] | None = None
        if start is not None and start[0] < self.task_force:
            st["setpoint"] = st["target"] = float(start[0])
            self.transitions.append({
                "t_s": 0.0, "from": MODES[NOMINAL], "to": MODES[LOWERED],
                "reason": f"the task force {self.task_force:.4g} N does not fit at the start: "
                          f"{start[1]}; the run starts at the set-point {start[0]:.4g} N (the "
                          "posture searched for it, the pad pressed to it)",
                "alpha_max_estimate_N": float(start[2]), "setpoint_N": float(start[0]),
                "rank": system.n_q})
            st["mode"] = LOWERED
            inner.set_force(float(start[0]))

    # --- the controller protocol, by delegation -------------------------------------------
    @property
    def last_acc(self) -> np.ndarray:
        """The inner controller's expected acceleration [m/s^2, rad/s^2]."""
        return self.inner.last_acc

    @last_acc.setter
    def last_acc(self, value: np.ndarray) -> None:
        self.inner.last_acc = value

    @property
    def refreshed(self) -> bool:
        """Whether the inner controller refreshed its contact gain."""
        return self.inner.refreshed

    @refreshed.setter
    def refreshed(self, value: bool) -> None:
        self.inner.refreshed = value

    @property
    def contact_gain(self) -> np.ndarray:
        """The inner controller's contact gain [1/kg, rad/(N s^2)]."""
        return self.inner.contact_gain

    @contact_gain.setter
    def contact_gain(self, value: np.ndarray) -> None:
        self.inner.contact_gain = value

    @property
    def force(self) -> float:
        """The force set-point commanded now [N]."""
        return float(self.inner.force)

    @property
    def posture(self) -> np.ndarray:
        """The inner controller's null-space posture target [m, rad]."""
        return self.inner.posture

    @property
    def mm(self) -> np.ndarray:
        """The inner controller's mass matrix [kg, kg m^2]."""
        return self.inner.mm

    @property
    def posture_goal(self) -> np.ndarray:
        """Where the inner controller's posture target is going [m, rad]."""
        return self.inner.posture_goal

    @property
    def mode(self) -> str:
        """The mode now (one of :data:`MODES`)."""
        return MODES[int(self.state[0]["mode"])]

    def set_force(self, force: float) -> None:
        """A new requested set-point (a fault's re-plan): the supervisor holds at most this.

        Parameters
        ----------
        force : float
            The set-point asked along s [N].
        """
        st = self.state[0]
        st["requested"] = float(force)
        if st["mode"] != RETREAT:
            st["setpoint"] = min(float(st["setpoint"]), float(force))
            st["target"] = min(float(st["target"]), float(force))
            self.inner.set_force(float(st["setpoint"]))

    def set_posture(self, target: np.ndarray) -> bool:
        """Hold the inner controller's posture target at ``target`` [m, rad].

        Parameters
        ----------
        target : numpy.ndarray
            (n_q,) The new posture target [m, rad].
        """
        return self.inner.set_posture(target)

    def move_posture(self, goal: np.ndarray, duration: float, dt: float = 1e-3) -> None:
        """Move the inner controller's posture target to ``goal`` over ``duration``.

        Parameters
        ----------
        goal : numpy.ndarray
            (n_q,) Where the posture target ends [m, rad].
        duration : float
            Length of the move [s].
        dt : float
            Control period [s].
        """
        if self.state[0]["mode"] != RETREAT:  # a retreat keeps the posture it holds
            self.inner.move_posture(goal, duration, dt)

    # --- the supervisor --------------------------------------------------------------------
    def _transition(self, t: float, to: int, reason: str) -> None:
        st = self.state[0]
        self.transitions.append({
            "t_s": round(t, 6), "from": MODES[int(st["mode"])], "to": MODES[to],
            "reason": reason, "alpha_max_estimate_N": float(st["alpha_max"]),
            "setpoint_N": float(st["target"]) if to != RETREAT else 0.0,
            "rank": int(st["rank"])})
        st["mode"] = to

    def _retreat(self, t: float, reason: str) -> None:
        st = self.state[0]
        self._transition(t, RETREAT, reason)
        st["retreat_t0"] = t
        st["target"] = st["setpoint"] = 0.0
        st["low_since"] = st["good_since"] = st["return_t0"] = math.nan
        self._hold = None
        self.inner.set_force(0.0)
        self.inner.set_posture(self.inner.posture)  # stop a posture move where it is

    def reassess(self, q: np.ndarray, lost: list[str]) -> float:
        """Re-assess at once: the allocator was told that ``lost`` are gone; the new target.

        Called by :func:`hctctrl.sim.faults.tell_allocator` (a reported or detected
        fault) instead of its own set-point rule: the estimate on the reduced set
        decides (on the face of F_q when it is degenerate), and a lower set-point
        is taken at once, not at ``rate_down``.

        Parameters
        ----------
        q : numpy.ndarray
            (n_q,) The estimated configuration [m, rad].
        lost : list of str
            The actuators lost.

        Returns
        -------
        float
            The set-point the supervisor now goes to [N] (0 in a retreat).
        """
        st = self.state[0]
        self._assess(np.asarray(q, dtype=float), int(st["tick"]) * self.dt,
                     cause=f"{', '.join(lost)} lost: ")
        if st["mode"] != RETREAT and st["target"] < st["setpoint"]:
            # a lost actuator is a step in capability, not a drift: no ramp down
            st["setpoint"] = st["target"]
            self.inner.set_force(float(st["setpoint"]))
        return 0.0 if st["mode"] == RETREAT else float(st["target"])

    def _held(self, fits: float) -> float:
        """Remember ``fits`` [N]; the least of the last ``hold`` seconds' (this one's too)."""
        self._fits[self._n_fits % self._fits.size] = fits
        self._n_fits += 1
        return float(np.min(self._fits))

    def _assess(self, q: np.ndarray, t: float, cause: str = "") -> None:
        """The capability estimate and the mode it calls for (``cause``: why now, if told)."""
        st, p = self.state[0], self.p
        n_att = q[self.frame.attitude]
        # the roll/pitch the controller is told to hold: its null-space posture target (the
        # re-planner and a fault's re-plan move it on purpose; the start's is no reference)
        target_att = np.asarray(self.inner.posture, dtype=float)[self.frame.attitude]
        tilt = (float(np.max(np.abs((n_att - target_att)[: 2]))) if n_att.size else 0.0)
        est = estimate_capability(self.system, q, self.allocator.available,
                                  self.disturbance_force, self._s)
        st["alpha_min"], st["alpha_max"], st["rank"] = est.alpha_min, est.alpha_max, est.rank
        self._basis = est.basis
        face = (f" (on the face of the degenerate F_q, rank {est.rank} < {self.system.n_q})"
                if est.on_face else "")
        self._v = self.system.end_effector_jacobian(q).T @ self._s
        requested = float(st["requested"])
        fits = ((1.0 - p.margin) * est.alpha_max - float(st["learnt"])
                if math.isfinite(est.alpha_max) else -math.inf)
        if st["mode"] == RETREAT:
            st["fits_held"] = held = self._held(fits)
            self._recovery(t, tilt, held, face)
            return
        if tilt > p.tilt_limit:
            self._retreat(t, cause + f"the estimated attitude is {tilt:.3g} rad off the "
                             f"commanded one (limit {p.tilt_limit:g} rad): contact given up, "
                             "attitude first")
            return
        # the allocator's word: infeasible on most of the window at the set-point held
        if st["window_ticks"] >= self._window:
            share = st["window_infeasible"] / st["window_ticks"]
            # what the force can give back of the miss: its mean share along v [N]
            give = (min(p.learn * self.task_force,
                        float(st["window_miss"]) / max(1, int(st["window_infeasible"])))
                    if st["window_infeasible"] else 0.0)
            if (share > p.infeasible_share and t >= p.grace
                    and self.posture_short is not None):
                self.posture_short(t)  # a posture that carries the requests, if there is one
            if (share > p.infeasible_share and st["setpoint"] > 0 and t >= p.grace
                    and give > 0.0):
                st["learnt"] += give
                fits -= give
                self.transitions.append({
                    "t_s": round(t, 6), "from": MODES[int(st["mode"])], "to": "lowered",
                    "reason": f"the allocator found {100 * share:.0f} % of the requests "
                              f"infeasible over {p.window:g} s at the set-point "
                              f"{float(st['setpoint']):.4g} N: the estimate is optimistic, "
                              f"{give:.3g} N more taken off (the miss along the force's "
                              "direction)",
                    "alpha_max_estimate_N": est.alpha_max, "setpoint_N": max(0.0, fits),
                    "rank": est.rank})
                if st["mode"] == NOMINAL:
                    st["mode"] = LOWERED
            elif share == 0.0 and st["learnt"] > 0:  # clean again: give some of it back
                st["learnt"] = max(0.0, float(st["learnt"]) - p.unlearn * p.learn
                                   * self.task_force)
            st["window_ticks"] = st["window_infeasible"] = 0
            st["window_miss"] = 0.0
        # alpha_min > 0: no smaller force, none included, holds the vehicle (it leans on the
        # surface), so giving up contact would drop it: the set-point is kept above it
        floor = 0.0
        if math.isfinite(est.alpha_max) and est.alpha_min > 0.0:
            floor = est.alpha_min + p.margin * est.alpha_max
            if fits < floor:  # no margin on both sides: the middle of what fits
                fits = floor = 0.5 * (est.alpha_min + est.alpha_max)
        st["floor"] = floor
        st["fits_held"] = held = self._held(fits)
        if floor > 0.0:
            st["low_since"] = math.nan
            target = max(floor, min(requested, fits))
            if st["mode"] == NOMINAL and target != requested or cause:
                self._transition(t, LOWERED, cause + f"the vehicle leans on the surface "
                                 f"(alpha_m {est.alpha_min:.4g} N > 0, alpha_M "
                                 f"{est.alpha_max:.4g} N{face}): set-point held at "
                                 f"{target:.4g} N, at least {floor:.4g} N")
            elif st["mode"] == NOMINAL:
                return
            st["target"] = target
            return
        if fits < p.min_share * self.task_force:
            # too little fits: given up when it lasts (or at once on a reported loss)
            if math.isnan(st["low_since"]):
                st["low_since"] = t
            if cause or t - float(st["low_since"]) >= p.dwell - 1e-9:
                what = (f"what fits, {max(fits, 0.0):.4g} N ((1 - {p.margin:g}) x alpha_M "
                        f"{est.alpha_max:.4g} N{face}), is below {100 * p.min_share:g} % of "
                        f"the task force {self.task_force:g} N"
                        if math.isfinite(est.alpha_max) else
                        "no force along s fits at the estimated configuration with the "
                        f"estimated disturbance{face}")
                since = "" if cause else f" for {p.dwell:g} s"
                self._retreat(t, cause + what + since + ": contact given up")
                return
            st["target"] = min(requested, max(0.0, fits))
            if st["mode"] == NOMINAL:
                self._transition(t, LOWERED, cause + f"the task force {requested:.4g} N does "
                                 f"not fit: alpha_M {est.alpha_max:.4g} N{face}; set-point "
                                 f"lowered to {float(st['target']):.4g} N")
            return
        st["low_since"] = math.nan
        if st["mode"] == NOMINAL and requested > fits:
            st["target"] = fits
            self._transition(t, LOWERED, cause + f"the task force {requested:.4g} N does not fit: "
                                         f"alpha_M {est.alpha_max:.4g} N at the estimated "
                                         f"configuration with the estimated disturbance{face}; "
                                         f"set-point lowered to {fits:.4g} N "
                                         f"(margin {100 * p.margin:g} %)")
        elif st["mode"] == LOWERED:
            if held >= requested * (1.0 + p.hysteresis) and st["learnt"] == 0:
                st["target"] = requested
                self._transition(t, NOMINAL, f"the task force {requested:.4g} N fits again: "
                                             f"alpha_M {est.alpha_max:.4g} N{face}, and has "
                                             f"for {p.hold:g} s")
            else:
                st["target"] = max(0.0, min(requested, fits, held))
                if cause:
                    self._transition(t, LOWERED, cause + f"alpha_M {est.alpha_max:.4g} N on the "
                                                 f"reduced set{face}; set-point "
                                                 f"{float(st['target']):.4g} N")
        else:
            st["target"] = requested

    def _recovery(self, t: float, tilt: float, held: float, face: str) -> None:
        """In a retreat: back to ``lowered`` when the rule to leave it has held (module notes)."""
        st, p = self.state[0], self.p
        ok = (t - float(st["retreat_t0"]) >= p.retreat_time and tilt <= 0.5 * p.tilt_limit
              and held >= 2.0 * p.min_share * self.task_force)
        if not ok:
            st["good_since"] = math.nan
            return
        if math.isnan(st["good_since"]):
            st["good_since"] = t
        if t - float(st["good_since"]) < float(st["recover"]) - 1e-9:
            return
        target = min(float(st["requested"]), held)
        self._transition(t, LOWERED, f"for {float(st['recover']):g} s the estimated attitude "
                         f"has stayed within {0.5 * p.tilt_limit:g} rad of the commanded one "
                         f"and {held:.4g} N fits{face} (at least "
                         f"{200 * p.min_share:g} % of the task force): contact resumed, "
                         f"set-point {target:.4g} N from 0 at {p.rate_up:g} N/s")
        st["target"], st["setpoint"] = target, 0.0
        st["return_t0"] = t
        st["good_since"] = st["low_since"] = math.nan
        st["recover"] = 2.0 * float(st["recover"])  # the next retreat waits twice as long
        self._return_time = -1.0  # set at the return's first tick

    def step(self, q: np.ndarray, qd: np.ndarray, force: float, ref: np.ndarray, dt: float,
             disturbance: np.ndarray | None) -> np.ndarray:
        """The inner controller's f_q for the supervised set-point and reference.

        Parameters
        ----------
        q, qd : numpy.ndarray
            (n_q,) Estimated configuration [m, rad] and its rate [m/s, rad/s].
        force : float
            Estimated contact force along s [N].
        ref : numpy.ndarray
            (3, n_e) Task reference (position [m], velocity [m/s], acceleration [m/s^2]).
        dt : float
            Control period [s].
        disturbance : numpy.ndarray or None
            (n_q,) The filter's disturbance acceleration estimate, if any.

        Returns
        -------
        numpy.ndarray
            (n_q,) The desired generalized force [N, N m].
        """
        st, p = self.state[0], self.p
        k = int(st["tick"])
        t = k * self.dt
        st["tick"] = k + 1
        if disturbance is not None and k % self.inner_refresh == 0:
            a = min(1.0, self.inner_refresh * self.dt / p.tau)
            self.disturbance_force += a * (self.inner.mm @ disturbance - self.disturbance_force)
        if k % self._every == 0:
            self._assess(q, t)
        if st["mode"] == RETREAT:
            # the retreat: the tip's reference backs away along -s, the force loop reads the
            # virtual spring that holds it there
            x, xd = _smoothstep((t - float(st["retreat_t0"])) / p.retreat_time)
            held = np.array(ref, dtype=float)
            if self._hold is None:
                self._hold = held[0].copy()
            # along the surface: where the task's reference was when the retreat began
            held[0] += self._along @ (self._hold - held[0])
            held[1] -= self._along @ held[1]
            held[2] -= self._along @ held[2]
            return self._backed(q, qd, held, x, xd, dt, disturbance)
        if not math.isnan(st["return_t0"]):
            # the return: the back-away reversed, and along the surface from where the
            # retreat held to the task's reference, on the same spring
            hold = self._hold if self._hold is not None else np.asarray(ref[0], dtype=float)
            if self._return_time < 0:  # the return's first tick: how far it goes
                gap = float(np.linalg.norm(self._along @ (np.asarray(ref[0]) - hold)))
                self._return_time = max(p.retreat_time, gap / p.return_speed)
            x, xd = _smoothstep((t - float(st["return_t0"])) / self._return_time)
            if x < 1.0:
                blend = np.array(ref, dtype=float)
                off = self._along @ (hold - blend[0])  # [m], along the surface
                blend[0] += off * (1.0 - x)  # hold (1 - x) + ref x along the surface
                blend[1] -= off * (xd / self._return_time) + (1.0 - x) * (self._along
                                                                          @ blend[1])
                blend[2] -= (1.0 - x) * (self._along @ blend[2])
                return self._backed(q, qd, blend, 1.0 - x,
                                    -xd * p.retreat_time / self._return_time, dt, disturbance)
            st["return_t0"] = math.nan  # on the surface: the force loop reads the sensor again
        target, sp = float(st["target"]), float(st["setpoint"])
        if target != sp:
            # up to the force that holds a leaning vehicle at rate_down: that is safety,
            # not the task coming back
            up = p.rate_down if sp < float(st["floor"]) else p.rate_up
            step = (min(target - sp, up * dt) if target > sp
                    else max(target - sp, -p.rate_down * dt))
            st["setpoint"] = sp + step
            self.inner.set_force(float(st["setpoint"]))
        return self.inner.step(q, qd, force, ref, dt, disturbance)

    def _backed(self, q: np.ndarray, qd: np.ndarray, ref: np.ndarray, x: float, xd: float,
                dt: float, disturbance: np.ndarray | None) -> np.ndarray:
        """The inner step with the reference ``x`` of the way backed off, on the spring."""
        p = self.p
        back = np.array(ref, dtype=float)
        away = -self._s
        back[0] += away * (p.retreat_distance * x)
        back[1] += away * (p.retreat_distance * xd / p.retreat_time)
        tip = self.system.end_effector_position(q)
        spring = p.retreat_stiffness * float(away @ (back[0] - tip))
        return self.inner.step(q, qd, spring, back, dt, disturbance)

    @property
    def inner_refresh(self) -> int:
        """Ticks between the disturbance low-pass updates (the inner model's refresh)."""
        return int(getattr(getattr(self.inner, "p", None), "model_every", 1))

    def observe(self, allocation: AllocationResult) -> None:
        """Count the allocator's infeasible answers; the inner controller observes.

        Parameters
        ----------
        allocation : AllocationResult
            What the allocator made of this tick's f_q.
        """
        st = self.state[0]
        st["window_ticks"] += 1
        if not allocation.feasible and self._missed_on_face(allocation):
            st["window_infeasible"] += 1
            miss = np.asarray(allocation.f_q, dtype=float) - np.asarray(allocation.achieved,
                                                                        dtype=float)
            vv = float(self._v @ self._v)
            if vv > 0.0:  # the least-squares share of the miss along v = J_e^T s
                st["window_miss"] += max(0.0, float(self._v @ miss)) / vv
        self.inner.observe(allocation)

    def _missed_on_face(self, allocation: AllocationResult) -> bool:
        """Whether an infeasible answer misses the request inside the span of F_q.

        On a full-rank F_q every infeasible answer does. On a degenerate one
        the part of the request outside the span is missed by any answer; only
        a miss inside it, ``|U^T (f_q - achieved)| > face_tol |U^T f_q|``, says
        that the set-point asks too much.
        """
        u = self._basis
        if u is None:
            return True
        f_q = np.asarray(allocation.f_q, dtype=float)
        miss = u.T @ (f_q - np.asarray(allocation.achieved, dtype=float))
        return bool(np.linalg.norm(miss) > self.p.face_tol * np.linalg.norm(u.T @ f_q))

    def summary(self) -> dict[str, Any]:
        """The summary's ``supervisor`` section: the rules, the transitions, the last mode."""
        st = self.state[0]
        return {"mode": self.mode, "task_force_N": self.task_force,
                "setpoint_N": float(st["setpoint"]), "transitions": list(self.transitions),
                "priorities": dict(zip(("attitude", "depth", "joints", "position"),
                                       self.p.priorities)),
                "margin": self.p.margin}


class SupervisorRecorder:
    """Tick hook that logs the supervisor's mode, set-point and estimate every tick.

    Parameters
    ----------
    supervisor : SupervisedController
        The run's supervisor.
    """

    def __init__(self, supervisor: SupervisedController) -> None:
        self.supervisor = supervisor

    def on_start(self, loop: Loop) -> None:
        """Add the channels ``supervisor_mode``, ``force_setpoint`` and ``alpha_estimate``.

        Parameters
        ----------
        loop : Loop
            The loop about to run.
        """
        log = loop.log
        self._mode = log.add_channel("supervisor_mode", (), np.int8)
        self._sp = log.add_channel("force_setpoint", ())
        self._alpha = log.add_channel("alpha_estimate", ())
        log.add_constant("supervisor_modes", list(MODES))

    def on_tick(self, loop: Loop, k: int, t: float) -> None:
        """Write tick ``k``'s mode, set-point and estimate; the filter's contact term follows.

        The disturbance filter models the contact force's share of the motion
        about the set-point (its ``f_d``): it is the supervisor's, before the
        next tick's prediction.

        Parameters
        ----------
        loop : Loop
            The running loop.
        k : int
            The tick.
        t : float
            Its time [s].
        """
        st = self.supervisor.state[0]
        est = loop.estimator
        if hasattr(est, "f_d"):  # the disturbance filter's contact term: the set-point held
            est.f_d = float(st["setpoint"])
        self._mode[k] = st["mode"]
        self._sp[k] = st["setpoint"]
        self._alpha[k] = st["alpha_max"]

    def on_end(self, loop: Loop) -> None:
        """Nothing to complete (the loop puts :meth:`SupervisedController.summary` in the summary).

        Parameters
        ----------
        loop : Loop
            The loop that ran.
        """
