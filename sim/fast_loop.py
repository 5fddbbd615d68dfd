"""The loop's compiled path: the built-in planar loop in one numba call per chunk of ticks.

:meth:`hctctrl.sim.loop.Loop.run` asks :func:`fast_plan` whether the run's
components are the built-in ones the compiled ticks reproduce
(:mod:`hctctrl.sim.fast_kernel`): the lightweight plant with its compiled RK4
step (the nominal or the perturbed truth, its slowly varying water current
too), the actuator bank of first-order lags or of the real thruster, winch and
joint models (:mod:`hctctrl.sim.fast_actuators`; the truth's thruster gains,
broken actuators too, :class:`hctctrl.sim.faults.FaultHook`'s),
the ideal planar sensors fused by the state estimator, the motion-force
controller, the dualnewton allocator's compiled tick, the load-cell monitor
and the divergence guard; every other hook must say when it runs
(``next_tick``, :class:`hctctrl.sim.hooks.HookSchedule`). When they are,
:func:`run_fast` runs the ticks in chunks of :data:`CHUNK`, and Python only
between two chunks (the task reference of the chunk, the progress call) and
at the ticks that need it, with the components brought up to date first
(:func:`write_back`) and the records rebuilt after:

- a hook's tick (a fault that breaks or is told, a posture re-plan);
- an allocation the compiled tick does not certify: ``Allocator.allocate``
  takes its general path (pre-check, fallbacks, the infeasible modes) and the
  controller observes it, as in the reference loop, then the compiled tick
  finishes the tick (:func:`hctctrl.sim.fast_kernel.finish_tick`);
- a cable a load cell finds lost (the allocator told, the posture re-planned);
- the divergence guard's limits (the guard raises, as in the reference).

The log is the reference loop's: bit for bit, except ``alloc_time``, a clock
reading either way (here the compiled allocator tick alone, timed by the
CPU's cycle counter and scaled to seconds by the wall clock over each
chunk). When a component stops being one the compiled ticks reproduce (a
hook's change), the reference loop goes on from the next tick; a model error
inside the compiled ticks (a cable of zero length, a mass matrix not positive
definite) before any Python ran reruns the run on the reference loop from its
start (the generators rewound). The summary's ``loop`` says which loop ran and
why (``{"path": "fast" | "reference" | "fast, then reference", "reason": ...}``).
``SimConfig(loop="reference")`` always runs the reference loop.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hctctrl.exceptions import AllocationError, ModelError, SimulationError

#: Ticks per compiled call (Python between two: the reference rows, progress).
CHUNK = 1000


@dataclass
class FastPlan:
    """What :func:`run_fast` needs: the records, the generators, the hooks.

    Attributes
    ----------
    model : FastModel
        The run's constants.
    data : FastData
        Copies of the components' state.
    rngs : list of numpy.random.Generator
        Pose, encoders, force sensors' and the load cells' generators.
    states : list
        Their bit generators' states before the run (to rewind them).
    monitor : object or None
        The load-cell monitor hook, if any.
    hooks : list
        Every hook of the run, in order.
    python_hooks : list
        The hooks that run in Python (all but the monitor and the guard).
    synced : int
        The allocator's compiled ticks not yet counted in ``Allocator.ticks``.
    """

    model: Any
    data: Any
    rngs: list[np.random.Generator]
    states: list[Any]
    monitor: Any
    hooks: list[Any] = field(default_factory=list)
    python_hooks: list[Any] = field(default_factory=list)
    synced: int = 0


@dataclass
class FastRun:
    """What :func:`run_fast` did.

    Attributes
    ----------
    n_done : int
        Ticks done (and logged).
    error : SimulationError or None
        What ended the run early (as the reference loop records it).
    reason : str
        Why the reference loop must go on ('' when the compiled ticks ran the run).
    resume : int
        The tick the reference loop goes on from (0: the whole run again).
    progress : callable or None
        The progress callable for the reference loop (skipping ticks reported).
    """

    n_done: int
    error: SimulationError | None
    reason: str
    resume: int
    progress: Callable[[int], Any] | None


def fast_plan(loop: Any, hooks: Sequence[Any]) -> FastPlan | str:
    """The plan of the compiled ticks for ``loop``, or why the reference loop runs.

    Parameters
    ----------
    loop : Loop
        A built loop whose hooks' ``on_start`` ran.
    hooks : sequence of TickHook
        Every hook of the run.
    """
    from hctctrl.sim import fast_kernel
    from hctctrl.sim.fast_model import FastLog, build_fast
    from hctctrl.sim.fault_detection import CableMonitor
    from hctctrl.sim.hooks import DivergenceGuard

    if loop.config.loop == "reference":
        return "SimConfig.loop = 'reference'"
    built = build_fast(loop, list(hooks))
    if isinstance(built, str):
        return built
    model, data = built
    # compile (or load from numba's cache) the ticks now, not on the loop's clock: no tick
    log = FastLog(**{name: loop.log.channels[name] for name in FastLog._fields})
    rng = np.random.default_rng(0)
    fast_kernel.run_ticks(model, data, log, np.zeros((0, 3, 2)), np.zeros((0, 2)), 0, 0, -1, rng,
                          rng, rng, rng)
    monitors = [h for h in hooks if type(h) is CableMonitor]
    monitor = monitors[0] if monitors else None
    cells = monitor._rng if monitor is not None else np.random.default_rng(0)
    rngs = [*loop.sensor_rngs, cells]
    python = [h for h in hooks if type(h) not in (CableMonitor, DivergenceGuard)]
    return FastPlan(model, data, rngs, [r.bit_generator.state for r in rngs], monitor,
                    list(hooks), python)


def _skipping(progress: Callable[[int], Any] | None, done: int
              ) -> Callable[[int], Any] | None:
    """``progress`` that swallows the first ``done`` ticks (already reported)."""
    if progress is None or done == 0:
        return progress
    left = [done]

    def call(n: int) -> Any:
        take = min(n, left[0])
        left[0] -= take
        if n > take:
            return progress(n - take)
        return None

    return call


def _hook_tick(plan: FastPlan, k: int) -> float:
    """The first tick ``>= k`` at which a Python hook runs (inf: none)."""
    due = [h.next_tick for h in plan.python_hooks]
    return max(k, min(due)) if due else math.inf


class _Stop(Exception):
    """The reference loop goes on from ``resume`` (the components are up to date)."""

    def __init__(self, reason: str, resume: int) -> None:
        super().__init__(reason)
        self.reason, self.resume = reason, resume


def _allocate_in_python(loop: Any, plan: FastPlan, k: int, log: Any) -> tuple[int, bool]:
    """Tick ``k``'s allocation by ``Allocator.allocate`` and the controller's ``observe``.

    The compiled ticks left the tick after the controller's f_q (the data hold
    the estimate, f_q, the commanded acceleration, the integral if feasible).
    Returns the log's status code and the feasibility.
    """
    from hctctrl.sim._inverse import inverse
    from hctctrl.sim.loop import STATUS_CODES, _runaway_request

    d, alloc, ctrl = plan.data, loop.allocator, loop.controller
    nq = loop.system.n_q
    alloc._y[:] = d.alloc_data.y  # the warm start before this tick
    alloc.f_prev = d.f_prev.copy()
    alloc.ticks += plan.synced
    plan.synced = 0
    q_est, f_q = d.x[:nq], d.f_q.copy()
    try:
        res = alloc.allocate(q_est, f_q)
    except AllocationError as exc:
        _runaway_request(q_est, f_q, k * loop.config.dt, exc)
        raise
    # the controller's observe() with what its step() left (the same numbers)
    ctrl._qdd, ctrl._f_q = d.qdd.copy(), f_q
    ctrl._integral_next, ctrl.integral = float(d.integral_next[0]), float(d.integral[0])
    ctrl._m_inv_filter = inverse(d.ctrl_mm)
    ctrl.observe(res)
    d.integral[0] = ctrl.integral
    d.last_acc[:] = ctrl.last_acc
    d.f_a[:] = res.f_a
    d.achieved[:] = res.achieved
    d.f_prev[:] = alloc.f_prev
    d.alloc_data.y[:] = alloc._y
    log.alloc_time[k] = res.solve_time
    loop.f_q, loop.allocation = f_q, res
    return STATUS_CODES[res.status], bool(res.feasible)


def _python_end_of_tick(loop: Any, plan: FastPlan, k: int, detection: bool) -> None:
    """The end of tick ``k`` in Python: the load cells' detection, the hooks due, the guard.

    The components are brought up to date first and the records rebuilt
    after; raises :class:`_Stop` when they are no longer compiled ones.
    """
    from hctctrl.sim.fast_model import build_fast

    write_back(loop, plan, k + 1)
    loop.f_q = plan.data.f_q.copy()
    t = k * loop.config.dt
    if detection and plan.monitor is not None:
        plan.monitor.declare(loop, t, plan.data.cell_reading)
    for h in [h for h in plan.python_hooks if h.next_tick <= k]:
        h.on_tick(loop, k, t)
    loop.guard.on_tick(loop, k, t)
    built = build_fast(loop, plan.hooks, k + 1)
    if isinstance(built, str):
        raise _Stop(f"after tick {k} {built}; the reference loop went on", k + 1)
    plan.model, plan.data = built


def run_fast(loop: Any, channels: dict[str, np.ndarray], plan: FastPlan,
             progress: Callable[[int], Any] | None) -> FastRun:
    """Run the ticks on the compiled path (module notes).

    Parameters
    ----------
    loop : Loop
        The loop.
    channels : dict of numpy.ndarray
        The log's channels by name.
    plan : FastPlan
        From :func:`fast_plan`.
    progress : callable, optional
        ``progress(ticks)``, called every 1000 ticks.
    """
    from hctctrl.sim import fast_kernel as fk
    from hctctrl.sim.fast_model import FastLog, water_rows

    log = FastLog(**{name: channels[name] for name in FastLog._fields})
    n, dt, task = loop.n_ticks, loop.config.dt, loop.task
    pose, enc, force, cells = plan.rngs
    done = reported = logged = 0
    python_ran = False
    try:
        while done < n:
            k1 = min(n, done + CHUNK)
            ref = np.stack([task.reference(k * dt) for k in range(done, k1)])
            hook = _hook_tick(plan, done)
            k_hook = int(hook) if hook < k1 else -1
            wall0, c0 = time.perf_counter(), fk.cycles()
            water = water_rows(loop, done, k1)
            ticks, event = fk.run_ticks(plan.model, plan.data, log, ref, water, done, k1, k_hook,
                                        pose, enc, force, cells)
            wall, c = time.perf_counter() - wall0, fk.cycles() - c0
            ticks, event = int(ticks), int(event)
            log.alloc_time[done: done + ticks] *= wall / c if c > 0 else 0.0  # [s]
            plan.synced += ticks
            k = done + ticks - 1  # the last tick done
            logged = k + 1
            if event == fk.ALLOCATION:  # tick k + 1 stopped before its allocation
                k += 1
                python_ran = True
                status, feasible = _allocate_in_python(loop, plan, k, log)
                logged = k + 1
                event = int(fk.finish_tick(plan.model, plan.data, log, ref[k - done], k, status,
                                           feasible, cells, False))
                if event == fk.NONE:
                    event = fk.HOOK  # the rest of the tick in Python, then new records
            if event == fk.MODEL:
                if python_ran:
                    raise ModelError(f"the plant's model failed at tick {k} (a cable of zero "
                                     "length or a mass matrix not positive definite)")
                for rng, state in zip(plan.rngs, plan.states):
                    rng.bit_generator.state = state
                return FastRun(k + 1, None, f"the compiled ticks stopped at tick {k}: a model "
                               "error; the reference loop ran the run", 0,
                               _skipping(progress, reported))
            if event in (fk.HOOK, fk.DETECTION, fk.DIVERGED):
                python_ran = True
                _python_end_of_tick(loop, plan, k, event == fk.DETECTION)
            done = k + 1
            while progress is not None and reported + 1000 <= done:
                progress(1000)
                reported += 1000
    except SimulationError as exc:  # a hook, the guard or a runaway request ended the run
        return FastRun(logged, exc, "", -1, progress)
    except _Stop as stop:
        return FastRun(stop.resume, None, stop.reason, stop.resume, progress)
    write_back(loop, plan, n)
    if n:
        loop.f_q = channels["f_q_desired"][n - 1].copy()
    return FastRun(n, None, "", -1, progress)


def write_back(loop: Any, plan: FastPlan, k: int) -> None:
    """Put the compiled ticks' state at the end of tick ``k - 1`` into the loop's components.

    Parameters
    ----------
    loop : Loop
        The loop.
    plan : FastPlan
        Its plan (the data hold the state).
    k : int
        Ticks done.
    """
    from hctctrl.sim.fast_actuators import write_bank

    d = plan.data
    plant = loop.plant
    plant.q, plant.qd = d.q.copy(), d.qd.copy()
    plant._steps = k
    plant.t = plant._t0 + plant._steps * loop.config.dt
    plant._cache = plant._state = None
    if plan.model.water:  # the water the plant's last step left in its evaluator
        plant.ev.current = (plant.current_schedule(plant.t) if plant.current_schedule is not None
                            else tuple(d.current))
    write_bank(loop.actuators, plan.model.bank, d.bank, d.applied)
    kf = loop.estimator.kf
    kf.x, kf.P = d.x.copy(), d.p.copy()
    ctrl = loop.controller
    ctrl.mm, ctrl.nonlin = d.ctrl_mm.copy(), d.ctrl_n.copy()
    ctrl.last_acc, ctrl.integral, ctrl.ticks = d.last_acc.copy(), float(d.integral[0]), int(
        d.counters[0])
    alloc = loop.allocator
    alloc._y[:] = d.alloc_data.y  # the warm start the next allocate() continues from
    alloc.f_prev = d.f_prev.copy()
    alloc.ticks += plan.synced
    plan.synced = 0
    if plan.monitor is not None:
        plan.monitor._low = d.cell_low.copy()
