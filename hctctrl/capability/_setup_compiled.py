"""Compiled loop of :func:`hctctrl.capability.batch_setup.batch_setup` (planar systems).

A module-level function, so that numba's disk cache finds it again in the
next process: defined inside a function, it captured the model's kernels as
closure cells, whose serialised form differs from one process to the next,
and numba compiled it anew (and added a cache entry) in every process.
Imported when a batch first runs. No validation here.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from hctctrl.model._compiled import planar_fill
from hctctrl.model._compiled_dynamics import terms


@nb.njit(cache=True, nogil=True)
def planar_batch(chain, qs, tw, anchors, attach, jat, je, h):  # pragma: no cover - compiled
    """Fill ``jat``, ``je``, ``h`` at every row of ``qs``; ``(-1, -1)`` or ``(row, code)``.

    ``code`` is :func:`hctctrl.model._compiled.planar_fill`'s failure code at
    the first row where it failed (a cable of zero length).
    """
    nq = qs.shape[1]
    zero = np.zeros(nq)
    mm = np.empty((nq, nq))
    x_e, jd = np.empty(2), np.empty(2)
    for i in range(qs.shape[0]):
        code = planar_fill(qs[i], tw, anchors, attach, jat[i])
        if code != -1:
            return i, code
        terms(chain, qs[i], zero, True, mm, h[i], x_e, je[i], jd)
    return -1, -1
