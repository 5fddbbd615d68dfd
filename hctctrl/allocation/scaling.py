"""The direction-preserving infeasible mode: allocate ``lambda f_q``, lambda the largest feasible.

lambda in [0, 1] is read exactly from F_q's halfspaces at the current J_a^T
(:meth:`~hctctrl.allocation.precheck.FqPrecheck.largest_scale`, after a refresh
if F_q is stale), shrunk by 1e-9 relative so that the scaled request is
strictly feasible, then the exact QP is solved for ``lambda f_q`` by the
backend chain (the chosen backend, then the fallbacks: ``lambda f_q`` lies on
the boundary of F_q, where OSQP often fails).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hctctrl.allocation.backends import BackendStatus
from hctctrl.allocation.chain import BackendChain
from hctctrl.allocation.precheck import FqPrecheck
from hctctrl.allocation.result import AllocationStatus

if TYPE_CHECKING:
    from hctctrl.allocation.infeasible import Outcome, TickQP


def scaled(qp: TickQP, precheck: FqPrecheck, chain: BackendChain) -> Outcome | str:
    """The scaled command, or a note saying why there is none (then least squares follows)."""
    from hctctrl.allocation.infeasible import Outcome

    if precheck.delta > 0.0 or precheck.j_ref is None:
        precheck.refresh(qp.jat)  # lambda must be exact: use F_q at this J
    lam = precheck.largest_scale(qp.f_q)
    if not np.isfinite(lam):
        return "origin outside F_q, least squares"
    lam *= 1.0 - 1e-9
    failures: list[str] = []
    for name, be in chain.backends():  # lambda f_q is on the boundary: OSQP often fails it
        res = chain.solve(be, qp.hessian, qp.g, qp.jat, lam * qp.f_q, qp.lower, qp.upper,
                          qp.custom_hessian)
        x = res.x
        if res.status is BackendStatus.SOLVED and np.isfinite(x @ x):
            return Outcome(x, AllocationStatus.SCALED, name, res.iterations, lam,
                           "; ".join(failures))
        failures.append(f"scaled request with {name} failed ({res.detail or res.status})")
    return "; ".join(failures + ["least squares"])
