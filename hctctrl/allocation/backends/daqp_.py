"""DAQP backend: a dual active-set solver for small dense real-time QPs.

One ``daqp.Model`` per allocator keeps its workspace and working set between
ticks; each tick only ``update`` is called with the new data.
"""

from __future__ import annotations

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.allocation.backends.base import Backend, BackendResult

_STATUS = {1: "solved", 2: "solved", -1: "infeasible", -2: "cycling", -3: "unbounded",
           -4: "iteration limit", -5: "nonconvex", -6: "overdetermined initial active set"}


class DaqpBackend(Backend):
    """Persistent :class:`daqp.Model`; equalities use DAQP's equality sense (5)."""

    name = "daqp"

    def __init__(self, n: int, n_eq: int) -> None:
        super().__init__(n, n_eq)
        import daqp

        self._daqp = daqp
        self._model: daqp.Model | None = None
        self._bu = np.empty(n + n_eq)
        self._bl = np.empty(n + n_eq)
        self._sense = np.zeros(n + n_eq, dtype=np.int32)
        self._sense[n:] = 5
        self._lo_ref: FloatArray | None = None
        self._hi_ref: FloatArray | None = None

    def solve(
        self, h: FloatArray, g: FloatArray, a: FloatArray, b: FloatArray,
        lower: FloatArray, upper: FloatArray, h_changed: bool,
    ) -> BackendResult:
        """Update the model and solve."""
        n = self.n
        if lower is not self._lo_ref or upper is not self._hi_ref:  # bounds seldom change
            self._bu[:n] = upper
            self._bl[:n] = lower
            self._lo_ref, self._hi_ref = lower, upper
        if self.n_eq:
            self._bu[n:] = b
            self._bl[n:] = b
        if self._model is None:
            self._model = self._daqp.Model()
            flag, _ = self._model.setup(h, g, a, self._bu, self._bl, self._sense)
            if flag < 0:
                self._model = None
                return BackendResult(np.full(n, np.nan), f"setup failed ({flag})", 0)
        elif h_changed:
            self._model.update(H=h, f=g, A=a, bupper=self._bu, blower=self._bl)
        else:
            self._model.update(f=g, A=a, bupper=self._bu, blower=self._bl)
        x, _, flag, info = self._model.solve()
        status = _STATUS.get(flag)
        return BackendResult(x, status if status is not None else f"exitflag {flag}",
                             info["iterations"])
