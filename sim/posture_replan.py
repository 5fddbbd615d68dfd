"""Posture re-planning from the estimated disturbance: the controller trims its posture online.

The start posture (:func:`hctctrl.sim.task.capable_posture`) is chosen on the nominal
model, for the largest alpha_M along s. That posture can leave the task force
very little room: on the paper's system the task force of 150 N is only about
18 N inside F_e at its worst point of the circle, even on the nominal model,
and a true system that is 2 % more buoyant with its centre of mass 1 cm
further forward (the :mod:`hctctrl.sim.truth` dispersions) eats that room; the pitch
thrusters then saturate and the allocation turns infeasible for half the lap.

A real controller trims: once its filter has learnt the lumped disturbance
``a_d`` (:mod:`hctctrl.sim.disturbance_estimator`), it knows the generalized force
the model misses, ``w_d = M(q) a_d`` [N, N, N m, N m, N m] (the true system
needs ``h(q) - w_d`` where the model predicts ``h(q)``). :class:`PostureReplanner`
(a :class:`hctctrl.sim.hooks.TickHook`) then searches the same grid as the start
search (pitch and joints, :class:`hctctrl.sim.task.TaskParams` envelope), now for the
largest *capacity margin* of the task force (its signed distance to the
boundary of F_e [N], :func:`hctctrl.capability.batch.capability_batch`) with
the bias ``h(q) - w_d``:

1. every collision-free grid posture at the vehicle's current position
   (the collision mask is computed once, before the first tick), hovering
   (0 in F_e with the disturbance) preferred;
2. the ``shortlist`` best of them along the rest of the lap
   (``path_points`` reference points; the vehicle is where the posture puts
   the tip on the circle) and along the move itself (``transition_points``
   postures between the current and the new one, each collision-free); the
   score of a candidate is its smallest margin over both;
3. the posture moves only if the best score beats the current posture's by
   ``improvement`` [N]; the null-space target then moves there smoothly over
   ``blend`` seconds (:meth:`hctctrl.sim.controller.MotionForceController.move_posture`).

Besides the schedule (``first``, then every ``every`` seconds), a re-plan is
asked for at once (:meth:`PostureReplanner.request`, at most once every
``blend`` seconds, with ``ReplanParams(on_infeasible=True)``) when the supervisor
(:mod:`hctctrl.sim.supervisor`) finds the allocator's answers infeasible on
most of a window at the set-point it holds: the held posture cannot carry the
requests (on the MuJoCo plant the cable-free vehicle with 4 % less buoyancy
learns a 45 N disturbance along x within 3 s, and its thrusters, at their
limits for heave and pitch, cannot hold x there), and the search, with the
disturbance learnt by then, looks for one that can. It is off by default
until it is measured on the runs it is for and on those it must not change.

Approximation: ``w_d`` is held constant over the grid (a COM or buoyancy
error gives a moment that varies as the cosine of the pitch, a few per cent
over the +-0.35 rad envelope); re-planning again every ``every`` seconds, at
the posture then held, corrects it. The planner reads only the filter's
estimates and the nominal model, never the plant's truth.
"""

from __future__ import annotations

import itertools
import math
import pickle
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hctctrl.capability.batch import capability_batch
from hctctrl.capability.batch_setup import batch_setup
from hctctrl.model.collision import check_collisions
from hctctrl.model.system import HCTSystem
from hctctrl.sim.controller_base import ReplanningController
from hctctrl.sim.disturbance_estimator import DisturbanceEstimator
from hctctrl.sim.task import joint_grid

if TYPE_CHECKING:  # pragma: no cover
    from hctctrl.sim.loop import Loop


#: How many re-planning grids (:meth:`PostureReplanner.on_start`) a process keeps.
GRID_MEMORY = 16
_GRIDS: dict[tuple[object, ...], tuple[np.ndarray, ...]] = {}


@dataclass(frozen=True)
class ReplanParams:
    """When and how the posture is re-planned (module notes) [s, -, N].

    ``first`` is the time of the first re-plan (the filter has had that long
    to learn the disturbance; the default is half a second before the hold
    ends), ``every`` the period of the next ones (``inf``: once), ``blend``
    the duration of a move. ``enabled = False`` keeps the start posture.
    ``on_infeasible`` (off by default: not yet measured in the closed loop)
    re-plans at once, at most once every ``blend`` seconds, when the
    supervisor asks (the allocator's answers infeasible on most of a window:
    module notes).
    """

    enabled: bool = True
    first: float = 1.5
    every: float = 10.0
    blend: float = 4.0
    steps: int = 9
    shortlist: int = 16
    path_points: int = 8
    transition_points: int = 4
    improvement: float = 10.0
    on_infeasible: bool = False


@dataclass(frozen=True)
class ReplanRecord:
    """One re-plan: when, the disturbance used, the scores and the posture chosen.

    Attributes
    ----------
    t : float
        Time of the re-plan [s].
    disturbance : tuple of float
        ``w_d = M a_d`` used [N, N m].
    score_before, score_after : float
        Worst margin of the task force over the rest of the lap [N] at the
        held posture and at the chosen one (equal when it did not move).
    moved : bool
        Whether the posture target moved.
    posture : tuple of float
        Pitch and joint angles held from then on [rad].
    cause : str
        ``scheduled``, or ``infeasible`` (asked for by the supervisor,
        :meth:`PostureReplanner.request`).
    """

    t: float
    disturbance: tuple[float, ...]
    score_before: float
    score_after: float
    moved: bool
    posture: tuple[float, ...]
    cause: str = "scheduled"

    def summary(self) -> dict[str, Any]:
        """JSON-ready record."""
        return {"t_s": self.t, "disturbance": list(self.disturbance),
                "score_before_N": self.score_before, "score_after_N": self.score_after,
                "moved": self.moved, "posture": list(self.posture), "cause": self.cause}


class PostureReplanner:
    """Tick hook: re-plans the null-space posture from the filter's disturbance estimate.

    Parameters
    ----------
    params : ReplanParams
        Timing, grid and hysteresis.
    """

    def __init__(self, params: ReplanParams) -> None:
        self.p = params
        self.plans: list[ReplanRecord] = []
        self._next = math.inf
        self._grid = np.zeros((0, 0))
        self._offsets = np.zeros((0, 2))
        self._free = np.zeros(0, dtype=bool)
        self._active = False
        self._last = -math.inf  # the time of the last re-plan [s]
        #: no re-plan before this tick (:class:`hctctrl.sim.hooks.HookSchedule` skips the calls)
        self.next_tick = 0

    def _set_next_tick(self, dt: float) -> None:
        """The first tick that can re-plan, two ticks early: :meth:`on_tick` decides exactly."""
        nxt = self._next - 1e-12  # on_tick re-plans at k once (k + 1) dt >= nxt
        self.next_tick = (max(0, math.floor(nxt / dt) - 2) if math.isfinite(nxt)
                          else sys.maxsize)

    def on_start(self, loop: Loop) -> None:
        """The grid, the tip offset of each grid posture, the collision mask (once); compile.

        Parameters
        ----------
        loop : Loop
            The running loop.
        """
        self.plans = []
        self._last = -math.inf
        sys_, frame, tp = loop.system, loop.frame, loop.config.task
        active = (self.p.enabled and sys_.planar and isinstance(loop.estimator,
                                                                DisturbanceEstimator))
        self._active = active
        self._next = self.p.first if active else math.inf
        self._set_next_tick(loop.config.dt)
        if not active:
            return
        q = np.array(loop.q0, dtype=float)
        # the grid depends on these only: a campaign's runs (one nominal system, one start
        # posture) build it once per process, not once per run
        key = ((sys_.description, q.tobytes(), tp.pitch_limit, tp.joint_limit, self.p.steps,
                pickle.dumps(frame)) if type(sys_) is HCTSystem else None)
        known = _GRIDS.get(key) if key is not None else None
        if known is None:
            pitches = np.linspace(-tp.pitch_limit, tp.pitch_limit, self.p.steps)
            joints = joint_grid(sys_, tp.joint_limit, self.p.steps)  # within the joint limits
            grid = np.array(list(itertools.product(pitches, *joints)))
            qs = np.tile(q, (len(grid), 1))
            qs[:, frame.searched_attitude] = grid[:, 0]
            qs[:, frame.joints] = grid[:, 1:]
            pos = frame.position
            # tip - vehicle position: independent of where the vehicle is
            offsets = np.array([sys_.end_effector_position(x) for x in qs]) - qs[:, pos]
            free = np.array([check_collisions(sys_, x).free for x in qs])
            known = (grid, offsets, free, qs[:1].copy())
            for a in known:
                a.setflags(write=False)
            if key is not None:
                if len(_GRIDS) >= GRID_MEMORY:
                    del _GRIDS[next(iter(_GRIDS))]  # the oldest
                _GRIDS[key] = known
        self._grid, self._offsets, self._free = (a.copy() for a in known[:3])
        qs = known[3].copy()
        # load the compiled capability kernels now, not in the first re-plan (1.3 s of a
        # 50 s run's ~10 s of wall time otherwise)
        self._margins(loop, qs[:1], np.zeros(sys_.n_q), frame.force_vector(0.0))

    def on_tick(self, loop: Loop, k: int, t: float) -> None:
        """Re-plan when due.

        Parameters
        ----------
        loop : Loop
            The running loop.
        k : int
            Tick index (0 at the first control tick).
        t : float
            Simulated time [s].
        """
        t_next = t + loop.config.dt
        if t_next < self._next - 1e-12:
            return
        self._next = t_next + self.p.every
        self._set_next_tick(loop.config.dt)
        self.replan(loop, t_next)

    def request(self, loop: Loop, t: float) -> ReplanRecord | None:
        """Re-plan now, asked by the supervisor: the held posture cannot carry the requests.

        Done when the re-planner is active and ``on_infeasible``, at most once
        every ``blend`` seconds and not while a posture move is in progress (a
        fault's re-plan, say: it is given its time); the record's ``cause`` is
        ``infeasible``.

        Parameters
        ----------
        loop : Loop
            The running loop.
        t : float
            Simulated time [s].

        Returns
        -------
        ReplanRecord or None
            The re-plan, or None when none was done.
        """
        if not (self._active and self.p.on_infeasible) or t - self._last < self.p.blend - 1e-9:
            return None
        ctrl = loop.controller
        if (isinstance(ctrl, ReplanningController)
                and not np.array_equal(ctrl.posture_goal, ctrl.posture)):
            return None  # a move in progress (a fault's re-plan, say) is given its time
        return self.replan(loop, t, cause="infeasible")

    def on_end(self, loop: Loop) -> None:
        """Nothing to do (:attr:`plans` holds the records).

        Parameters
        ----------
        loop : Loop
            The running loop.
        """

    # ------------------------------------------------------------ the search
    def _configs(self, loop: Loop, postures: np.ndarray, offsets: np.ndarray,
                 tips: np.ndarray) -> np.ndarray:
        """Configurations (len(tips) * len(postures), n_q): each posture, its tip on each point."""
        frame = loop.frame
        n, m = len(postures), len(tips)
        qs = np.tile(np.array(loop.estimator.q, dtype=float), (m * n, 1))
        qs[:, frame.searched_attitude] = np.tile(postures[:, 0], m)
        qs[:, frame.joints] = np.tile(postures[:, 1:], (m, 1))
        qs[:, frame.position] = np.repeat(tips, n, axis=0) - np.tile(offsets, (m, 1))
        return qs

    def _margins(self, loop: Loop, qs: np.ndarray, w_d: np.ndarray, force: np.ndarray
                 ) -> np.ndarray:
        """Margin of ``force`` in F_e at ``qs`` with the bias ``h - w_d`` [N] (-inf: none)."""
        su = batch_setup(loop.system, qs)
        su.h[:] -= w_d
        cap = capability_batch(loop.system, qs, loop.frame.s, task_force=force,
                               available=loop.allocator.available, setup=su)
        return np.where(np.isfinite(cap.margin), cap.margin, -np.inf)

    def replan(self, loop: Loop, t: float, cause: str = "scheduled") -> ReplanRecord:
        """Search the grid for the largest worst-case margin and move the posture there.

        Parameters
        ----------
        loop : Loop
            The running loop.
        t : float
            Simulated time [s].
        cause : str, optional
            Why (the record's ``cause``).
        """
        p, frame, ctrl, est = self.p, loop.frame, loop.controller, loop.estimator
        if not isinstance(est, DisturbanceEstimator):  # pragma: no cover - on_start checks
            raise TypeError("PostureReplanner needs a DisturbanceEstimator")
        if not isinstance(ctrl, ReplanningController):  # pragma: no cover - the loop checks
            raise TypeError("PostureReplanner needs a ReplanningController")
        w_d = ctrl.mm @ est.disturbance
        force = frame.force_vector(float(ctrl.force))
        q_est = np.array(est.q, dtype=float)
        pos = q_est[frame.position]
        current = np.r_[ctrl.posture[frame.searched_attitude], ctrl.posture[frame.joints]]
        cur_q = q_est.copy()
        cur_q[frame.searched_attitude] = current[0]
        cur_q[frame.joints] = current[1:]
        cur_off = loop.system.end_effector_position(cur_q) - cur_q[frame.position]
        tip_now = pos + cur_off
        # 1. every collision-free posture at the current tip position
        idx = np.nonzero(self._free)[0]
        here = self._configs(loop, self._grid[idx], self._offsets[idx], tip_now[None, :])
        m_task = self._margins(loop, here, w_d, force)
        m_hover = self._margins(loop, here, w_d, np.zeros_like(force))
        key = np.where(m_hover >= 0.0, m_task, m_task - 1e6)  # hovering first
        order = np.argsort(-key)[: p.shortlist]
        short = idx[order]
        # 2. along the rest of the lap and along the move
        task = loop.task
        times = t + np.linspace(0.0, task.p.period, p.path_points, endpoint=False)
        tips = np.array([np.array(task.reference(float(s))[0]) for s in times])
        task.reference(t)  # leave the task's cache at the loop's time
        cand = np.vstack([current[None, :], self._grid[short]])
        cand_off = np.vstack([cur_off[None, :], self._offsets[short]])
        along = self._margins(loop, self._configs(loop, cand, cand_off, tips), w_d, force)
        score = along.reshape(p.path_points, len(cand)).min(axis=0)
        for j in range(1, p.transition_points + 1):
            frac = j / (p.transition_points + 1)
            mid = current[None, :] + frac * (self._grid[short] - current[None, :])
            mid_q = self._configs(loop, mid, np.zeros((len(mid), 2)), np.zeros((1, 2)))
            mid_off = np.array([loop.system.end_effector_position(x) for x in mid_q])
            mid_q[:, frame.position] = tip_now[None, :] - mid_off
            ok = np.array([check_collisions(loop.system, x).free for x in mid_q])
            m_mid = np.where(ok, self._margins(loop, mid_q, w_d, force), -np.inf)
            score[1:] = np.minimum(score[1:], m_mid)
        best = int(np.argmax(score))
        moved = best > 0 and score[best] > score[0] + p.improvement
        goal = cand[best] if moved else current
        if moved:
            target = np.array(ctrl.posture, dtype=float)
            target[frame.searched_attitude] = goal[0]
            target[frame.joints] = goal[1:]
            ctrl.move_posture(target, p.blend, loop.config.dt)
        rec = ReplanRecord(t, tuple(float(v) for v in w_d), float(score[0]),
                           float(score[best] if moved else score[0]), bool(moved),
                           tuple(float(v) for v in goal), cause)
        self._last = t
        self.plans.append(rec)
        return rec
