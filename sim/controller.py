"""Motion-and-force controller: model-based feed-forward, hybrid feedback, null-space posture.

Every tick, at the estimated state ``(q, qd)`` and force ``F``:

1. task-space acceleration: along x a PD on the circle,
   ``a_x = xdd_ref + kd (xd_ref - xd) + kp (x_ref - x)``; along s (force
   direction) the force loop, ``a_z = zdd_ref + kd (zd_ref - zd) + kf (F - F_d)
   + ki int(F - F_d)`` (z points down: too much force moves the tip down);
2. joint-space acceleration with a weighted pseudo-inverse ``J# = W^-1 J^T
   (J W^-1 J^T)^-1`` (vehicle translation cheap, pitch and joints dear):
   ``qdd = J# (a - Jdot qd) + (I - J# J)(kp0 (q_0 - q) - kd0 qd)``, the null
   space holding the capable posture ``q_0`` of :func:`hctctrl.sim.task.capable_posture`;
3. generalized force, eq. (2): ``f_q = M qdd + C qd + D + Q + J_e^T f_e^d`` with
   ``f_e^d = (0, -F_d)``, the task force fed forward. The model terms M and
   ``C qd + D + Q`` are refreshed every ``model_every`` ticks (250 Hz by
   default: they change on the time scale of the motion, seconds); the
   kinematics ``x_e``, ``J_e``, ``Jdot_e qd`` and the feedback run every tick;
4. allocation, by the loop, with :class:`hctctrl.Allocator` (or a baseline method,
   ``SimConfig.allocator``), whose answer the controller observes
   (:meth:`MotionForceController.observe`);
5. anti-windup: on a tick the allocator cannot meet (``feasible`` false) the
   force integral is held (conditional integration), and the acceleration
   handed to the filter is the one the *achieved* f_q gives, ``qdd + M^-1
   (f_q,achieved - f_q)``; without it the filter learns the undelivered part
   as a disturbance, the controller feeds it forward and asks for still more
   (campaign seed 4: 18 N of force RMS error before, 5.6 N with this step
   alone, 0.8 N with the posture re-planning as well).

With a filter that estimates a lumped disturbance acceleration ``a_d``, the
controller feeds ``-M_o a_d`` forward and hands the filter the acceleration
of its process model, ``M_o^-1 (f_q - C qd - D - Q - J_e^T f_e^d)``, with
the *observer inertia* ``M_o`` of ``ControllerParams.disturbance_inertia``:
``"model"`` (default), ``M_o = M``, the controller's own mass matrix;
``"rigid"``, ``M_o = M_RB``, the rigid bodies' alone (no added mass), the
lower bound of the plant's inertia whatever its added mass. That is the
robust disturbance-observer rule: with ``a_d`` read through an inertia
above the plant's, the observer learns part of the controller's own
command as a disturbance, late, and feeds it back (a plant without added
mass, MuJoCo's, runs away: docs/design); with one below it, the part it
learns is the missing inertia, fed forward with a lag. With ``"rigid"``
the contact gain handed to the filter is ``-M_RB^-1 J_e^T s`` as well, and
the anti-windup step uses ``M_RB^-1``.

The null-space posture can be moved smoothly
(:meth:`MotionForceController.move_posture`), which the posture re-planner
does from the filter's disturbance estimate (:mod:`hctctrl.sim.posture_replan`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from hctctrl.allocation import AllocationResult
from hctctrl.exceptions import ConfigurationError
from hctctrl.model.system import HCTSystem
from hctctrl.sim._inverse import inverse
from hctctrl.sim.frames import PLANAR, TaskFrame

if TYPE_CHECKING:
    from hctctrl.allocation.baselines import AnyAllocator
    from hctctrl.sim.config import SimConfig

#: ``ControllerParams.disturbance_inertia``: the observer inertia of the disturbance
#: feed-forward (module notes).
DISTURBANCE_INERTIAS = ("model", "rigid")


@dataclass(frozen=True)
class ControllerParams:
    """Gains: task PD [1/s^2, 1/s], force loop [m/s^2/N, m/s^3/N], posture PD.

    ``disturbance_inertia`` is the inertia the disturbance feed-forward and
    the filter's process model read ``a_d`` through (one of
    :data:`DISTURBANCE_INERTIAS`, module notes); it matters only with a
    filter that has the disturbance state.
    """

    kp: float = 4.0
    kd: float = 4.0
    kf: float = 0.002
    ki: float = 0.001
    kp_posture: float = 4.0
    kd_posture: float = 4.0
    weights: tuple[float, ...] = (1.0, 1.0, 10.0, 10.0, 10.0)
    integral_limit: float = 2000.0  # [N s]
    model_every: int = 4  # refresh M and C qd + D + Q every N ticks (250 Hz at 1 kHz)
    disturbance_inertia: str = "model"

    def __post_init__(self) -> None:  # noqa: D105
        if self.disturbance_inertia not in DISTURBANCE_INERTIAS:
            raise ConfigurationError(
                f"ControllerParams.disturbance_inertia = {self.disturbance_inertia!r} is "
                f"unknown; use one of {list(DISTURBANCE_INERTIAS)}")


def law_gains(params: ControllerParams, force: float) -> np.ndarray:
    """The compiled law's gains record (:data:`hctctrl.sim._compiled.LAW_GAINS`), shape (1,).

    Parameters
    ----------
    params : ControllerParams
        Gains and limits of the controller.
    force : float
        Desired contact force [N].
    """
    from hctctrl.sim._compiled import LAW_GAINS  # lazy: numba only when a loop runs

    g = np.zeros(1, dtype=LAW_GAINS)
    g["kp"], g["kd"], g["kf"], g["ki"] = params.kp, params.kd, params.kf, params.ki
    g["kd_posture"], g["integral_limit"] = params.kd_posture, params.integral_limit
    g["force"] = force
    return g


class MotionForceController:
    """The built-in motion-and-force law: f_q each tick (a :class:`ReplanningController`).

    Parameters
    ----------
    system : HCTSystem
        The controller's (nominal) model.
    posture : numpy.ndarray
        (n_q,) The null-space posture target to hold [m, rad].
    force : float
        The task force set-point along the frame's force direction [N].
    params : ControllerParams
        Gains, weights, model refresh period, observer inertia.
    frame : TaskFrame
        The task frame (planar or spatial).
    """

    def __init__(self, system: HCTSystem, posture: np.ndarray, force: float,
                 params: ControllerParams, frame: TaskFrame = PLANAR) -> None:
        self.system = system
        self.ev = system.dynamics_evaluator()
        self.p = params
        n = system.n_q
        self.n_e = len(frame.s)
        w = np.ones(n)
        if self.n_e == 3 and len(params.weights) != n:
            # spatial, no weights of its own: translation cheap, attitude and joints dear,
            # as the planar default (1, 1, 10, 10, 10)
            w[:] = 10.0
            w[frame.position] = 1.0
        else:
            w[: min(n, len(params.weights))] = params.weights[:n]
        self.w_inv = 1.0 / w
        # joint position limits: posture targets are clipped into them (no-op without limits)
        lower, upper = system.joint_limits()
        self._joint_q = np.arange(n)[frame.joints]
        self._joint_lower, self._joint_upper = lower, upper
        self._limited = bool(np.any(np.isfinite(lower)) or np.any(np.isfinite(upper)))
        self._joint_speed = system.joint_speed_limits()
        self._limited_speed = bool(np.any(np.isfinite(self._joint_speed)))
        self.posture = self.within_joint_limits(posture)
        self.posture_mask = np.ones(n)
        self.posture_mask[frame.position] = 0.0  # translation is free
        self.kp_vec = self.posture_mask * params.kp_posture
        self.force = force
        self.integral = 0.0
        self.last_acc = np.zeros(n)
        self.ticks = 0
        # the tick in progress, from step() to observe(): the force integral if the
        # allocation is feasible, the commanded acceleration, f_q, the filter's M^-1
        self._integral_next = 0.0
        self._qdd, self._f_q, self._m_inv_filter = np.zeros(n), np.zeros(n), np.eye(n)
        self.mm = np.eye(n)
        self.nonlin = np.zeros(n)
        self.n = n
        self.gains = law_gains(params, force)
        self.s = np.array(frame.s, dtype=float)
        self.refreshed = False
        self.contact_gain = np.zeros(n)
        self.m_inv: np.ndarray = np.eye(n)
        # the observer inertia M_o of the disturbance feed-forward (module notes): None is M
        self._rigid: HCTSystem | None = None
        if params.disturbance_inertia == "rigid":
            from hctctrl.model.rigid import without_added_mass  # its M is M_RB

            self._rigid = without_added_mass(system)
        self.m_obs: np.ndarray = np.eye(n)
        self.m_obs_inv: np.ndarray = np.eye(n)
        # a posture move in progress (move_posture): start, goal, start tick, duration
        # [ticks], goal - start
        self._move: tuple[np.ndarray, np.ndarray, int, int, np.ndarray] | None = None
        self._step_buf = np.empty(n)  # the move's step, the disturbance's feed-forward
        self.windup_ticks = 0  # ticks the force integral was held (allocation infeasible)
        from hctctrl.sim import _compiled  # lazy: numba only when a loop runs

        self._law = _compiled.motion_force_law
        self._warm_up(posture)

    def within_joint_limits(self, target: np.ndarray) -> np.ndarray:
        """A copy of a posture target (n_q,) with its joint entries clipped into their limits.

        The controller never asks a joint to go past its position limits
        (:meth:`hctctrl.HCTSystem.joint_limits`); without limits the copy is
        ``target`` unchanged.

        Parameters
        ----------
        target : np.ndarray
            Posture target (n_q,) [m, rad].
        """
        out = np.array(target, dtype=float)
        if self._limited:
            j = self._joint_q
            out[j] = np.clip(out[j], self._joint_lower, self._joint_upper)
        return out

    def set_force(self, force: float) -> None:
        """A new task force set-point along s [N] (re-planning after a fault).

        Parameters
        ----------
        force : float
            New desired contact force [N].
        """
        self.force = float(force)
        self.gains["force"] = self.force

    def move_posture(self, goal: np.ndarray, duration: float, dt: float = 1e-3) -> None:
        """Move the null-space posture target to ``goal`` (n_q,) [m, rad] over ``duration`` [s].

        The target follows a smoothstep ``3 x^2 - 2 x^3`` from the current one
        (continuous velocity at both ends); the translation entries are not
        held (:attr:`posture_mask`), whatever ``goal`` says; joint entries
        are clipped into their position limits, and the move lasts long enough
        for the smoothstep's peak rate (1.5 times the mean) to stay within
        each joint's speed limit.

        Parameters
        ----------
        goal : np.ndarray
            Posture to move to (n_q,) [m, rad].
        duration : float
            Time to take [s] (at least what the joints' speed limits need).
        dt : float, optional
            Control period [s].
        """
        ticks = max(1, int(round(duration / dt)))
        start, end = self.posture.copy(), self.within_joint_limits(goal)
        if self._limited_speed:  # the smoothstep's peak rate 1.5 |delta| / T within the limit
            delta = np.abs(end[self._joint_q] - start[self._joint_q])
            need = float(np.max(1.5 * delta / self._joint_speed)) / dt
            ticks = max(ticks, math.ceil(need))
        self._move = (start, end, self.ticks, ticks, end - start)

    def set_posture(self, target: np.ndarray) -> bool:
        """Hold the null-space posture target at ``target`` (n_q,) [m, rad] from now on.

        A move in progress (:meth:`move_posture`) is cancelled: the target
        jumps to ``target`` and stays there instead of going on to that move's
        goal (which would overwrite it on the next tick). The translation
        entries are not held (:attr:`posture_mask`).

        Parameters
        ----------
        target : np.ndarray
            Posture to hold (n_q,) [m, rad].

        Returns
        -------
        bool
            Whether a move in progress was cancelled.
        """
        cancelled = self._move is not None
        self._move = None
        self.posture[:] = self.within_joint_limits(target)
        return cancelled

    @property
    def posture_goal(self) -> np.ndarray:
        """Where the posture target is going (the goal of the move in progress, or the target)."""
        return (self._move[1] if self._move is not None else self.posture).copy()

    def _advance_move(self) -> None:
        start, _, k0, ticks, delta = self._move  # type: ignore[misc]
        x = min(1.0, (self.ticks - k0) / ticks)
        # posture = start + (goal - start) s, in place (the same two operations per entry)
        np.multiply(delta, x * x * (3.0 - 2.0 * x), out=self._step_buf)
        np.add(start, self._step_buf, out=self.posture)
        if x >= 1.0:
            self._move = None

    def _warm_up(self, q: np.ndarray) -> None:
        """Compile (or load from numba's cache) the law with the loop's argument types."""
        q = np.array(q, dtype=float)
        qd = np.zeros(self.n)
        mm, nonlin, x_e, j_e, jd = self.ev.evaluate(q, qd)
        ref = np.zeros((3, self.n_e))
        ref[0] = x_e
        self._law(q, qd, float(self.force), ref, mm, nonlin, x_e, j_e, jd, self.gains, 1e-3,
                  self.w_inv, self.posture, self.kp_vec, 0.0, np.empty(self.n), np.empty(self.n))

    def step(self, q: np.ndarray, qd: np.ndarray, f_meas: float, ref: np.ndarray, dt: float,
             disturbance: np.ndarray | None = None) -> np.ndarray:
        """The desired f_q [N, N m] for the estimated state and the (3, n_e) task reference.

        Steps 1-3 of the module notes run in one compiled call
        (:func:`hctctrl.sim._compiled.motion_force_law`). With an estimated lumped
        disturbance acceleration ``a_d`` (:mod:`hctctrl.sim.disturbance_estimator`),
        ``-M a_d`` is fed forward (step 3b): the commanded acceleration is
        ``qdd - a_d``, so that with the disturbance the vehicle moves as the
        law asks; the predicted acceleration handed to the filter is then
        ``qdd - a_d`` too (the filter adds its own ``a_d``). With the observer
        inertia ``M_o = M_RB`` (``disturbance_inertia="rigid"``, module notes)
        ``-M_RB a_d`` is fed forward and the filter is handed
        ``M_RB^-1 M qdd - a_d``, its process model's response to that f_q.
        The loop allocates the f_q returned and hands the answer to
        :meth:`observe`, which completes the tick (step 5).

        Parameters
        ----------
        q, qd : numpy.ndarray
            (n_q,) Estimated configuration [m, rad] and rate [m/s, rad/s].
        f_meas : float
            Estimated contact force along s [N].
        ref : numpy.ndarray
            (3, n_e) Task reference: position [m], velocity [m/s], acceleration [m/s^2].
        dt : float
            Control period [s].
        disturbance : numpy.ndarray, optional
            (n_q,) The filter's lumped disturbance acceleration a_d [m/s^2, rad/s^2].

        Returns
        -------
        numpy.ndarray
            (n_q,) The desired generalized force [N, N m].
        """
        p = self.p
        if self._move is not None:
            self._advance_move()
        self.refreshed = self.ticks % p.model_every == 0
        if self.refreshed:
            self.mm, self.nonlin, x_e, j_e, jdqd = self.ev.evaluate(q, qd)
            self.m_inv = inverse(self.mm)  # np.linalg.inv's numbers (hctctrl.sim._inverse)
            if self._rigid is None:
                self.m_obs, self.m_obs_inv = self.mm, self.m_inv
            else:
                self.m_obs = self._rigid.mass_matrix(q)
                self.m_obs_inv = inverse(self.m_obs)
            # acceleration per newton of contact force along s: -M_o^-1 J_e^T s
            self.contact_gain = -self.m_obs_inv @ (j_e.T @ self.s)
        else:
            x_e, j_e, jdqd = self.ev.end_effector(q, qd)
        self.ticks += 1
        qdd, f_q = np.empty(self.n), np.empty(self.n)
        integral = self._law(q, qd, f_meas, ref, self.mm, self.nonlin, x_e, j_e, jdqd,
                             self.gains, dt, self.w_inv, self.posture, self.kp_vec,
                             self.integral, qdd, f_q)
        m_inv = self.m_inv  # the inverse inertia of the filter's process model
        if disturbance is not None:
            if self._rigid is None:
                f_q -= np.matmul(self.mm, disturbance, out=self._step_buf)  # f_q -= M a_d
                qdd -= disturbance
            else:  # M_o = M_RB: f_q - M_RB a_d, handed M_RB^-1 (M qdd - M_RB a_d)
                f_q -= self.m_obs @ disturbance
                qdd = self.m_obs_inv @ (self.mm @ qdd) - disturbance
                m_inv = self.m_obs_inv
        # what observe() needs to finish the tick
        self._integral_next, self._qdd, self._f_q, self._m_inv_filter = integral, qdd, f_q, m_inv
        return f_q

    def observe(self, allocation: AllocationResult) -> None:
        """Complete the tick with the allocator's answer to the f_q of :meth:`step` (step 5).

        Parameters
        ----------
        allocation : AllocationResult
            The allocation of the f_q the last :meth:`step` returned.
        """
        qdd = self._qdd
        if allocation.feasible:
            self.integral = self._integral_next
        else:
            # step 5, anti-windup: the actuators cannot deliver f_q, so the force integral
            # is held (conditional integration) and the acceleration handed to the filter
            # is the one the *achieved* f_q gives, qdd + M^-1 (f_q,achieved - f_q): the
            # part the allocator could not deliver is not a disturbance to learn
            self.windup_ticks += 1
            qdd += self._m_inv_filter @ (allocation.achieved - self._f_q)
        self.last_acc = qdd


def motion_force_controller(system: HCTSystem, config: SimConfig, allocator: AnyAllocator,
                            q0: np.ndarray, force: float, frame: TaskFrame
                            ) -> MotionForceController:
    """The default controller of a run (:attr:`hctctrl.sim.loop.Components.controller`).

    Parameters
    ----------
    system : HCTSystem
        The controller's (nominal) model.
    config : SimConfig
        The run's configuration (``config.controller`` holds the gains).
    allocator : AnyAllocator
        The run's allocator (the loop allocates; unused here).
    q0 : numpy.ndarray
        (n_q,) The chosen start posture, held in the null space [m, rad].
    force : float
        The task force [N].
    frame : TaskFrame
        The task frame.
    """
    return MotionForceController(system, q0, force, config.controller, frame)
