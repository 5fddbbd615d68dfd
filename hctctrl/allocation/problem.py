"""The allocation QP, built as data so that it can be inspected before it is solved.

    minimise    1/2 (f - f_ref)^T W (f - f_ref) + 1/2 (f - f_prev)^T R (f - f_prev)
    subject to  J_a^T(q) f = f_q
                max(lower, f_prev - delta) <= f <= min(upper, f_prev + delta)

in the standard form ``1/2 f^T H f + g^T f`` with ``H = W + R`` and
``g = -(W f_ref + R f_prev)``. In least-squares mode the equality gets a slack
``s``, ``J f - s = f_q``, penalised by ``rho/2 s^T P s`` with per-DOF
priorities ``P``: the Hessian stays diagonal and well conditioned (adding
``rho J^T P J`` to ``H`` instead made DAQP fail on some requests).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hctctrl._validation import FloatArray


@dataclass(frozen=True)
class AllocationProblem:
    """One QP in standard form (arrays are copies, safe to keep).

    Attributes
    ----------
    H, g : numpy.ndarray
        Cost ``1/2 x^T H x + g^T x``.
    A, b : numpy.ndarray
        Equality ``A x = b`` (zero rows in least-squares mode).
    lower, upper : numpy.ndarray
        Box on ``x``.
    """

    H: FloatArray
    g: FloatArray
    A: FloatArray
    b: FloatArray
    lower: FloatArray
    upper: FloatArray

    def objective(self, x: FloatArray) -> float:
        """Cost at ``x``."""
        return float(0.5 * x @ self.H @ x + self.g @ x)

    def equality_residual(self, x: FloatArray) -> float:
        """``max |A x - b|``."""
        return float(np.max(np.abs(self.A @ x - self.b))) if self.b.size else 0.0

    def bound_violation(self, x: FloatArray) -> float:
        """Largest excursion of ``x`` outside the box (0 inside)."""
        return float(max(0.0, np.max(self.lower - x), np.max(x - self.upper)))


#: Bound used for the free slack variables (solvers differ in how they take infinity).
FREE = 1e20


def least_squares_terms(
    hessian: FloatArray, priority: FloatArray, rho: float, n_q: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Buffers of the slack least-squares QP over ``z = (f, s)``.

    Returns ``(H_z, A_z, lower_z, upper_z, g_z)`` with ``H_z = diag(H, rho P)``,
    ``A_z = [J, -I]`` (the J block to be filled), free slacks, and ``g_z``
    (its f block to be filled).
    """
    n = hessian.shape[0]
    hz = np.zeros((n + n_q, n + n_q))
    hz[:n, :n] = hessian
    hz[n:, n:] = np.diag(rho * priority)
    az = np.zeros((n_q, n + n_q))
    az[:, n:] = -np.eye(n_q)
    lo = np.full(n + n_q, -FREE)
    hi = np.full(n + n_q, FREE)
    return hz, az, lo, hi, np.zeros(n + n_q)
