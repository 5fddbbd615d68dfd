"""Compiled kernel of :func:`hctctrl.allocation.face.face_through` (the face of F_q through p).

One call replaces about 25 small numpy calls (their dispatch, not their
arithmetic, dominated a scaled request). The method and the
tolerances are documented in :mod:`hctctrl.allocation.face`. Imported when
the scale mode first runs, cached on disk by numba. No validation here.
"""

from __future__ import annotations

import numba as nb
import numpy as np

#: Return codes of :func:`face_kernel`.
UNIQUE, REDUCED, NO_FACET, DISAGREE, APART, SINGULAR, OUTSIDE_BOX = 0, 1, -1, -2, -3, -4, -5


@nb.njit(cache=True, nogil=True, error_model="numpy")
def face_kernel(jat, normals, offsets, lower, upper, p, bind_tol, parallel_tol, x
                ):  # pragma: no cover - compiled
    """Fixed actuators into ``x``; the reduced equality; the unique command when there is one.

    Returns ``(code, facets, free, a, b)``: ``code`` one of the constants
    above, ``facets`` the binding facets, ``free`` the free actuators'
    indices, ``a``/``b`` the reduced equality ``N^T J_F u_F = N^T t``. With
    ``UNIQUE`` the free actuators of ``x`` are filled too (inside the box to
    1e-9 of its range, then clipped).
    """
    nq, n = jat.shape
    nf = normals.shape[0]
    empty_i = np.zeros(0, dtype=np.int64)
    empty_a = np.zeros((0, 0))
    empty_b = np.zeros(0)
    bind = np.empty(nf, dtype=np.int64)
    k = 0
    for r in range(nf):
        ep = 0.0
        for j in range(nq):
            ep += normals[r, j] * p[j]
        if offsets[r] - ep <= bind_tol * (abs(offsets[r]) + abs(ep)):
            bind[k] = r
            k += 1
    if k == 0:
        return NO_FACET, 0, empty_i, empty_a, empty_b
    side = np.zeros(n, dtype=np.int8)  # 1 at upper, -1 at lower, 2 pinned, 0 free
    for i in range(n):
        if upper[i] <= lower[i]:
            side[i] = 2
            continue
        col = 0.0
        for j in range(nq):
            col += jat[j, i] * jat[j, i]
        col = parallel_tol * np.sqrt(col)
        for kk in range(k):
            s = 0.0
            for j in range(nq):
                s += normals[bind[kk], j] * jat[j, i]
            want = 1 if s > col else (-1 if s < -col else 0)
            if want != 0:
                if side[i] != 0 and side[i] != want:
                    return DISAGREE, k, empty_i, empty_a, empty_b
                side[i] = want
    nfree = 0
    for i in range(n):
        if side[i] == 0:
            nfree += 1
            x[i] = 0.0
        else:
            x[i] = upper[i] if side[i] == 1 else lower[i]
    free = np.empty(nfree, dtype=np.int64)
    m = 0
    for i in range(n):
        if side[i] == 0:
            free[m] = i
            m += 1
    # N: orthonormal complement of the binding normals (they may be dependent)
    nb_ = np.empty((k, nq))
    for kk in range(k):
        nb_[kk] = normals[bind[kk]]
    _, sv, vt = np.linalg.svd(nb_)
    rank = 0
    for s in sv:
        if s > 1e-9 * sv[0]:
            rank += 1
    t = p - jat @ x
    size = np.max(np.abs(p)) + np.max(np.abs(jat) @ np.abs(x))
    for kk in range(rank):  # t must lie in the binding facets' common hyperplanes
        s = 0.0
        for j in range(nq):
            s += vt[kk, j] * t[j]
        if abs(s) > parallel_tol * max(1.0, size):
            return APART, k, empty_i, empty_a, empty_b
    rows = nq - rank
    basis = np.ascontiguousarray(vt[rank:])  # (rows, n_q)
    a = np.empty((rows, nfree))
    for r in range(rows):
        for c in range(nfree):
            s = 0.0
            for j in range(nq):
                s += basis[r, j] * jat[j, free[c]]
            a[r, c] = s
    b = basis @ t
    if nfree != rows:
        return REDUCED, k, free, a, b
    if nfree:
        if abs(np.linalg.det(a)) == 0.0:
            return SINGULAR, k, free, a, b
        y = np.linalg.solve(a, b)
        for c in range(nfree):
            i = free[c]
            span = max(1.0, upper[i] - lower[i])
            if y[c] < lower[i] - 1e-9 * span or y[c] > upper[i] + 1e-9 * span:
                return OUTSIDE_BOX, k, free, a, b
            x[i] = min(max(y[c], lower[i]), upper[i])
    return UNIQUE, k, free, a, b


def warm_up() -> None:
    """Compile (or load from numba's disk cache) :func:`face_kernel` now, not in the loop."""
    one = np.ones(1)
    normals, offsets = np.array([[1.0], [-1.0]]), np.ones(2)
    normals.setflags(write=False)  # as the pre-check publishes them (F_q's arrays)
    offsets.setflags(write=False)
    face_kernel(np.ones((1, 1)), normals, offsets, -one, one, one, 1e-9, 1e-8, np.zeros(1))
