"""Redistributed pseudo-inverse: saturate, fix, solve again for the rest, repeat.

Bordignon's redistributed pseudo-inverse (Bordignon 1996; Virnig and Bodden
2000; Durham, Bordignon and Beck, *Aircraft Control Allocation*, 2017),
the sequential desaturation idea behind PX4's allocator, with the allocator's
weights and preferred command. With F the free actuators (all available ones
at the start) and S the fixed ones:

    repeat
        f_F = f_ref,F + W_F^-1/2 (J_F W_F^-1/2)^+ (f_q - J_S f_S - J_F f_ref,F)
        if every f_F is within its bounds: stop
        fix every free actuator beyond a bound at that bound (move it from F to S)
    until F is empty

Each pass fixes at least one actuator, so there are at most n_a passes. A
fixed actuator is never released, which is why the method can miss a
feasible request (unlike an active-set or QP method). When the free columns
can no longer produce the rest, ``(.)^+`` gives its least-squares part.

PX4's ``ControlAllocationSequentialDesaturation`` desaturates along fixed
multicopter axes (thrust, then yaw), which has no counterpart for a general
J_a^T; the redistribution above is the general form.
"""

from __future__ import annotations

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.allocation.baselines._base import BaselineAllocator, weighted_min_norm
from hctctrl.allocation.result import AllocationStatus


def redistributed_pinv(jat: FloatArray, f_q: FloatArray, lower: FloatArray, upper: FloatArray,
                       weights: FloatArray, f_ref: FloatArray, free: np.ndarray | None = None
                       ) -> tuple[FloatArray, int]:
    """The redistributed pseudo-inverse of the module notes: ``(f_a, passes)``.

    Parameters
    ----------
    jat : numpy.ndarray
        J_a^T (n_q, k).
    f_q : numpy.ndarray
        Request (n_q,) [N, N m].
    lower, upper : numpy.ndarray
        Bounds (k,) [N, N m].
    weights : numpy.ndarray
        Diagonal of W (k,) [1/N^2, 1/(N m)^2].
    f_ref : numpy.ndarray
        Preferred command (k,) [N, N m].
    free : numpy.ndarray, optional
        Actuators free at the start (k,) bool; the others are held at ``f_ref``.
        Default: all.

    Returns
    -------
    f_a : numpy.ndarray
        The command (k,), within the bounds on the actuators that were free.
    passes : int
        Pseudo-inverse solves.
    """
    isw = 1.0 / np.sqrt(weights)
    free = np.ones(f_ref.shape[0], dtype=bool) if free is None else free.copy()
    x = f_ref.copy()
    passes = 0
    while free.any():
        passes += 1
        x[free] = f_ref[free]
        r = f_q - jat @ x
        x[free] += weighted_min_norm(jat[:, free], r, isw[free])
        below = free & (x < lower)
        above = free & (x > upper)
        if not (below.any() or above.any()):
            break
        x[below] = lower[below]
        x[above] = upper[above]
        free &= ~(below | above)
    return x, passes


class RedistributedPseudoInverse(BaselineAllocator):
    """Redistributed (sequentially desaturated) weighted pseudo-inverse (Bordignon, PX4).

    Same parameters and call as :class:`~hctctrl.allocation.baselines.BaselineAllocator`;
    ``iterations`` in the result is the number of pseudo-inverse passes.
    """

    method = "redistributed"
    inexact_status = AllocationStatus.SATURATED

    def _solve(self, jat: FloatArray, fq: FloatArray) -> tuple[FloatArray, int, str]:
        x, passes = redistributed_pinv(jat, fq, self._lower, self._upper, self.weights,
                                       self._base, self._available)
        return x, passes, ""
