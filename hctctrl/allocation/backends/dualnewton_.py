"""Dual semismooth Newton backend: a solver specialised to the allocator's QP.

The allocator's QPs have a diagonal Hessian (``W + R``, or ``diag(W + R, rho P)``
in least-squares mode), a few equality rows and a box. Their dual is a concave
piecewise-quadratic function of the n_q multipliers only; this backend
maximises it by semismooth Newton steps (one n_q x n_q Cholesky each) with an
exact line search, warm-started from the previous call's multipliers, in one
compiled call (:mod:`hctctrl.allocation._dualnewton`, where the method, its
convergence argument and its regularisation are described).

It answers ``"solved"`` only with a certificate: the KKT conditions recomputed
from the final primal-dual pair (equality residual, bound violation,
stationarity, signs of the bound multipliers) within
:data:`~hctctrl.allocation._dualnewton.CERT_REL`; ``"infeasible"`` only with a
Farkas certificate (a dual ray ``dy`` with ``dy^T b > max_box dy^T A x``).
Anything else (iteration limit, stall, a non-diagonal Hessian, NaN data) is a
failure status, and the allocator hands the problem to the next backend of
its chain. The KKT residuals of the last call are in :attr:`DualNewtonBackend.kkt`.
"""

from __future__ import annotations

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.allocation.backends.base import (
    DEFAULT_LIMITS,
    Backend,
    BackendResult,
    BackendStatus,
    SolveLimits,
)

#: Newton iteration cap when :class:`SolveLimits` leaves it to the backend (the
#: largest count on the test sets is far below; see docs/design). The solve is
#: iteration-bounded (benchmarks/allocation.py times it), so
#: ``SolveLimits.time_limit`` is not needed and not read.
MAX_ITER = 60


class DualNewtonBackend(Backend):
    """Persistent workspace (multipliers and scratch arrays) of the dual Newton solver.

    Parameters
    ----------
    n : int
        Number of QP variables (the actuators, n_a).
    n_eq : int
        Number of equality rows (n_q).
    limits : SolveLimits, optional
        Iteration and time limits of a solve.
    """

    name = "dualnewton"
    #: The least-squares mode skips it (its box QP has the dense Hessian H + rho J^T P J).
    diagonal_hessian_only = True

    def __init__(self, n: int, n_eq: int, limits: SolveLimits = DEFAULT_LIMITS) -> None:
        super().__init__(n, n_eq, limits)
        from hctctrl.allocation import _dualnewton as k  # lazy: numba only when used

        self._solve = k.solve
        self._warm_limit = k.WARM_LIMIT  # multipliers this large are no warm start
        self._terms = k.INFO_TERMS  # where kkt holds their size
        self._max_iter = limits.max_iter or MAX_ITER
        self._status = {k.SOLVED: BackendStatus.SOLVED, k.INFEASIBLE: BackendStatus.INFEASIBLE}
        self._detail = {k.SOLVED: "", k.INFEASIBLE: "infeasible (Farkas certificate)",
                        k.MAX_ITER: "iteration limit", k.STALLED: "stalled",
                        k.BAD_DATA: "non-finite data", k.UNCERTIFIED: "KKT check failed"}
        m = max(n_eq, 1)
        self._d = np.empty(n)
        self._diag_ok = False
        self._have_h = False
        self.y = np.zeros(m)  # the multipliers: warm start of the next call
        self._warm = False
        self._work = np.empty(k.work_size(n, m))
        #: KKT diagnostics of the last call, named by ``_dualnewton.INFO_FIELDS``
        #: (relative equality residual, bound violation, ..., the terms' size).
        self.kkt = np.zeros(k.N_INFO)
        #: After an "infeasible" answer: the dual ray ``dy`` with ``dy^T b >
        #: max_{lower <= x <= upper} dy^T A x`` (a Farkas certificate).
        self.ray = np.zeros(m)
        self._ray = k.ray_slice(n, m)
        self._empty_a = np.zeros((1, n))
        self._empty_b = np.zeros(1)

    def _set_hessian(self, h: FloatArray) -> None:
        n = self.n
        # off-diagonal entries as a strided view (one reduction, no copy)
        off = h.ravel()[1:].reshape(n - 1, n + 1)[:, :n] if n > 1 else h[:0]
        d = h.diagonal()
        self._diag_ok = not off.any() and bool(d.min() > 0.0) and bool(d.max() < np.inf)
        if self._diag_ok:
            self._d[:] = d
            np.divide(1.0, d, out=self._work[:n])  # the kernel reads 1/D there
        self._have_h = True

    def solve(
        self, hessian: FloatArray, g: FloatArray, a: FloatArray, b: FloatArray,
        lower: FloatArray, upper: FloatArray, hessian_changed: bool,
    ) -> BackendResult:
        """Solve from the previous multipliers, once more from zero if that is not certified.

        After a failure, an infeasible request or huge multipliers the next
        call starts from zero.

        Parameters
        ----------
        hessian : FloatArray
            Hessian H of the QP cost ``1/2 x^T H x + g^T x`` (n, n).
        g : FloatArray
            Linear term g of the QP cost (n,).
        a : FloatArray
            Equality matrix A of ``A x = b`` (n_eq, n).
        b : FloatArray
            Right-hand side b of ``A x = b`` (n_eq,).
        lower : FloatArray
            Lower bounds of the variables (n,) [N, N m].
        upper : FloatArray
            Upper bounds of the variables (n,) [N, N m].
        hessian_changed : bool
            Whether H differs from the previous call's (else only g, A, b and the box changed).
        """
        if hessian_changed or not self._have_h:
            self._set_hessian(hessian)
        if not self._diag_ok:
            return BackendResult(np.full(self.n, np.nan), BackendStatus.FAILED, 0,
                                 "H is not diagonal positive (dualnewton needs W + R)")
        if not self.n_eq:
            a, b = self._empty_a, self._empty_b
        x = np.empty(self.n)
        y = self.y
        code, iters = self._solve(self._d, g, a, b, lower, upper, y, x, self._work,
                                  self.kkt, self._max_iter)
        if code > 1 and self._warm:  # not certified from the warm start: again from y = 0
            y[:] = 0.0
            code, more = self._solve(self._d, g, a, b, lower, upper, y, x, self._work,
                                     self.kkt, self._max_iter)
            iters += more
        self._warm = code == 0 and self.kkt[self._terms] <= self._warm_limit
        if not self._warm:
            y[:] = 0.0  # a ray, a failed run or huge multipliers are no warm start
            if code != 0:
                x[:] = np.nan
            if code == 1:
                self.ray = self._work[self._ray].copy()
        return BackendResult(x, self._status.get(code, BackendStatus.FAILED), iters,
                             self._detail[code])
