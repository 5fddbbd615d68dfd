"""Generic backend: any solver ``qpsolvers`` knows, through ``qpsolvers.solve_problem``.

Not persistent (qpsolvers builds the problem every call): the path for trying a
solver, not for a 1 kHz loop.
"""

from __future__ import annotations

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.allocation.backends.base import Backend, BackendResult


class QpsolversBackend(Backend):
    """Calls ``qpsolvers.solve_problem(Problem(...), solver=name)`` each tick."""

    def __init__(self, n: int, n_eq: int, solver: str) -> None:
        super().__init__(n, n_eq)
        import qpsolvers

        self._qps = qpsolvers
        self.solver = solver
        self.name = f"qpsolvers:{solver}"

    def solve(
        self, h: FloatArray, g: FloatArray, a: FloatArray, b: FloatArray,
        lower: FloatArray, upper: FloatArray, h_changed: bool,
    ) -> BackendResult:
        """Build a :class:`qpsolvers.Problem` and solve it."""
        prob = self._qps.Problem(
            h, g, None, None, a if self.n_eq else None, b if self.n_eq else None, lower, upper
        )
        kwargs: dict[str, float] = {}
        if self.solver in ("proxqp", "osqp", "scs"):
            kwargs = {"eps_abs": 1e-9}
        sol = self._qps.solve_problem(prob, self.solver, None, False, **kwargs)
        if sol.x is None or not sol.found:
            return BackendResult(np.full(self.n, np.nan), "not found", -1)
        return BackendResult(np.asarray(sol.x, dtype=float), "solved", -1)
