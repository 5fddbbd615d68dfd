"""The loop's own fault detection, from what the controller can see: the winches' load cells.

A cable that breaks without anyone reporting it is found the way a real winch
controller finds it: its load cell reads almost nothing while the allocator relies
on the cable. :class:`CableMonitor` (a :class:`hctctrl.sim.hooks.TickHook`) reads
each cable's measured tension every tick, the applied tension plus the load
cell's noise, and declares the cable lost once it has read below ``threshold``
for ``hold`` seconds *while commanded above its least tension by more than
``threshold``* (the allocator's lower bound of the cable, 20 N on the built-in
systems, plus the threshold); it then tells the allocator and re-plans, as a
reported fault is told (:func:`hctctrl.sim.faults.tell_allocator`).

A healthy cable goes slack too, and only after the allocator lets it go: a
command that steps down to the cable's least tension (an infeasible tick's
least-squares answer drops a cable from 200-330 N to its 20 N) makes the winch
pay out, its tension loop overshoots by more than 20 N and the cable is slack
until the drum has taken the overshoot back in (0.1-0.12 s measured, longer
than ``hold``). A cable commanded at its least tension is one the allocator is
not relying on, so its slack is not read as a break; a broken cable is found
as soon as the allocator asks it for more (a cable that breaks under load: the
allocator keeps asking for the tension it was giving). The detection delay is
at most ``hold`` plus one tick after the tension falls while so commanded; the
run's fault report gives it (``detected_at_s``, ``detection_delay_s``). The
monitor knows nothing of the faults injected: it sees only the measurements,
the commands and the allocator's bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hctctrl.exceptions import ConfigurationError
from hctctrl.sim.faults import tell_allocator

if TYPE_CHECKING:
    from hctctrl.sim.loop import Loop


@dataclass(frozen=True)
class LoadCellParams:
    """The winches' load cells and the detection rule.

    Attributes
    ----------
    noise : float
        Standard deviation of a load cell reading [N].
    threshold : float
        A cable reading below this while commanded more than this above its
        least tension is taken as cut [N].
    hold : float
        How long the reading must stay below ``threshold`` [s]. A healthy cable
        goes slack too: with the real winch models the honest loop's start
        transient (seed 4) leaves a cable at 0 N for 27 ms; 0.1 s is about four
        times that, so such a slack is not taken as a break (a longer slack
        would be).
    """

    noise: float = 0.5
    threshold: float = 5.0
    hold: float = 0.1

    def __post_init__(self) -> None:
        for name, low in (("noise", 0.0), ("threshold", 1e-12), ("hold", 1e-12)):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= low):
                raise ConfigurationError(
                    f"load_cells.{name} = {v!r}: give a finite value "
                    f"{'>= 0' if low == 0.0 else '> 0'} ({'N' if name != 'hold' else 's'})")


class CableMonitor:
    """Finds a cable that stopped pulling from its load cell and tells the allocator.

    Parameters
    ----------
    params : LoadCellParams
        The load cells and the rule (``SimConfig.load_cells``).
    """

    def __init__(self, params: LoadCellParams) -> None:
        self.p = params
        #: one record per cable found lost: actuator, detected_at_s, reading_N
        self.detections: list[dict[str, Any]] = []

    def on_start(self, loop: Loop) -> None:
        """Set up the cables watched, their counters and the load cells' own generator.

        Parameters
        ----------
        loop : Loop
            The loop about to run.
        """
        system = loop.system
        self._cables = np.arange(system.n_a)[system.cables]
        self._names = [system.actuator_names[i] for i in self._cables]
        self._cable_list = [int(c) for c in self._cables]
        self._low = np.zeros(len(self._cables), dtype=int)
        # the least command that says the allocator relies on the cable: its lower bound
        # (the allocator's least tension) plus the threshold [N]
        lower = system.actuator_bounds().lower
        self._floor = [float(lower[c]) + self.p.threshold for c in self._cables]
        self._reading = np.zeros(len(self._cables))
        self._ticks = max(1, int(round(self.p.hold / loop.config.dt)))
        self._rng = np.random.default_rng([loop.config.seed, 0x10AD])  # own stream
        self.detections = []

    def on_tick(self, loop: Loop, k: int, t: float) -> None:
        """Read the load cells; declare and tell a cable lost after ``hold`` below threshold.

        Parameters
        ----------
        loop : Loop
            The running loop (its actuators' applied forces, the allocation).
        k : int
            The tick.
        t : float
            Its time [s].
        """
        cables = self._cable_list
        if not cables:
            return
        # reading = applied + noise * N(0, 1), one draw per cable; a cable is low when it
        # reads below the threshold while commanded above its least tension by more than
        # the threshold and still available (entry by entry: the numbers of the array
        # expressions, without their per-tick arrays)
        noise = self._rng.standard_normal(len(cables))
        applied, f_a = loop.actuators.applied, loop.allocation.f_a
        available = loop.allocator.available
        sd, threshold, low, reading = self.p.noise, self.p.threshold, self._low, self._reading
        floor = self._floor
        found = False
        for j, c in enumerate(cables):
            r = applied[c] + sd * noise[j]
            reading[j] = r
            if r < threshold and f_a[c] > floor[j] and available[c]:
                low[j] += 1
                found = found or low[j] >= self._ticks
            else:
                low[j] = 0
        if found:
            self.declare(loop, t, reading)

    def declare(self, loop: Loop, t: float, reading: np.ndarray) -> None:
        """Declare lost, and tell, every cable read below the threshold for ``hold``.

        The second half of :meth:`on_tick` (the compiled ticks of
        :mod:`hctctrl.sim.fast_loop` read the load cells themselves and call it).

        Parameters
        ----------
        loop : Loop
            The running loop.
        t : float
            The tick's time [s].
        reading : numpy.ndarray
            The tick's load-cell readings, one per cable [N].
        """
        for j in np.nonzero(self._low >= self._ticks)[0]:
            idx = int(self._cables[j])
            rec: dict[str, Any] = {"actuator": self._names[j], "detected_at_s": t,
                                   "reading_N": float(reading[j]), "by": "load cell"}
            rec.update(tell_allocator(loop, [idx]))
            self.detections.append(rec)
            self._low[j] = 0

    def on_end(self, loop: Loop) -> None:
        """Nothing to complete (the loop merges :attr:`detections` into the fault reports).

        Parameters
        ----------
        loop : Loop
            The loop that ran.
        """
