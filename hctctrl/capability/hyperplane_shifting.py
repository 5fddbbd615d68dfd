"""The zonotope ``{A f : lower <= f <= upper}`` in H-representation by hyperplane shifting.

Method (Bouchard, Gosselin and Moore 2010; Gouttefarde and Krut 2010; paper
refs. [20], [21]): write ``f = c + r * t`` with ``c = (lower + upper) / 2``,
``r = (upper - lower) / 2`` and ``t`` in the unit box, so the set is the
zonotope with centre ``A c`` and generators ``g_j = r_j a_j``. Every facet is
parallel to ``n - 1`` linearly independent generators; its unit normal ``e`` is
their generalised cross product, and the facet is the hyperplane shifted to
the support value ``e . A c + sum_j |e . g_j|`` (and the same for ``-e``).

All ``C(m, n-1)`` combinations are processed at once with batched
determinants (cofactor expansion). Combinations whose columns are dependent
give a zero normal and are skipped; normals found several times (more than
``n - 1`` generators in one plane) are merged with a relative tolerance.

Degenerate input, handled explicitly:

* zero columns and actuators with ``lower == upper`` (no generator) only shift
  the centre;
* parallel columns are dependent pairs, skipped as above;
* ``rank(A) < n``: the set is flat (it has no interior in R^n);
  :class:`~hctctrl.exceptions.CapabilityError` says so, with the rank;
* ``lower > upper``: :class:`~hctctrl.exceptions.CapabilityError`.
"""

from __future__ import annotations

from functools import lru_cache
from itertools import combinations
from typing import Any

import numpy as np

from hctctrl._validation import FloatArray, as_matrix, as_vector
from hctctrl.capability.polytope import HPolytope
from hctctrl.exceptions import CapabilityError

#: Relative tolerance below which a combination's normal counts as zero.
DEGENERATE_TOL = 1e-10
#: Relative tolerance under which two unit normals are merged.
MERGE_TOL = 1e-9


@lru_cache(maxsize=64)
def _combinations(m: int, k: int) -> np.ndarray:
    return np.array(list(combinations(range(m), k)), dtype=np.intp).reshape(-1, k)


def _normals_of_combinations(unit: FloatArray) -> FloatArray:
    """Unit normals (K, n) to every (n-1)-subset of the unit columns of ``unit`` (n, m).

    Rows of dependent subsets are zero. n = 2 and 3 use the perpendicular and the
    cross product; larger n solve ``B x = -c`` for ``V = [B | c]`` in one batch
    (the normal is ``(x, 1)``), with an SVD for the few subsets whose ``B`` is
    singular.
    """
    n, m = unit.shape
    if n == 2:
        return np.stack([-unit[1], unit[0]], axis=1)
    combos = _combinations(m, n - 1)
    if n == 3:
        x, y = unit[:, combos[:, 0]], unit[:, combos[:, 1]]
        e = np.empty((combos.shape[0], 3))
        e[:, 0] = x[1] * y[2] - x[2] * y[1]
        e[:, 1] = x[2] * y[0] - x[0] * y[2]
        e[:, 2] = x[0] * y[1] - x[1] * y[0]
    else:
        vecs = unit.T[combos]  # (K, n-1, n)
        e = np.empty((vecs.shape[0], n))
        # e is orthogonal to the rows of V = [B | c]: e ~ (-B^-1 c, 1) where B is regular
        try:
            x = np.linalg.solve(vecs[:, :, : n - 1], vecs[:, :, n - 1 :])[:, :, 0]
            good = np.einsum("kj,kj->k", x, x) < 1e16
        except np.linalg.LinAlgError:  # some B exactly singular: screen with det first
            good = np.abs(np.linalg.det(vecs[:, :, : n - 1])) > 1e-8
            x = np.zeros((vecs.shape[0], n - 1))
            if np.any(good):
                x[good] = np.linalg.solve(vecs[good, :, : n - 1], vecs[good, :, n - 1 :])[:, :, 0]
        e[:, : n - 1] = -x
        e[:, n - 1] = 1.0
        e /= np.sqrt(np.einsum("kj,kj->k", e, e))[:, None]
        resid = np.abs(np.einsum("kij,kj->ki", vecs, e)).max(axis=1)
        good &= resid <= 1e-9
        rest = np.nonzero(~good)[0]
        if rest.size:  # B singular or nearly: null vector from the SVD, if V has full rank
            e[rest] = 0.0
            _, sv, vt = np.linalg.svd(vecs[rest])
            full = sv[:, -1] > DEGENERATE_TOL
            e[rest[full]] = vt[full, -1, :]
    length = np.sqrt(np.einsum("ij,ij->i", e, e))
    ok = length > DEGENERATE_TOL
    e /= np.where(ok, length, 1.0)[:, None]
    e[~ok] = 0.0
    return e


def _unique_directions(e: FloatArray) -> FloatArray:
    """Drop zero rows, fix each row's sign, merge rows equal within MERGE_TOL.

    The sign makes ``e . p > 0`` for a fixed generic probe ``p``; rows sorted by
    ``e . p`` put equal rows next to each other, so each row is compared with
    the previous one.
    """
    key = e @ _probe(e.shape[1])
    live = key != 0.0
    if not np.all(live):
        e, key = e[live], key[live]
    if e.shape[0] <= 1:
        return e
    order = np.argsort(np.abs(key))
    e = e[order] * np.sign(key[order])[:, None]
    d = e[1:] - e[:-1]
    keep = np.ones(e.shape[0], dtype=bool)
    keep[1:] = np.einsum("ij,ij->i", d, d) > MERGE_TOL * MERGE_TOL
    return e[keep]


@lru_cache(maxsize=16)
def _probe(n: int) -> np.ndarray:
    return np.random.default_rng(12345).standard_normal(n)


def facet_normals(a: FloatArray) -> FloatArray:
    """Unit facet normals (k, n) of the zonotope spanned by the columns of ``a`` (n, m).

    Only one of each ``+-e`` pair is returned; no validation (internal).
    """
    n, m = a.shape
    if n == 1:
        return np.ones((1, 1))
    if m < n - 1:
        return np.zeros((0, n))
    unit = a / np.sqrt(np.einsum("ij,ij->j", a, a))
    return _unique_directions(_normals_of_combinations(unit))


def _interval_rows(mask: np.ndarray) -> np.ndarray:
    """Rows whose columns touch no other row: 1-D factors of the zonotope (n,) bool."""
    shared = mask.sum(axis=0) > 1
    return ~(mask & shared[None, :]).any(axis=1) & mask.any(axis=1)


def hyperplane_shifting(A: Any, lower: Any, upper: Any) -> HPolytope:
    """H-representation of ``{A f : lower <= f <= upper}`` (the paper's F_q, eq. 16).

    Parameters
    ----------
    A : array_like, shape (n, m)
        Linear map, e.g. J_a^T(q) (n_q, n_a).
    lower, upper : array_like, shape (m,)
        Box bounds on ``f`` (actuator limits [N, N m]).

    Returns
    -------
    HPolytope
        Unit normals and offsets; ``2 * C(m, n-1)`` facets for generic ``A``.

    Raises
    ------
    CapabilityError
        On bad shapes or values, ``lower > upper``, or ``rank(A) < n`` (flat set).
    """
    a = as_matrix("A", A, error=CapabilityError)
    n, m = a.shape
    lo = as_vector("lower", lower, m, CapabilityError)
    hi = as_vector("upper", upper, m, CapabilityError)
    bad = np.nonzero(lo > hi)[0]
    if bad.size:
        j = int(bad[0])
        raise CapabilityError(
            f"lower[{j}] = {lo[j]} is above upper[{j}] = {hi[j]}; swap them or fix the bounds"
        )
    return zonotope_hrep(a, lo, hi)


def _flat(n: int, rank_hint: str) -> CapabilityError:
    return CapabilityError(
        f"the set {{A f : lower <= f <= upper}} is flat: its generators span {rank_hint} < "
        f"n = {n} (zero columns, lower == upper, or too few independent actuators); it has "
        "no interior, so no H-representation with n-dimensional facets"
    )


def zonotope_hrep(a: FloatArray, lo: FloatArray, hi: FloatArray) -> HPolytope:
    """:func:`hyperplane_shifting` without input validation (for internal hot paths).

    Rows whose columns touch no other row (in a UVMS's J_a^T, one row per joint
    torque) are 1-D factors of the set: the zonotope is the product of the rest
    and these intervals, so only the rest goes through the combinations. The
    facets are the same, found from far fewer combinations.
    """
    n = a.shape[0]
    centre = a @ (0.5 * (lo + hi))
    gens = a * (0.5 * (hi - lo))
    absg = np.abs(gens)
    scale = float(absg.max()) if gens.size else 0.0
    live = absg > 1e-12 * max(scale, 1e-300)
    keep = live.any(axis=0)
    if not keep.all():
        gens, live = gens[:, keep], live[:, keep]
    single = _interval_rows(live)  # e.g. joint-torque rows of J_a^T
    if not single.any():
        e = facet_normals(gens) if gens.shape[1] >= n - 1 else np.zeros((0, n))
        if e.shape[0] == 0:
            raise _flat(n, "fewer independent directions")
        h = np.abs(e @ gens).sum(axis=1)
    else:
        rows = np.nonzero(~single)[0]
        srows = np.nonzero(single)[0]
        e = np.zeros((0, n))
        h = np.zeros(0)
        if rows.size:
            block = gens[rows]
            block = block[:, live[rows].any(axis=0)]
            e_sub = facet_normals(block) if block.shape[1] >= rows.size - 1 else e[:, :0]
            if e_sub.shape[0] == 0:
                raise _flat(n, "fewer independent directions")
            e = np.zeros((e_sub.shape[0], n))
            e[:, rows] = e_sub
            h = np.abs(e_sub @ block).sum(axis=1)
        eye = np.zeros((srows.size, n))
        eye[np.arange(srows.size), srows] = 1.0
        e = np.concatenate([e, eye])
        h = np.concatenate([h, np.abs(gens[srows]).sum(axis=1)])
    if h.min() <= 1e-12 * max(scale, 1e-300):  # a normal orthogonal to every generator
        raise _flat(n, f"rank {int(np.linalg.matrix_rank(gens)) if gens.size else 0}")
    ec = e @ centre
    return HPolytope.trusted(np.concatenate([e, -e]), np.concatenate([ec + h, -ec + h]))
