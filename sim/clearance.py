"""The link-hull clearance of a run: a log channel and its summary.

:class:`ClearanceMonitor` is a tick hook that writes the smallest signed
clearance [m] between the arm's links (capsules) and the vehicle box
(:func:`hctctrl.model.collision.link_clearance`) to the log channels
``clearance`` (the plant's true configuration) and ``clearance_est`` (the
estimated one, what a controller or supervisor may act on), every
``period`` seconds (the value held in between: the check is about a
millisecond, the tick about a tenth of that). ``live=True`` writes them
during the ticks (for a supervisor that reads them); otherwise the monitor
sleeps through the run (so the compiled ticks of :mod:`hctctrl.sim.fast_loop`
may run) and :meth:`ClearanceMonitor.fill` computes the same samples from
the logged configurations afterwards. :func:`clearance_summary` turns the
channel into the summary's ``clearance`` entry.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from hctctrl.model.collision import CONTACT_TOL, link_clearance

if TYPE_CHECKING:  # pragma: no cover
    from hctctrl.sim.loop import Loop

#: How often the monitor checks [s] (50 Hz).
CLEARANCE_PERIOD = 0.02


class ClearanceMonitor:
    """Logs the smallest link-hull clearance of the true and estimated configurations.

    Parameters
    ----------
    period : float, optional
        Time between checks [s]; the channels hold the last value in between.
    live : bool, optional
        Write the channels during the ticks (True) or after them (:meth:`fill`).
    """

    def __init__(self, period: float = CLEARANCE_PERIOD, live: bool = True) -> None:
        self.period = float(period)
        self.live = bool(live)
        self.next_tick = 0
        self._done = 0  # rows written
        #: the last check: (true, estimated) smallest clearance [m]
        self.latest = (math.inf, math.inf)

    def on_start(self, loop: Loop) -> None:
        """Add the ``clearance`` and ``clearance_est`` channels.

        Parameters
        ----------
        loop : Loop
            The loop about to run.
        """
        self._true = loop.log.add_channel("clearance")
        self._est = loop.log.add_channel("clearance_est")
        self._q, self._q_est = loop.log.channels["q"], loop.log.channels["q_est"]
        self._every = max(1, int(round(self.period / loop.config.dt)))
        self._done = 0
        self.next_tick = 0 if self.live else loop.n_ticks  # asleep: filled afterwards

    def on_tick(self, loop: Loop, k: int, t: float) -> None:
        """Check the configurations of tick ``k``; fill the channels up to the next check.

        Parameters
        ----------
        loop : Loop
            The running loop.
        k : int
            The tick.
        t : float
            Its time [s].
        """
        self._sample(loop, k, len(self._true))
        self.next_tick = k + self._every

    def _sample(self, loop: Loop, k: int, end: int) -> None:
        """Check tick ``k``'s configurations; hold the values up to the next check or ``end``."""
        system = loop.system
        q, q_est = self._q[k], self._q_est[k]
        true = (link_clearance(system, q).minimum if np.all(np.isfinite(q)) else math.nan)
        est = (link_clearance(system, q_est).minimum if np.all(np.isfinite(q_est))
               else math.nan)
        self.latest = (true, est)
        stop = min(k + self._every, end)
        self._true[k:stop] = true
        self._est[k:stop] = est
        self._done = max(self._done, stop)

    def fill(self, loop: Loop, n_done: int) -> None:
        """Write the samples of the ticks ``< n_done`` not written during the run.

        The same checks at the same ticks (every ``period``) as during the ticks,
        from the logged ``q`` and ``q_est``.

        Parameters
        ----------
        loop : Loop
            The loop that ran.
        n_done : int
            Ticks done.
        """
        start = -(-self._done // self._every) * self._every  # the next sampled tick
        for k in range(start, n_done, self._every):
            self._sample(loop, k, n_done)

    def on_end(self, loop: Loop) -> None:
        """Nothing to complete (:func:`clearance_summary` reads the channel).

        Parameters
        ----------
        loop : Loop
            The loop that ran.
        """


def clearance_summary(data: dict[str, np.ndarray]) -> dict[str, Any] | None:
    """The summary's ``clearance`` entry from the log's ``clearance`` channel; None without it.

    ``min_m`` the smallest true clearance [m] (negative: a link in the hull),
    ``at_s`` when, ``in_hull_s`` the time with a link in the hull [s]
    (ticks below ``-CONTACT_TOL`` times the control period), and
    ``min_est_m`` the smallest estimated clearance [m].

    Parameters
    ----------
    data : dict
        The trimmed log (``t``, ``clearance``, ``clearance_est``).
    """
    c = data.get("clearance")
    if c is None or not len(c) or not np.any(np.isfinite(c)):
        return None
    t = data["t"]
    k = int(np.nanargmin(c))
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    est = data.get("clearance_est")
    return {"min_m": float(c[k]), "at_s": float(t[k]),
            "in_hull_s": float(np.count_nonzero(c < -CONTACT_TOL) * dt),
            "min_est_m": (float(np.nanmin(est)) if est is not None and np.any(np.isfinite(est))
                          else None)}
