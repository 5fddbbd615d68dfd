"""The least-squares infeasible mode: the prioritised shortfall is minimised within the box.

    minimise    1/2 f^T H f + g^T f + rho/2 s^T P s
    subject to  J_a^T(q) f - s = f_q,    lower <= f <= upper   (s free)

over ``z = (f, s)`` (:func:`hctctrl.allocation.problem.least_squares_terms`):
the Hessian stays diagonal. The workspace's arrays are updated in place each
call; backends read values, not identities (the contract of
:mod:`hctctrl.allocation.backends.base`), so new bounds are always seen.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.allocation.backends import BackendStatus
from hctctrl.allocation.chain import BackendChain
from hctctrl.allocation.problem import least_squares_terms
from hctctrl.allocation.result import AllocationStatus

if TYPE_CHECKING:
    from hctctrl.allocation.infeasible import Outcome, TickQP


class LeastSquares:
    """Workspace and backends of the least-squares QP for one allocator.

    Parameters
    ----------
    chain : BackendChain
        The allocator's backends (the least-squares QP gets its own instances).
    hessian : numpy.ndarray
        The allocator's default diag(W + R) (n_a, n_a).
    priority : numpy.ndarray
        Per-DOF weights P (n_q,).
    rho : float
        Penalty on the shortfall.
    """

    def __init__(self, chain: BackendChain, hessian: FloatArray, priority: FloatArray,
                 rho: float) -> None:
        self.chain = chain
        self.priority, self.rho = priority, rho
        self.n_a, self.n_q = chain.n_a, chain.n_q
        self.terms = least_squares_terms(hessian, priority, rho, self.n_q)
        chain.get(chain.names[0], self.n_a + self.n_q)  # ready before the loop

    def solve(self, qp: TickQP) -> Outcome | str:
        """The least-squares command, or a note listing the failures (then HOLD follows)."""
        from hctctrl.allocation.infeasible import Outcome

        n = self.n_a
        if qp.custom_hessian:
            terms = least_squares_terms(qp.hessian, self.priority, self.rho, self.n_q)
        else:
            terms = self.terms
        h_ls, a_ls, lo_ls, hi_ls, g_ls = terms
        a_ls[:, :n] = qp.jat
        g_ls[:n] = qp.g
        lo_ls[:n] = qp.lower
        hi_ls[:n] = qp.upper
        failures: list[str] = []
        for name, be in self.chain.backends(n + self.n_q):
            res = self.chain.solve(be, h_ls, g_ls, a_ls, qp.f_q, lo_ls, hi_ls, qp.custom_hessian)
            x = res.x
            if res.status is BackendStatus.SOLVED and np.isfinite(x @ x):
                return Outcome(x[:n].copy(), AllocationStatus.LEAST_SQUARES, name,
                               res.iterations, 1.0, "; ".join(failures))
            failures.append(f"least squares with {name} failed ({res.detail or res.status})")
        return "; ".join(failures)
