"""The face QP's exact finish from a wrong active set, against DAQP and scipy's KKT test."""

from __future__ import annotations

import daqp
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from qp_checks import kkt_residual

from hctctrl.allocation.face import certified_on_active_set


def _face_qp(seed: int):
    """A random strictly convex QP of the face's form: diagonal H, equalities, a box."""
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(4, 14)), int(rng.integers(1, 4))
    hessian = np.diag(rng.uniform(0.5, 5.0, n))
    g = rng.standard_normal(n) * 20.0
    a = rng.standard_normal((m, n))
    lower, upper = -rng.uniform(10.0, 100.0, n), rng.uniform(10.0, 100.0, n)
    b = a @ rng.uniform(lower, upper)  # the box meets the equalities
    return rng, hessian, g, a, b, lower, upper


def _daqp(hessian, g, a, b, lower, upper):
    n, m = g.size, b.size
    blower = np.concatenate([lower, b])
    bupper = np.concatenate([upper, b])
    sense = np.concatenate([np.zeros(n), 5 * np.ones(m)]).astype(np.int32)  # 5: equality
    x, _, exitflag, _ = daqp.solve(hessian, g, a, bupper, blower, sense)
    return np.asarray(x), exitflag


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 100_000))
def test_the_finish_reaches_the_optimum_from_a_wrong_guess(seed):
    """From a guess whose active set is wrong, the finish returns DAQP's optimum.

    The guess: a random box point with about 40 % of its actuators put at a
    random bound; the answer must also pass scipy's KKT test.
    """
    rng, hessian, g, a, b, lower, upper = _face_qp(seed)
    ref, flag = _daqp(hessian, g, a, b, lower, upper)
    assert flag == 1
    guess = rng.uniform(lower, upper)
    wrong = rng.random(g.size) < 0.4
    guess[wrong] = np.where(rng.random(int(wrong.sum())) < 0.5, lower[wrong], upper[wrong])
    x = certified_on_active_set(hessian, g, a, b, lower, upper, guess)
    assert x is not None  # the step limit 2 n + 4 is ample for these sizes
    span = np.maximum(1.0, upper - lower)
    assert np.max(np.abs(x - ref) / span) < 1e-9
    assert kkt_residual(hessian, g, a, b, lower, upper, x) < 1e-9


def test_the_finish_refuses_an_infeasible_face():
    """No box point meets the equalities: no answer, rather than a wrong one."""
    hessian, g = np.eye(2), np.zeros(2)
    a, b = np.array([[1.0, 1.0]]), np.array([5.0])
    lower, upper = -np.ones(2), np.ones(2)
    assert certified_on_active_set(hessian, g, a, b, lower, upper, np.zeros(2)) is None
