"""Weighted least squares by an active-set method, as QCAT's ``wls_alloc``.

Härkegård's ``wls_alloc`` (QCAT, the Quadratic Control Allocation Toolbox;
Härkegård, "Efficient active set algorithms for solving constrained least
squares problems in aircraft control allocation", CDC 2002), with the
allocator's weights, preferred command, per-DOF priorities and penalty:

    minimise  ||W_u (u - u_d)||^2 + gamma ||W_v (B u - v)||^2
    subject to  lower <= u <= upper

with ``B = J_a^T(q)``, ``v = f_q``, ``W_u^2 = W``, ``u_d = f_ref``,
``W_v^2 = P`` and ``gamma = rho`` (1e6, also QCAT's default). This is the
allocator's least-squares mode without its continuity term; a feasible
request is then met to about 1/gamma (relative), not exactly. Written as
``min ||A u - b||`` with ``A = [gamma^1/2 W_v B; W_u]``, ``b = [gamma^1/2 W_v
v; W_u u_d]``, the primal active-set iteration is, from a feasible ``u`` and
a working set of actuators held at a bound:

    p = argmin ||A_free p - d||          (d = b - A u, free = not in the working set)
    if u + p is within the bounds:
        u = u + p
        lambda_i = s_i (A^T (b - A u))_i  for i held at bound s_i = -1 (lower), +1 (upper)
        if every lambda_i >= 0: optimal, stop
        else release the i of the most negative lambda_i
    else:
        step to the first bound met along p and add it to the working set

QCAT warm-starts a real-time loop from the previous solution and working set;
so does this class (the first call starts at the box centre with an empty
working set, QCAT's defaults). At most ``max_iterations`` (QCAT's ``imax``,
100) iterations.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.allocation.baselines._base import BaselineAllocator
from hctctrl.allocation.result import AllocationStatus
from hctctrl.exceptions import AllocationError
from hctctrl.model.system import HCTSystem

#: Multipliers above ``-LAMBDA_TOL`` times their rounding bound count as non-negative.
#: The bound is the forward error of ``A^T (b - A u)`` in floating point, ``m eps
#: |A|^T (|b| + |A| |u|)`` (Higham, *Accuracy and Stability of Numerical Algorithms*,
#: sec. 3.5), so a multiplier counts as zero only where rounding alone could have made
#: it negative. A fixed fraction of ``max|A^T b|`` (1e-12, used before) is a thousand
#: times that bound with ``gamma = 1e6`` and accepted genuinely negative multipliers.
LAMBDA_TOL = 1.0


def wls_active_set(a: FloatArray, b: FloatArray, lower: FloatArray, upper: FloatArray,
                   u0: FloatArray, ws0: np.ndarray, max_iterations: int = 100
                   ) -> tuple[FloatArray, np.ndarray, int, bool]:
    """``min ||A u - b||`` over the box by the primal active set of the module notes.

    Parameters
    ----------
    a, b : numpy.ndarray
        ``A`` (m, k) and ``b`` (m,), A of full column rank (the ``W_u`` block).
    lower, upper : numpy.ndarray
        Bounds (k,).
    u0 : numpy.ndarray
        Starting point (k,), clipped into the box.
    ws0 : numpy.ndarray
        Starting working set (k,) int: -1 at the lower bound, +1 upper, 0 free;
        ``u0`` is moved onto the bounds it names. An actuator with ``lower ==
        upper`` is held whatever ``ws0`` says.
    max_iterations : int
        QCAT's ``imax``.

    Returns
    -------
    u : numpy.ndarray
        The solution (k,), within the bounds.
    ws : numpy.ndarray
        Its working set (k,), for the next warm start.
    iterations : int
    converged : bool
        False when ``max_iterations`` ran out first (``u`` is then feasible, not optimal).
    """
    k = lower.shape[0]
    held = lower == upper
    ws = np.asarray(ws0, dtype=np.int8).copy()
    ws[held & (ws == 0)] = -1
    u = np.minimum(np.maximum(u0, lower), upper)
    u[ws < 0] = lower[ws < 0]
    u[ws > 0] = upper[ws > 0]
    free = ws == 0
    d = b - a @ u
    abs_a = np.abs(a)
    abs_b = np.abs(b)
    rounding = LAMBDA_TOL * a.shape[0] * np.finfo(float).eps
    it = 0
    for it in range(1, max_iterations + 1):
        p = np.zeros(k)
        if free.any():
            p[free] = np.linalg.lstsq(a[:, free], d, rcond=None)[0]
        u_opt = u + p
        if not (free & ((u_opt < lower) | (u_opt > upper))).any():
            u = u_opt
            d = b - a @ u
            lam = ws * (a.T @ d)  # multipliers of the bounds in the working set
            lam[held] = np.inf  # a held actuator is never released
            tol = rounding * (abs_a.T @ (abs_b + abs_a @ np.abs(u)))
            i = int(np.argmin(lam + tol))
            if lam[i] >= -tol[i]:
                return u, ws, it, True
            ws[i] = 0  # release the most negative multiplier
            free[i] = True
        else:
            dist = np.ones(k)  # the largest step along p before a bound, <= 1
            dn = free & (p < 0)
            up = free & (p > 0)
            dist[dn] = (lower[dn] - u[dn]) / p[dn]
            dist[up] = (upper[up] - u[up]) / p[up]
            i = int(np.argmin(dist))
            u = u + dist[i] * p
            ws[i] = 1 if p[i] > 0 else -1
            u[i] = upper[i] if p[i] > 0 else lower[i]
            free[i] = False
            d = b - a @ u
    return u, ws, it, False


class WeightedLeastSquares(BaselineAllocator):
    """QCAT-style weighted least-squares allocation by active set (Härkegård's wls_alloc).

    Parameters
    ----------
    system : HCTSystem
    max_iterations : int
        Active-set iterations per call (QCAT's ``imax``).
    **options
        As :class:`~hctctrl.allocation.baselines.BaselineAllocator`
        (``weights``, ``f_ref``, ``priority``, ``ls_weight`` = gamma, ...).
    """

    method = "wls"
    inexact_status = AllocationStatus.LEAST_SQUARES

    def __init__(self, system: HCTSystem, *, max_iterations: int = 100, **options: Any) -> None:
        if not isinstance(max_iterations, int) or max_iterations < 1:
            raise AllocationError(
                f"max_iterations = {max_iterations!r} must be a positive integer (QCAT: 100)")
        self.max_iterations = max_iterations
        super().__init__(system, **options)
        nq, n = self.n_q, self.n_a
        self._row_scale = np.sqrt(self.ls_weight * self.priority)  # gamma^1/2 W_v
        self._a = np.zeros((nq + n, n))
        self._a[nq:] = np.diag(np.sqrt(self.weights))  # W_u
        self._b = np.zeros(nq + n)
        self._b[nq:] = np.sqrt(self.weights) * self.f_ref  # W_u u_d

    def reset(self) -> None:
        """Start the next call from the box centre with an empty working set (QCAT's default)."""
        self._u = 0.5 * (self._lower + self._upper)
        self._ws = np.zeros(self.n_a, dtype=np.int8)

    def _solve(self, jat: FloatArray, fq: FloatArray) -> tuple[FloatArray, int, str]:
        nq = self.n_q
        self._a[:nq] = self._row_scale[:, None] * jat
        self._b[:nq] = self._row_scale * fq
        u, self._ws, it, ok = wls_active_set(self._a, self._b, self._lower, self._upper,
                                             self._u, self._ws, self.max_iterations)
        self._u = u
        note = "" if ok else f"iteration limit ({self.max_iterations}) reached"
        return u.copy(), it, note
