"""Compiled (numba) helpers of the allocator's tick: the linear term, the pre-check, clipping.

Imported when the first :class:`~hctctrl.allocation.Allocator` is built (not
by ``import hctctrl``) and cached on disk by numba. Each kernel replaces a
handful of small numpy calls whose dispatch, not their arithmetic, dominated
the tick; the kernels on the allocator's model and data (the tick, the
general path's front) are in :mod:`hctctrl.allocation._tick`. No validation
here: the allocator interprets the return values.
"""

from __future__ import annotations

import math

import numba as nb


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def linear_term(q, f_q, neg_wf, r, f_prev, g):  # pragma: no cover - compiled
    """``g = -W f_ref - R f_prev`` in place; returns ``f_q . f_q``, NaN if q or f_q is not finite.

    ``neg_wf`` is ``-W f_ref`` (precomputed), ``r`` the diagonal of R.
    """
    s = 0.0
    for i in range(q.shape[0]):
        s += q[i] * q[i]
    fq2 = 0.0
    for i in range(f_q.shape[0]):
        fq2 += f_q[i] * f_q[i]
    if not math.isfinite(s + fq2):
        return math.nan
    for i in range(g.shape[0]):
        g[i] = neg_wf[i] - r[i] * f_prev[i]
    return fq2


@nb.njit(cache=True, nogil=True, error_model="numpy")
def hausdorff_bound(j, j_ref, bmax):  # pragma: no cover - compiled
    """``delta = sum_ij |J_ij - J_ref,ij| b_j``: bound on the distance between the zonotopes."""
    delta = 0.0
    for i in range(j.shape[0]):
        for k in range(j.shape[1]):
            delta += abs(j[i, k] - j_ref[i, k]) * bmax[k]
    return delta


@nb.njit(cache=True, nogil=True, error_model="numpy")
def min_slack(normals, offsets, f_q, slack):  # pragma: no cover - compiled
    """``slack = d - C f_q`` in place; returns its minimum (+inf for no facet)."""
    low = math.inf
    for i in range(normals.shape[0]):
        v = offsets[i]
        for k in range(normals.shape[1]):
            v -= normals[i, k] * f_q[k]
        slack[i] = v
        if v < low:
            low = v
    return low


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def clip_and_residual(x, lower, upper, j, f_q, achieved):  # pragma: no cover - compiled
    """Clip ``x`` to the box in place, ``achieved = J x``; returns ``|J x - f_q|^2``.

    Returns NaN when ``x`` holds a NaN (a solver failure), so that the caller's
    ``<=`` test fails.
    """
    for k in range(x.shape[0]):
        v = x[k]
        if v != v:
            return math.nan
        if v < lower[k]:
            v = lower[k]
        elif v > upper[k]:
            v = upper[k]
        x[k] = v
    d2 = 0.0
    for i in range(j.shape[0]):
        a = 0.0
        for k in range(j.shape[1]):
            a += j[i, k] * x[k]
        achieved[i] = a
        e = a - f_q[i]
        d2 += e * e
    return d2


@nb.njit(cache=True, nogil=True, error_model="numpy")
def stack_bounds(lower, upper, b, bl, bu):  # pragma: no cover - compiled
    """``bl = [lower; b]``, ``bu = [upper; b]`` in place (box rows, then equality rows)."""
    n = lower.shape[0]
    for i in range(n):
        bl[i] = lower[i]
        bu[i] = upper[i]
    for i in range(b.shape[0]):
        bl[n + i] = b[i]
        bu[n + i] = b[i]
