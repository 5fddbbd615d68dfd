"""The F_q pre-check's bound: delta is never below the true Hausdorff distance.

The verdicts "inside" and "outside" are exact only if
``delta = sum_j ||J_j - J_ref,j||_1 max|b_j|`` bounds the Hausdorff distance
between the zonotopes ``Z(J) = {J f : f in box}`` and ``Z(J_ref)``. The
distance is computed here exactly and independently: it is attained at a
vertex of one zonotope (the distance to a convex set is convex), each
vertex's distance to the other zonotope is a bounded least-squares problem
(scipy's BVLS).
"""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import lsq_linear

from hctctrl.allocation.precheck import FqPrecheck


def _hausdorff(j1, j2, lo, hi):
    def one_way(a, b):
        worst = 0.0
        for corner in itertools.product(*zip(lo, hi)):
            v = a @ np.array(corner)
            sol = lsq_linear(b, v, bounds=(lo, hi), method="bvls", tol=1e-13)
            worst = max(worst, float(np.linalg.norm(b @ sol.x - v)))
        return worst

    return max(one_way(j1, j2), one_way(j2, j1))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000), n_q=st.integers(2, 3), n_a=st.integers(3, 6),
       step=st.sampled_from([1e-3, 1e-2, 0.1, 0.5]))
def test_delta_bounds_the_hausdorff_distance(seed, n_q, n_a, step):
    rng = np.random.default_rng(seed)
    j_ref = rng.standard_normal((n_q, n_a))
    j = j_ref + step * rng.standard_normal((n_q, n_a))
    lo = -rng.uniform(0.0, 50.0, n_a)
    hi = rng.uniform(1.0, 100.0, n_a)
    pre = FqPrecheck(lo, hi)
    pre.check(j_ref, np.zeros(n_q))  # F_q computed at J_ref
    assert pre.refreshes == 1
    pre.refresh_tol = np.inf  # keep F_q at J_ref: only the bound is under test
    pre.check(j, np.zeros(n_q))
    assert pre.refreshes == 1
    exact = _hausdorff(j, j_ref, lo, hi)
    assert pre.delta >= exact * (1.0 - 1e-9) - 1e-9, (pre.delta, exact)
