"""Real-time factor of the closed loop, reference and compiled, and where a tick's time goes.

Run: ``python -m benchmarks.closed_loop [--duration S] [--repeat N]``. Each run
is ``hctctrl.sim.loop.build`` (posture search, kernels loaded) then ``Loop.run`` on
the HCT system at 1 kHz for ``--duration`` simulated seconds, once on the
reference loop (``SimConfig(loop="reference")``) and once with the loop's own
choice (``loop="auto"``: the compiled ticks of :mod:`hctctrl.sim.fast_loop`
when they cover the components, else the reference loop again, the reason in
the table). Four cases:

- ``paper_planar``, the loop ``hctctrl simulate`` and ``hctctrl campaign`` run by
  default: the honest models (perturbed truth, real actuators, navigation
  sensors with the disturbance filter, :data:`hctctrl.sim.config.HONEST_MODELS`)
  with the supervisor (:mod:`hctctrl.sim.supervisor`), on the lightweight plant;
- the same honest models without the supervisor;
- ``paper_planar``, the idealised loop (``SimConfig()``'s models: nominal
  truth, lags, ideal sensors), the one the compiled ticks cover today;
- ``spatial_example`` with the spatial components (nominal truth, lags, ideal
  sensors: the spatial example's loop);
- ``paper_planar`` on the MuJoCo plant with the honest models (the
  ``[mujoco]`` extra; the row says so when it is missing).

The runs are interleaved (every case and loop, then again) so that they see
the same machine load.

What is timed is ``Loop.run``'s tick loop, the number ``hctctrl simulate``
prints: every tick's plant step, actuator models, sensors, Kalman filter,
controller, allocator, log writes and hooks (the divergence guard). Two
figures per row: the real-time factor on the wall clock (simulated time /
wall time, the summary's ``real_time_factor``) and on the process's CPU time
(simulated time / CPU time of the same ticks, read by a hook,
:class:`CpuClock`, that sleeps through the ticks), which a loaded machine
disturbs less. The ratio is the compiled run's over the reference run's
(medians).

**Where the time goes.** One more reference run per case with every
component's per-tick methods wrapped by a timer (:class:`StageTimer`): the
plant's ``state`` and ``step`` (for MuJoCo ``mj_step`` alone too; for the
supervisor its capability estimate alone, ``estimate``, a part of
``controller``), the
actuator bank's ``step``, each sensor's ``measure``, the filter's
``predict``, ``update`` and contact-gain refresh, the task's reference, the
controller's ``step`` and ``observe``, the allocator's ``allocate`` and every
hook's ``on_tick``. A call made inside another timed call counts for the
outer one. What is left of the tick loop's wall time is the loop body itself
(the sample schedule, the log writes, reading the filter's estimate). The
stages are timed on the wall clock (``time.perf_counter``; the CPU clock
costs a system call), so the shares are of the instrumented run's wall time,
which a loaded machine stretches about evenly. The wrappers cost some 0.3 us
a call (about a dozen calls a tick), inside the stages. A compiled run has
no stages to wrap: its row gives the share of the compiled calls and of the
Python between them (the task reference of each chunk, the progress call).
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from benchmarks._results import add_results_options, headline, quick_sizes, results_page
from benchmarks._timing import machine
from hctctrl import models
from hctctrl.model.system import HCTSystem
from hctctrl.sim.components import spatial_components
from hctctrl.sim.config import HONEST_MODELS, SimConfig
from hctctrl.sim.loop import Components, Loop, build
from hctctrl.sim.supervisor import SupervisorParams

#: The stages of a tick, in the order of the table.
STAGES = ("plant", "mj_step", "actuators", "sensors", "filter", "task", "controller",
          "estimate", "allocator", "hooks", "loop body")
#: Stages timed inside another one (their time is also the outer stage's).
INNER = ("mj_step", "estimate")


class CpuClock:
    """A hook reading the process's CPU clock at the start and the end of the ticks.

    Its ``on_start`` runs after the loop's own hooks' (which may compile
    kernels), just before the tick loop's wall clock starts, so the CPU time
    covers the same span as the summary's ``real_time_factor``. It sleeps
    through the ticks (``next_tick``), so the compiled ticks still apply.
    """

    next_tick = 2**62

    def __init__(self) -> None:
        self.start = self.end = 0.0

    def on_start(self, loop: Any) -> None:
        """Read the CPU clock.

        Parameters
        ----------
        loop : Loop
            The running loop.
        """
        self.start = time.process_time()

    def on_tick(self, loop: Any, k: int, t: float) -> None:
        """Nothing per tick.

        Parameters
        ----------
        loop : Loop
            The running loop.
        k : int
            Tick index.
        t : float
            Simulated time [s].
        """

    def on_end(self, loop: Any) -> None:
        """Read the CPU clock.

        Parameters
        ----------
        loop : Loop
            The running loop.
        """
        self.end = time.process_time()


class StageTimer:
    """Seconds spent in each stage of a tick, from wrapped component methods.

    :meth:`instrument` replaces the loop's components' per-tick methods by
    timed ones (instance attributes); a call made while another timed call
    runs is not timed again (it counts for the outer stage).
    """

    def __init__(self) -> None:
        self.seconds: dict[str, float] = dict.fromkeys(STAGES, 0.0)
        self._busy = False

    def wrap(self, obj: Any, name: str, stage: str) -> None:
        """Replace ``obj.name`` by a timed call counted in ``stage``.

        Parameters
        ----------
        obj : object
            A component.
        name : str
            Its method (or callable attribute).
        stage : str
            One of :data:`STAGES`.
        """
        fn: Callable[..., Any] = getattr(obj, name)
        clock, seconds = time.perf_counter, self.seconds

        def timed(*args: Any, **kwargs: Any) -> Any:
            if self._busy:
                return fn(*args, **kwargs)
            self._busy = True
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                seconds[stage] += clock() - t0
                self._busy = False

        setattr(obj, name, timed)

    def wrap_inner(self, obj: Any, name: str, stage: str) -> None:
        """Time ``obj.name`` in ``stage`` even inside another timed call (``mj_step``).

        Its time is also in the outer stage's; the table shows it as a part of it.

        Parameters
        ----------
        obj : object
            A component.
        name : str
            Its callable attribute.
        stage : str
            One of :data:`STAGES`.
        """
        fn: Callable[..., Any] = getattr(obj, name)
        clock, seconds = time.perf_counter, self.seconds

        def timed(*args: Any, **kwargs: Any) -> Any:
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                seconds[stage] += clock() - t0

        setattr(obj, name, timed)

    def instrument(self, loop: Loop) -> None:
        """Wrap every per-tick method of ``loop``'s components.

        Parameters
        ----------
        loop : Loop
            A built loop, not yet run.
        """
        self.wrap(loop.plant, "state", "plant")
        self.wrap(loop.plant, "step", "plant")
        if hasattr(loop.plant, "_mj_step"):
            self.wrap_inner(loop.plant, "_mj_step", "mj_step")
        self.wrap(loop.actuators, "step", "actuators")
        for sensor in loop.sensors:
            self.wrap(sensor, "measure", "sensors")
        for name in ("predict", "update", "set_contact_gain"):
            if hasattr(loop.estimator, name):
                self.wrap(loop.estimator, name, "filter")
        self.wrap(loop.task, "reference", "task")
        self.wrap(loop.controller, "step", "controller")
        self.wrap(loop.controller, "observe", "controller")
        if hasattr(loop.controller, "_assess"):  # the supervisor's capability estimate
            self.wrap_inner(loop.controller, "_assess", "estimate")
        self.wrap(loop.allocator, "allocate", "allocator")
        for hook in [*loop.controller_hooks, loop.guard]:
            self.wrap(hook, "on_tick", "hooks")


@dataclass
class Case:
    """One row: a system, its components and the configuration's models."""

    name: str
    label: str
    system: Callable[[], HCTSystem]
    components: Callable[[], Components | None]
    extra: dict[str, Any]
    wall: dict[str, list[float]] = field(default_factory=lambda: {"reference": [], "auto": []})
    cpu: dict[str, list[float]] = field(default_factory=lambda: {"reference": [], "auto": []})
    status: dict[str, str] = field(default_factory=dict)
    path: str = ""
    reason: str = ""
    fast_share: float = float("nan")
    stages: dict[str, float] = field(default_factory=dict)
    tick_us: float = float("nan")
    tick_cpu_us: float = float("nan")
    missing: str = ""


def _mujoco_missing() -> str:
    """Why the MuJoCo case cannot run ('' when it can)."""
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return "MuJoCo is not installed (pip install 'hctctrl[mujoco]')"
    return ""


def _run(case: Case, duration: float, loop: str, timer: StageTimer | None = None
         ) -> tuple[float, float, dict[str, Any], int, float]:
    """One run of ``case`` on ``loop``.

    Returns the wall-clock real-time factor, the CPU seconds of the ticks, the
    summary, the ticks done and the wall seconds spent in the compiled calls.
    """
    from hctctrl.sim import fast_kernel

    cfg = SimConfig(duration=duration, loop=loop, **case.extra)
    built = build(case.system(), cfg, case.components(), label="hct")
    if timer is not None:
        timer.instrument(built)
    clock = CpuClock()
    inside = [0.0]
    run_ticks = fast_kernel.run_ticks

    def timed(*args: Any) -> Any:
        if args[5] == args[6]:  # k0 == k1, no tick: the warm-up call before the loop's clock starts
            return run_ticks(*args)
        t0 = time.perf_counter()
        try:
            return run_ticks(*args)
        finally:
            inside[0] += time.perf_counter() - t0

    fast_kernel.run_ticks = timed  # type: ignore[assignment]  # the compiled calls' share of a compiled run
    try:
        res = built.run([clock])
    finally:
        fast_kernel.run_ticks = run_ticks
    return (float(res.summary["real_time_factor"]), clock.end - clock.start, res.summary,
            len(res.log["t"]), inside[0])


@results_page("closed_loop", "Closed-loop real-time factor and the stages of a tick")
def main(argv: list[str] | None = None) -> int:
    """Run and print the Markdown tables.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default: ``sys.argv[1:]``).
    """
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--repeat", type=int, default=3, help="runs per case")
    add_results_options(parser)
    args = parser.parse_args(argv)
    quick_sizes(args, parser, duration=0.5, repeat=1)
    mujoco = {**HONEST_MODELS, "plant": "mujoco"}
    cases = [
        Case("paper_planar", "honest + supervisor (simulate's, campaign's); lightweight",
             models.paper_planar, lambda: None,
             {**HONEST_MODELS, "supervisor": SupervisorParams()}),
        Case("paper_planar", "honest: perturbed, real, navigation; lightweight",
             models.paper_planar, lambda: None, dict(HONEST_MODELS)),
        Case("paper_planar", "idealised: nominal, lag, ideal; lightweight",
             models.paper_planar, lambda: None, {}),
        Case("spatial_example", "spatial example: nominal, lag, ideal; lightweight",
             models.spatial_example, spatial_components, {}),
        Case("paper_planar", "honest: perturbed, real, navigation; MuJoCo",
             models.paper_planar, lambda: None, mujoco, missing=_mujoco_missing()),
    ]
    for case in cases:  # load every kernel from numba's cache (or compile it) once, untimed
        if not case.missing:
            for loop in ("reference", "auto"):
                _run(case, 0.01, loop)
    load0 = os.getloadavg()[0]
    for _ in range(args.repeat):
        for case in cases:
            if case.missing:
                continue
            for loop in ("reference", "auto"):
                rtf, cpu, summary, n, inside = _run(case, args.duration, loop)
                case.wall[loop].append(rtf)
                case.cpu[loop].append(args.duration / cpu)
                case.status[loop] = str(summary["status"])
                if loop == "auto":
                    case.path, case.reason = summary["loop"]["path"], summary["loop"]["reason"]
                    case.fast_share = inside / (n * SimConfig().dt / rtf)
    for case in cases:
        if case.missing:
            continue
        timer = StageTimer()
        rtf, cpu, _, n, _ = _run(case, args.duration, "reference", timer)
        wall = n * SimConfig().dt / rtf  # the tick loop's wall time
        inside_s = sum(v for k, v in timer.seconds.items() if k not in INNER)
        timer.seconds["loop body"] = max(wall - inside_s, 0.0)
        case.stages = {k: v / wall for k, v in timer.seconds.items()}
        case.tick_us = wall / n * 1e6
        case.tick_cpu_us = cpu / n * 1e6
    load1 = os.getloadavg()[0]
    print(f"machine: {machine()}; load average (1 min) {load0:.1f} before, {load1:.1f} after; "
          f"HCT, 1 kHz, {args.duration:g} s simulated per run, median of {args.repeat}, "
          "cases and loops interleaved\n")
    print("| system | models | loop | real-time factor, wall (median) | min - max | "
          "real-time factor, CPU (median) | compiled / reference (wall, CPU) | status |")
    print("|---|---|---|---|---|---|---|---|")
    for case in cases:
        if case.missing:
            print(f"| {case.name} | {case.label} | - | - | - | - | - | {case.missing} |")
            continue
        for loop in ("reference", "auto"):
            w, c = np.array(case.wall[loop]), np.array(case.cpu[loop])
            name = "reference" if loop == "reference" else (
                "compiled" if case.path == "fast" else f"reference ({case.reason})")
            ratio = "" if loop == "reference" else (
                f"{np.median(w) / np.median(case.wall['reference']):.1f}x, "
                f"{np.median(c) / np.median(case.cpu['reference']):.1f}x")
            print(f"| {case.name} | {case.label} | {name} | {np.median(w):.1f} | "
                  f"{w.min():.1f} - {w.max():.1f} | {np.median(c):.1f} | {ratio} | "
                  f"{case.status[loop]} |")
    print("\nShare of a reference tick's wall time in each stage (one instrumented run per "
          "case; mj_step is a part of plant, estimate of controller):\n")
    print("| system | models | per tick, wall [us] | per tick, CPU [us] | "
          + " | ".join(STAGES) + " |")
    print("|---|---|---|---|" + "---|" * len(STAGES))
    for case in cases:
        if case.missing:
            continue
        shares = " | ".join(f"{100 * case.stages[s]:.0f} %" for s in STAGES)
        print(f"| {case.name} | {case.label} | {case.tick_us:.0f} | {case.tick_cpu_us:.0f} | "
              f"{shares} |")
    print("\nCompiled runs: share of the tick loop's wall time in the compiled calls (the rest "
          "is the Python between two chunks of 1,000 ticks):\n")
    print("| system | models | in the compiled calls |")
    print("|---|---|---|")
    for case in cases:
        if not case.missing and case.path == "fast":
            print(f"| {case.name} | {case.label} | {100 * case.fast_share:.0f} % |")
    w0 = np.array(cases[0].wall["reference"])
    headline("closed loop at 1 kHz, paper system, simulate's models: real-time factor",
             f"{np.median(w0):.1f} (wall clock, median)")
    ideal = cases[2]
    w1, r1 = np.array(ideal.wall["auto"]), np.array(ideal.wall["reference"])
    if ideal.path == "fast":
        headline("idealised planar loop, compiled ticks: real-time factor",
                 f"{np.median(w1):.1f} (wall clock, median; {np.median(w1) / np.median(r1):.1f}x "
                 "the reference loop)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
