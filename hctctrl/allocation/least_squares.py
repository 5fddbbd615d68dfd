"""The least-squares infeasible mode: the prioritised shortfall is minimised within the box.

    minimise    1/2 f^T H f + g^T f + rho/2 (J f - f_q)^T P (J f - f_q)
    subject to  lower <= f <= upper

given to the backend with the shortfall eliminated, as a box-only QP with
Hessian ``H + rho J^T P J`` and linear term ``g - rho J^T P f_q``. This form
is one every built-in backend solves exactly and fast (240 of 240 random
paper, spatial and random-system requests, each within 1e-6 of scipy's BVLS
optimum; ``tests/allocation/test_optimality.py``), while the earlier form with
a free slack ``s`` and an equality ``J f - s = f_q`` made ProxQP and OSQP hit
their iteration caps on every request: their absolute tolerances cannot be met
on gradients of size ``rho |f_q|`` (issue 13). ProxQP also gets a relative
tolerance here (:data:`LS_LIMITS`). Buffers are updated in place; backends
read values, never identities (:mod:`hctctrl.allocation.backends.base`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.allocation.backends import BackendStatus, SolveLimits
from hctctrl.allocation.chain import BackendChain
from hctctrl.allocation.result import AllocationStatus

if TYPE_CHECKING:
    from hctctrl.allocation.infeasible import Outcome, TickQP

#: Caps and tolerances of the least-squares backends (ProxQP: 1e-8 relative, 200 iterations:
#: no failure on 400 paper requests, p99 0.29 ms CPU; 1e-10 failed 2-4 % at its cap).
LS_LIMITS = SolveLimits(eps_rel=1e-8)
#: Relative KKT residual at which a backend's uncertified answer is accepted (see certified()).
KKT_TOL = 1e-8


def certified(hessian: FloatArray, g: FloatArray, x: FloatArray, lower: FloatArray,
              upper: FloatArray) -> bool:
    """Whether ``x`` (clipped) is a KKT point of the box-only QP to :data:`KKT_TOL` relative.

    The gradient ``H x + g`` must vanish on the free variables and point
    outwards at active bounds. Used when a backend stops at its cap or says
    "inaccurate": an iterative solver's answer is often exact before its own
    test (on gradients of size ``rho |f_q|``) says so.
    """
    if not np.isfinite(x @ x):
        return False
    xc = np.minimum(np.maximum(x, lower), upper)
    grad = hessian @ xc + g
    span = 1e-9 * np.maximum(1.0, upper - lower)
    at_lo, at_hi = xc <= lower + span, xc >= upper - span
    viol = np.where(at_lo & at_hi, 0.0, np.where(
        at_lo, np.maximum(0.0, -grad), np.where(at_hi, np.maximum(0.0, grad), np.abs(grad))))
    scale = max(1.0, float(np.max(np.abs(g))), float(np.max(np.abs(hessian @ xc))))
    return float(np.max(viol)) <= KKT_TOL * scale


def polish(hessian: FloatArray, g: FloatArray, x: FloatArray, lower: FloatArray,
           upper: FloatArray, max_steps: int = 8) -> FloatArray:
    """The exact optimum near ``x``'s active set when it passes :func:`certified`, else ``x``.

    Bounds within 1e-7 of their range are fixed, the free variables solve
    ``H_FF f_F = -(g_F + H_FA f_A)`` (one small dense solve): an iterative
    backend's answer (ProxQP's stops near 1e-6 relative on this QP) becomes
    the active set's exact optimum. When that point is not yet a KKT point,
    a few primal active-set steps follow (at most ``max_steps``): a free
    variable that leaves its box is fixed at the bound it crosses, and the
    fixed variable whose gradient points most inwards is freed.
    """
    span = 1e-7 * np.maximum(1.0, upper - lower)
    at_lo, at_hi = x <= lower + span, x >= upper - span
    for _ in range(max_steps):
        y = np.where(at_lo, lower, np.where(at_hi, upper, x))
        free = ~(at_lo | at_hi)
        if free.any():
            fixed = ~free
            try:
                y[free] = np.linalg.solve(hessian[np.ix_(free, free)],
                                          -(g[free] + hessian[np.ix_(free, fixed)] @ y[fixed]))
            except np.linalg.LinAlgError:
                return x
        below, above = free & (y < lower), free & (y > upper)
        if below.any() or above.any():  # fix what leaves the box, solve again
            at_lo |= below
            at_hi |= above
            continue
        if certified(hessian, g, y, lower, upper):
            return y
        grad = hessian @ y + g  # free the fixed variable whose gradient points most inwards
        pull = np.where(at_lo & ~at_hi, -grad, np.where(at_hi & ~at_lo, grad, 0.0))
        k = int(np.argmax(pull))
        if pull[k] <= 0.0:
            return x
        at_lo[k] = at_hi[k] = False
    return x


def least_squares_qp(hessian: FloatArray, g: FloatArray, jat: FloatArray, f_q: FloatArray,
                     rho_p: FloatArray, out: FloatArray | None = None
                     ) -> tuple[FloatArray, FloatArray]:
    """Hessian ``H + J^T diag(rho P) J`` (into ``out``) and linear term ``g - J^T rho P f_q``."""
    jw = jat.T * rho_p  # J^T rho P  (n_a, n_q)
    h = np.matmul(jw, jat, out=out)
    h += hessian
    return h, g - jw @ f_q


class LeastSquares:
    """Workspace and backends of the least-squares QP for one allocator.

    Parameters
    ----------
    chain : BackendChain
        The allocator's backends (the least-squares QP gets its own instances).
    priority : numpy.ndarray
        Per-DOF weights P (n_q,).
    rho : float
        Penalty on the shortfall.
    """

    def __init__(self, chain: BackendChain, priority: FloatArray, rho: float) -> None:
        self.chain = chain
        n = chain.n_a
        self.rho_p = rho * np.asarray(priority, dtype=float)
        self._h = np.empty((n, n))
        self._no_a, self._no_b = np.zeros((0, n)), np.zeros(0)
        self._backends = [(nm, be) for nm, be in chain.backends(0, LS_LIMITS)
                          if not _diagonal_only(be)]  # built before the loop
        if not self._backends:  # e.g. dualnewton alone: DAQP (a core dependency) takes this QP
            self._backends = [("daqp", chain.get("daqp", 0, LS_LIMITS))]

    def solve(self, qp: TickQP) -> Outcome | str:
        """The least-squares command, or a note listing the failures (then HOLD follows)."""
        from hctctrl.allocation.infeasible import Outcome

        h, g = least_squares_qp(qp.hessian, qp.g, qp.jat, qp.f_q, self.rho_p, self._h)
        failures: list[str] = []
        for name, be in self._backends:  # those that take a dense Hessian (not dualnewton)
            res = self.chain.solve(be, h, g, self._no_a, self._no_b, qp.lower, qp.upper, True)
            x = res.x
            if (res.status is BackendStatus.SOLVED and np.isfinite(x @ x)) or (
                    res.status is BackendStatus.FAILED and x.shape == (self.chain.n_a,)
                    and certified(h, g, x, qp.lower, qp.upper)):
                x = polish(h, g, np.array(x, dtype=float), qp.lower, qp.upper)
                return Outcome(x, AllocationStatus.LEAST_SQUARES, name,
                               res.iterations, 1.0, "; ".join(failures))
            failures.append(f"least squares with {name} failed ({res.detail or res.status})")
        return "; ".join(failures)


def _diagonal_only(be: object) -> bool:
    """The backend solves diagonal-Hessian QPs only (it declares ``diagonal_hessian_only``)."""
    return bool(getattr(be, "diagonal_hessian_only", False))
