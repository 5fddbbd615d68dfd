"""The loop's compiled path: the built-in planar loop in one numba call per chunk of ticks.

:meth:`hctctrl.sim.loop.Loop.run` asks :func:`fast_plan` whether the run's
components are the built-in ones the compiled ticks reproduce
(:mod:`hctctrl.sim.fast_kernel`): the lightweight plant with its compiled RK4
step, first-order lags, the ideal planar sensors fused by the state
estimator, the motion-force controller, the dualnewton allocator's compiled
tick, the load-cell monitor and the divergence guard, and no other hook
awake during the ticks (a hook whose ``next_tick`` is past the run's end
sleeps through it). When they are, :func:`run_fast` runs the ticks in chunks
of :data:`CHUNK` (Python in between: the task reference of the chunk, the
progress call) and writes the same log as the reference loop: bit for bit,
except ``alloc_time``, a clock reading either way: here the compiled
allocator tick alone, timed by the CPU's cycle counter and scaled to seconds
by the wall clock over each chunk (the reference times the whole
``Allocator.allocate`` call, its Python included).

Otherwise, and when the compiled ticks meet what they do not handle (an
allocation the compiled tick does not certify, a cable found lost by a load
cell, a divergence, a model error), the reference loop runs the whole run
from its start (the fast path works on copies of the components' state and
the generators are rewound), so the log is the reference loop's. The
summary's ``loop`` says which ran and why (``{"path": "fast" | "reference",
"reason": ...}``). ``SimConfig(loop="reference")`` always runs the reference.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: Ticks per compiled call (Python between two: the reference rows, progress).
CHUNK = 1000

#: What the kernel's events mean, for the summary's reason.
EVENTS = {1: "an allocation the compiled tick did not certify (the general path is Python)",
          2: "a model error (a cable of zero length or a mass matrix not positive definite)",
          3: "a load cell found a cable lost (the allocator must be told)",
          4: "the divergence guard stopped the run"}


@dataclass
class FastPlan:
    """What :func:`run_fast` needs: the records, the generators, the hooks' own state.

    Attributes
    ----------
    model : FastModel
        The run's constants.
    data : FastData
        Copies of the components' state.
    rngs : list of numpy.random.Generator
        Pose, encoders, force sensors' and the load cells' generators.
    states : list of dict
        Their bit generators' states before the run (to rewind them).
    monitor : object or None
        The load-cell monitor hook, if any.
    """

    model: Any
    data: Any
    rngs: list[np.random.Generator]
    states: list[Any]
    monitor: Any


def fast_plan(loop: Any, hooks: Sequence[Any]) -> FastPlan | str:
    """The plan of the compiled ticks for ``loop``, or why the reference loop runs.

    Parameters
    ----------
    loop : Loop
        A built loop whose hooks' ``on_start`` ran.
    hooks : sequence of TickHook
        Every hook of the run.
    """
    from hctctrl.sim.fast_model import build_fast
    from hctctrl.sim.fault_detection import CableMonitor

    if loop.config.loop == "reference":
        return "SimConfig.loop = 'reference'"
    built = build_fast(loop, list(hooks))
    if isinstance(built, str):
        return built
    model, data = built
    from hctctrl.sim import fast_kernel
    from hctctrl.sim.fast_model import FastLog

    # compile (or load from numba's cache) the ticks now, not on the loop's clock: no tick
    log = FastLog(**{name: loop.log.channels[name] for name in FastLog._fields})
    rng = np.random.default_rng(0)
    fast_kernel.run_ticks(model, data, log, np.zeros((0, 3, 2)), 0, 0, rng, rng, rng, rng)
    monitors = [h for h in hooks if type(h) is CableMonitor]
    monitor = monitors[0] if monitors else None
    cells = monitor._rng if monitor is not None else np.random.default_rng(0)
    rngs = [*loop.sensor_rngs, cells]
    return FastPlan(model, data, rngs, [r.bit_generator.state for r in rngs], monitor)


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


def run_fast(loop: Any, channels: dict[str, np.ndarray], plan: FastPlan,
             progress: Callable[[int], Any] | None
             ) -> tuple[int, str, Callable[[int], Any] | None]:
    """The compiled ticks: ``(ticks done, why the reference must run or '', progress)``.

    On a complete run the final state is written back into the components
    (:func:`write_back`). Otherwise the generators are rewound and the
    returned progress callable skips the ticks already reported.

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
    import time

    from hctctrl.sim import fast_kernel
    from hctctrl.sim.fast_model import FastLog

    log = FastLog(**{name: channels[name] for name in FastLog._fields})
    n, dt, task = loop.n_ticks, loop.config.dt, loop.task
    pose, enc, force, cells = plan.rngs
    done = 0
    reported = 0
    while done < n:
        k1 = min(n, done + CHUNK)
        ref = np.stack([task.reference(k * dt) for k in range(done, k1)])
        wall0, c0 = time.perf_counter(), fast_kernel.cycles()
        ticks, event = fast_kernel.run_ticks(plan.model, plan.data, log, ref, done, k1, pose,
                                             enc, force, cells)
        wall, c = time.perf_counter() - wall0, fast_kernel.cycles() - c0
        log.alloc_time[done: done + int(ticks)] *= wall / c if c > 0 else 0.0  # [s]
        done += int(ticks)
        if event:
            for rng, state in zip(plan.rngs, plan.states):
                rng.bit_generator.state = state
            return done, (f"the compiled ticks stopped at tick {done}: {EVENTS[int(event)]}; "
                          "the reference loop ran the run"), _skipping(progress, reported)
        if progress is not None and k1 % 1000 == 0:
            progress(k1 - reported)
            reported = k1
    write_back(loop, plan)
    if n:
        loop.f_q = channels["f_q_desired"][n - 1].copy()
    return done, "", progress


def write_back(loop: Any, plan: FastPlan) -> None:
    """Put the compiled run's final state into the loop's components.

    Parameters
    ----------
    loop : Loop
        The loop that ran.
    plan : FastPlan
        Its plan (the data hold the final state).
    """
    d, n = plan.data, loop.n_ticks
    plant = loop.plant
    plant.q, plant.qd = d.q.copy(), d.qd.copy()
    plant._steps = plant._steps + n
    plant.t = plant._t0 + plant._steps * loop.config.dt
    plant._cache = plant._state = None
    bank = loop.actuators
    bank.applied[:] = d.applied
    for sl, lag in bank.parts:
        lag.f = d.applied[sl].copy()
    kf = loop.estimator.kf
    kf.x, kf.P = d.x.copy(), d.p.copy()
    ctrl = loop.controller
    ctrl.mm, ctrl.nonlin = d.ctrl_mm.copy(), d.ctrl_n.copy()
    ctrl.last_acc, ctrl.integral, ctrl.ticks = d.last_acc.copy(), float(d.integral[0]), int(
        d.counters[0])
    alloc = loop.allocator
    alloc._y[:] = d.alloc_data.y  # the warm start the next allocate() continues from
    alloc.f_prev = d.f_prev.copy()
    alloc.ticks += n
    if plan.monitor is not None:
        plan.monitor._low = d.cell_low.copy()
