"""Actuator faults in the loop: ``NAME@T[:DELAY]`` breaks an actuator, the controller may learn it.

:class:`FaultHook` (a :class:`hctctrl.sim.hooks.TickHook`): at time ``T`` the named
actuator stops delivering force (the plant sees 0 from then on, whatever is
commanded: a cut cable, a dead thruster or joint motor). After ``DELAY``
seconds the controller is told, as a real one would be by its fault
detection: ``Allocator.set_available`` removes the actuator, the posture is
searched again on the reduced actuator set (:func:`hctctrl.sim.task.search_posture`)
and, where the task force no longer fits, the force set-point is lowered to
90 % of the new alpha_M. Without a delay (``NAME@T``) the controller is never
told: the run shows how far the rest of the loop copes (degraded, flagged).
The hook's :attr:`FaultHook.reports` go to the summary's ``faults`` section:
when, what, capability before and after, force set-point and delivered.
"Before" is alpha_M along s at the configuration the controller estimates
when the actuator breaks (the posture then, which the posture re-planner
may have moved away from the start posture, and the actuators the
controller still believes available); "after" is the re-planned posture's.

The new posture is held at once (:meth:`MotionForceController.set_posture`):
a posture move of the re-planner (:mod:`hctctrl.sim.posture_replan`) still in
progress was chosen for the actuators before the fault, so it is cancelled,
and the report says so (``posture_move_cancelled`` and the goal it had,
``cancelled_move_goal``); the re-planner's next re-plans search on the
reduced actuator set.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hctctrl.capability import end_effector_force_set
from hctctrl.exceptions import ConfigurationError, SimulationError
from hctctrl.sim.controller_base import ReplanningController
from hctctrl.sim.supervisor import SupervisedController
from hctctrl.sim.task import search_posture

if TYPE_CHECKING:  # pragma: no cover
    from hctctrl.sim.actuators.base import ActuatorModel
    from hctctrl.sim.loop import Loop
    from hctctrl.sim.plants.base import PlantState

_SPEC = re.compile(r"^(?P<name>[A-Za-z0-9_.-]+)@(?P<t>[^:]+)(?::(?P<delay>.+))?$")


@dataclass(frozen=True)
class FaultSpec:
    """Actuator ``name`` breaks at ``time`` [s]; told after ``delay`` [s] (None: never)."""

    name: str
    time: float
    delay: float | None = None

    @classmethod
    def parse(cls, text: str, label: str = "fault") -> FaultSpec:
        """``NAME@T`` or ``NAME@T:DELAY`` (seconds), e.g. ``cable_1@20:0.05``.

        ``label`` is how a message names the value: ``fault`` (the default), or
        the option the user typed (``--fault`` from the command line).

        Parameters
        ----------
        text : str
            ``NAME@T`` or ``NAME@T:DELAY`` [s].
        label : str, optional
            How a message names the value (``fault``, or the option typed).
        """
        m = _SPEC.match(text.strip())
        if m is None:
            raise ConfigurationError(f"{label} {text!r}: write NAME@T or NAME@T:DELAY, e.g. "
                                     "cable_1@20:0.05")
        try:
            t = float(m["t"])
            delay = None if m["delay"] is None else float(m["delay"])
        except ValueError:
            raise ConfigurationError(f"{label} {text!r}: T and DELAY must be numbers of "
                                     "seconds, e.g. thruster_3@30:0.05") from None
        if not (math.isfinite(t) and t >= 0) or (delay is not None
                                                 and not (math.isfinite(delay) and delay >= 0)):
            raise ConfigurationError(f"{label} {text!r}: T and DELAY must be finite and >= 0 "
                                     "[s]")
        return cls(m["name"], t, delay)


class _Broken:
    """An actuator model whose entries ``dead`` deliver 0 (wraps the bank's model)."""

    def __init__(self, model: ActuatorModel, dead: np.ndarray) -> None:
        self.model, self.dead = model, dead

    def reset(self, applied0: np.ndarray) -> np.ndarray:
        out = self.model.reset(applied0)
        out[self.dead] = 0.0
        return out

    def step(self, command: np.ndarray, dt: float, state: PlantState) -> np.ndarray:
        out = self.model.step(command, dt, state)
        out[self.dead] = 0.0
        return out


def _setpoint(loop: Loop) -> float:
    """The force set-point [N]: the controller's, or the task's for a controller without one."""
    ctrl = loop.controller
    return float(ctrl.force if isinstance(ctrl, ReplanningController)
                 else loop.config.contact.force)


def tell_allocator(loop: Loop, lost: list[int]) -> dict[str, Any]:
    """Tell the allocator that actuators ``lost`` (indices in f_a) are gone, and re-plan.

    ``Allocator.set_available`` drops them (with the ones it already lacks), the
    posture is searched again on the reduced set from the controller's estimate
    and, where the task force no longer fits, the force set-point is lowered to
    90 % of the new alpha_M (zero when nothing fits); a supervised controller
    (:class:`hctctrl.sim.supervisor.SupervisedController`) re-assesses at once
    instead, with its own estimate on the reduced set (the set-point drops to what
    fits at once), and its posture target moves to the new posture over
    ``SimConfig.replan.blend`` seconds instead of jumping there. Used by :class:`FaultHook`
    when the delay of a reported fault has passed and by the loop's own fault
    detection (:mod:`hctctrl.sim.fault_detection`).

    Parameters
    ----------
    loop : Loop
        The running loop.
    lost : list of int
        Indices of the lost actuators in f_a order.

    Returns
    -------
    dict
        The fault report's "after" fields.
    """
    mask = np.array(loop.allocator.available, dtype=bool)
    mask[lost] = False
    loop.allocator.set_available(mask)
    ctrl = loop.controller
    if not isinstance(ctrl, ReplanningController):  # a user's controller: no re-plan
        return {"posture_status": "not re-planned: the controller has no set-point interface"}
    q_start = np.array(loop.estimator.q, dtype=float)  # the controller's knowledge only
    found = search_posture(loop.system, q_start, float(ctrl.force), loop.config.task,
                           frame=loop.frame, available=mask)
    frame = loop.frame
    target = np.array(ctrl.posture, dtype=float)
    target[frame.joints] = found.q[frame.joints]
    target[frame.searched_attitude] = found.q[frame.searched_attitude]
    goal = ctrl.posture_goal  # where a re-plan move in progress was going
    force = float(ctrl.force)
    if isinstance(ctrl, SupervisedController):
        # the supervisor's estimate decides, at once, on the reduced set (on the face of a
        # degenerate F_q, where the search finds every posture flat); the posture moves
        # there smoothly (a jump of the arm's target swings the vehicle while the task
        # force still presses on it), the move replacing one in progress
        force = ctrl.reassess(q_start, [loop.system.actuator_names[i] for i in lost])
        cancelled = bool(np.any(goal != ctrl.posture))
        ctrl.move_posture(target, loop.config.replan.blend, loop.config.dt)
    else:
        cancelled = ctrl.set_posture(target)  # the move would overwrite the target otherwise
        if not found.contains_force:
            force = max(0.0, 0.9 * found.alpha_max) if math.isfinite(found.alpha_max) else 0.0
            ctrl.set_force(force)
            if hasattr(loop.estimator, "f_d"):  # the disturbance filter's contact term
                loop.estimator.f_d = force
    return {"alpha_max_after_N": found.alpha_max, "posture_after": found.q.tolist(),
            "posture_status": found.status, "force_setpoint_after_N": force,
            "posture_flat_points": found.rejected_flat,
            "posture_move_cancelled": cancelled,
            "cancelled_move_goal": (np.r_[goal[frame.searched_attitude],
                                          goal[frame.joints]].tolist()
                                    if cancelled else [])}


class FaultHook:
    """Breaks actuators at their times and tells the controller after the delays.

    Parameters
    ----------
    faults : sequence of FaultSpec
        The faults of the run.
    """

    def __init__(self, faults: list[FaultSpec]) -> None:
        self.faults = list(faults)
        self.reports: list[dict[str, Any]] = []
        self._broken: set[int] = set()
        self._told: set[int] = set()

    def on_start(self, loop: Loop) -> None:
        """Check the names against the system's actuators.

        Parameters
        ----------
        loop : Loop
            The running loop.
        """
        names = list(loop.system.actuator_names)
        for f in self.faults:
            if f.name not in names:
                raise SimulationError(f"fault {f.name!r}: no such actuator in "
                                      f"{loop.system.name!r}; use one of {names}")
        self._index = [names.index(f.name) for f in self.faults]
        self.next_tick = self._next_due(loop.config.dt)

    def _next_due(self, dt: float) -> int:
        """A tick at or before the first at which :meth:`on_tick` breaks or tells something.

        :class:`hctctrl.sim.hooks.HookSchedule` skips the ticks before it (on_tick
        does nothing there); two ticks early, whatever the rounding of ``t + dt``.
        """
        due = [f.time if i not in self._broken else f.time + (f.delay or 0.0)
               for i, f in enumerate(self.faults)
               if i not in self._broken or (f.delay is not None and i not in self._told)]
        return max(0, math.floor(min(due) / dt) - 2) if due else 2**62

    def _break(self, loop: Loop, i: int) -> None:
        idx = self._index[i]
        bank = loop.actuators
        for n, (sl, model) in enumerate(bank.parts):
            if sl.start <= idx < sl.stop:
                if not isinstance(model, _Broken):
                    model = _Broken(model, np.zeros(sl.stop - sl.start, dtype=bool))
                    bank.parts[n] = (sl, model)
                model.dead[idx - sl.start] = True
        self._broken.add(i)
        f = self.faults[i]
        # the capability the controller believes it has now: its estimate of the
        # configuration (the posture of this moment, not the start's) and the actuators
        # it has not been told are lost
        q_now = np.array(loop.estimator.q, dtype=float)
        fe = end_effector_force_set(loop.system, q_now, available=loop.allocator.available)
        self.reports.append({"actuator": f.name, "broken_at_s": f.time,
                             # set when the controller is told (never, if the run ends first)
                             "told_at_s": None,
                             "tell_due_s": None if f.delay is None else f.time + f.delay,
                             "alpha_max_before_N": float(fe.ray_range(loop.frame.s)[1]),
                             "posture_before": q_now.tolist(),
                             "force_setpoint_before_N": _setpoint(loop)})

    def _tell(self, loop: Loop, i: int) -> None:
        self._told.add(i)
        rep = next(r for r in self.reports if r["actuator"] == self.faults[i].name)
        if rep["told_at_s"] is None:
            rep["told_at_s"] = rep["tell_due_s"]
        if not loop.allocator.available[self._index[i]]:
            return  # the loop's own fault detection told the allocator first
        rep.update(tell_allocator(loop, [self._index[i]]))

    def on_tick(self, loop: Loop, k: int, t: float) -> None:
        """Break what is due, tell what is due.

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
        for i, f in enumerate(self.faults):
            if i not in self._broken and t_next >= f.time - 1e-12:
                self._break(loop, i)
            if (f.delay is not None and i in self._broken and i not in self._told
                    and t_next >= f.time + f.delay - 1e-12):
                self._tell(loop, i)
        self.next_tick = max(k + 1, self._next_due(loop.config.dt))

    def on_end(self, loop: Loop) -> None:
        """Complete the reports (the loop adds the force delivered after each fault).

        Parameters
        ----------
        loop : Loop
            The running loop.
        """
        for rep in self.reports:
            rep["told"] = rep["told_at_s"] is not None
            rep.setdefault("told_by", "report" if rep["told"] else None)
            rep.setdefault("alpha_max_after_N", None)
            rep.setdefault("force_setpoint_after_N", rep["force_setpoint_before_N"])
            rep.setdefault("posture_move_cancelled", False)
            rep.setdefault("cancelled_move_goal", [])
