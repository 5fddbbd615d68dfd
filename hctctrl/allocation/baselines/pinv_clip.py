"""Weighted pseudo-inverse, then each actuator clipped on its own.

What ArduSub's motor mixer and uuv_simulator's thruster manager do (a fixed
thruster allocation matrix inverted once, each thruster command saturated by
its own limit), and the "closed-form" force distribution of cable robots
(Pott 2009: a pseudo-inverse around a mean tension), with the allocator's
weights and preferred command:

    f* = f_ref + W^-1 J^T (J W^-1 J^T)^-1 (f_q - J f_ref)
       = argmin (f - f_ref)^T W (f - f_ref)  subject to  J f = f_q
    f_a = clip(f*, lower, upper)

``J = J_a^T(q)`` at every call (the cables turn with q). When no actuator
saturates, ``f_a`` reproduces ``f_q`` exactly; when one does, the clipped
share is simply lost: nothing redistributes it.
"""

from __future__ import annotations

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.allocation.baselines._base import BaselineAllocator, weighted_min_norm
from hctctrl.allocation.result import AllocationStatus


def pinv_solution(jat: FloatArray, f_q: FloatArray, weights: FloatArray, f_ref: FloatArray
                  ) -> FloatArray:
    """``f*`` of the module notes, before clipping.

    Parameters
    ----------
    jat : numpy.ndarray
        J_a^T (n_q, k).
    f_q : numpy.ndarray
        Request (n_q,) [N, N m].
    weights : numpy.ndarray
        Diagonal of W (k,) [1/N^2, 1/(N m)^2].
    f_ref : numpy.ndarray
        Preferred command (k,) [N, N m].

    Returns
    -------
    numpy.ndarray
        ``f*`` (k,) [N, N m]; the method's command is ``clip(f*, lower, upper)``.
    """
    return f_ref + weighted_min_norm(jat, f_q - jat @ f_ref, 1.0 / np.sqrt(weights))


class PseudoInverseClip(BaselineAllocator):
    """Weighted pseudo-inverse plus per-actuator clipping (ArduSub, uuv_simulator).

    Same parameters and call as :class:`~hctctrl.allocation.baselines.BaselineAllocator`.
    A failed actuator (:meth:`set_available`) is left out of the pseudo-inverse
    and held at 0.
    """

    method = "pinv-clip"
    inexact_status = AllocationStatus.SATURATED

    def _solve(self, jat: FloatArray, fq: FloatArray) -> tuple[FloatArray, int, str]:
        if self._all:
            return pinv_solution(jat, fq, self.weights, self.f_ref), 1, ""
        m = self._available
        raw = self._base.copy()
        raw[m] = pinv_solution(jat[:, m], fq, self.weights[m], self.f_ref[m])
        return raw, 1, ""
