"""OSQP backend: ADMM on a fixed sparsity pattern, values updated every tick.

``A`` is stored with a *full* pattern (explicit zeros kept) so that any new
J_a^T fits it; the box rows are an identity block below it. ``P`` keeps its
full upper triangle. Polishing is on, so the answer is an active-set solution
as accurate as the other backends'. Verbose output is off from the set-up
on and the set-up (where OSQP's C code prints its validation errors to the
process's stdout, verbose or not) runs with file descriptor 1 silenced, and
so do the solves of box-only problems (the least-squares QP), where the
polish prints "Polishing not needed" whenever it finds no active bound (once
in 1000 paper requests); so nothing is printed from inside ``allocate()``.
With equality rows (the exact QP) those are always active and nothing is
printed: the hot path does not pay for the redirection.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.allocation.backends.base import (
    DEFAULT_LIMITS,
    Backend,
    BackendResult,
    BackendStatus,
    SolveLimits,
)

#: Tolerances handed to OSQP (absolute and relative).
EPS = 1e-9
#: ADMM iteration cap when :class:`SolveLimits` leaves it to the backend.
MAX_ITER = 1000


@contextlib.contextmanager
def _c_stdout_silenced() -> Iterator[None]:
    """Send file descriptor 1 to /dev/null: OSQP's C code prints set-up errors there."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # no real stdout (captured, closed)
        fd = 1
    sys.stdout.flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
            yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)


class OsqpBackend(Backend):
    """Persistent :class:`osqp.OSQP` problem with warm start and polishing.

    Parameters
    ----------
    n : int
        Number of QP variables (the actuators, n_a).
    n_eq : int
        Number of equality rows (n_q).
    limits : SolveLimits, optional
        Iteration and time limits of a solve.
    """

    name = "osqp"

    def __init__(self, n: int, n_eq: int, limits: SolveLimits = DEFAULT_LIMITS) -> None:
        super().__init__(n, n_eq, limits)
        import osqp
        from scipy import sparse

        self._osqp = osqp
        self._sparse = sparse
        m = n_eq + n
        self._l = np.empty(m)
        self._u = np.empty(m)
        # CSC of [A; I]: column j holds rows 0..n_eq-1 of A then row n_eq + j
        self._ax = np.ones((n, n_eq + 1))
        self._a_indptr = np.arange(0, (n_eq + 1) * n + 1, n_eq + 1)
        self._a_rows = np.concatenate([np.r_[np.arange(n_eq), n_eq + j] for j in range(n)])
        # CSC of triu(P): column j holds rows 0..j
        self._p_rows = np.concatenate([np.arange(j + 1) for j in range(n)])
        self._p_cols = np.concatenate([np.full(j + 1, j) for j in range(n)])
        self._p_indptr = np.r_[0, np.cumsum(np.arange(1, n + 1))]
        self._prob: osqp.OSQP | None = None

    def solve(
        self, hessian: FloatArray, g: FloatArray, a: FloatArray, b: FloatArray,
        lower: FloatArray, upper: FloatArray, hessian_changed: bool,
    ) -> BackendResult:
        """Update values (or set up once) and solve.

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
        n, ne = self.n, self.n_eq
        self._l[:ne] = b
        self._u[:ne] = b
        self._l[ne:] = lower
        self._u[ne:] = upper
        self._ax[:, :ne] = a.T
        ax = self._ax.ravel()
        px = hessian[self._p_rows, self._p_cols]
        if self._prob is None:
            sp = self._sparse
            amat = sp.csc_matrix((ax.copy(), self._a_rows, self._a_indptr), shape=(ne + n, n))
            pmat = sp.csc_matrix((px, self._p_rows, self._p_indptr), shape=(n, n))
            prob = self._osqp.OSQP()
            lim = self.limits
            extra = {} if lim.time_limit is None else {"time_limit": lim.time_limit}
            with _c_stdout_silenced():  # verbose=False covers the solves, not set-up errors
                prob.setup(pmat, g, amat, self._l, self._u, verbose=False, eps_abs=EPS,
                           eps_rel=EPS, polishing=True, warm_starting=True,
                           max_iter=lim.max_iter or MAX_ITER, **extra)
            self._prob = prob  # kept only once set up
        elif hessian_changed:
            self._prob.update(Px=px, q=g, l=self._l, u=self._u, Ax=ax)
        else:
            self._prob.update(q=g, l=self._l, u=self._u, Ax=ax)
        if ne:
            res = self._prob.solve(raise_error=False)  # failures come back as a status
        else:  # box only (least squares): its polish prints when it sees no active bound
            with _c_stdout_silenced():
                res = self._prob.solve(raise_error=False)
        text = str(res.info.status).lower()
        x = np.array(res.x, dtype=float) if res.x is not None else np.full(n, np.nan)
        if text == "solved":
            return BackendResult(x, BackendStatus.SOLVED, int(res.info.iter))
        if "primal infeasible" in text and "inaccurate" not in text:
            return BackendResult(x, BackendStatus.INFEASIBLE, int(res.info.iter), text)
        return BackendResult(x, BackendStatus.FAILED, int(res.info.iter), text)
