"""Independent optimality checks for the allocator's QPs (KKT certificates, scipy solvers).

Nothing here uses hctctrl's solvers: multipliers come from scipy's bounded
least squares, reference optima from scipy's SLSQP and BVLS.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog, lsq_linear, minimize


def kkt_residual(hessian, g, a, b, lower, upper, x, active_tol=1e-7):
    """Largest relative violation of the KKT conditions of the box-and-equality QP at ``x``.

    Stationarity ``H x + g + A^T lam - nu_l + nu_u = 0`` with ``nu >= 0`` only
    on the active bounds, found by scipy's bounded least squares; returns
    ``max(stationarity, primal)`` relative to the size of the gradient and of
    ``b``.
    """
    grad = hessian @ x + g
    span = np.maximum(1.0, upper - lower)
    at_lo = x <= lower + active_tol * span
    at_hi = x >= upper - active_tol * span
    cols = [a.T]
    bounds_lo, bounds_hi = [-np.inf] * a.shape[0], [np.inf] * a.shape[0]
    for mask, sign in ((at_lo, -1.0), (at_hi, 1.0)):
        idx = np.nonzero(mask)[0]
        block = np.zeros((x.size, idx.size))
        block[idx, np.arange(idx.size)] = sign
        cols.append(block)
        bounds_lo += [0.0] * idx.size
        bounds_hi += [np.inf] * idx.size
    m = np.hstack(cols)
    scale = max(1.0, float(np.max(np.abs(grad))), float(np.max(np.abs(g))))
    if m.shape[1]:
        sol = lsq_linear(m, -grad, bounds=(bounds_lo, bounds_hi), method="bvls", tol=1e-14)
        stat = float(np.max(np.abs(m @ sol.x + grad)))
    else:
        stat = float(np.max(np.abs(grad)))
    primal = float(np.max(np.abs(a @ x - b))) if b.size else 0.0
    primal = max(primal / max(1.0, float(np.max(np.abs(b)))) if b.size else 0.0,
                 float(max(0.0, np.max(lower - x), np.max(x - upper))))
    return max(stat / scale, primal)


def slsqp_optimum(prob):
    """The same QP solved by scipy's SLSQP from the box centre (a general NLP solver).

    SLSQP works on the box scaled to ``[-1, 1]`` (``f = c + s u``): thrust in
    hundreds and tension in thousands of newtons left it at its iteration
    limit, unconverged, after about 1,000 iterations; scaled, it converges
    (asserted) in tens.
    """
    c = 0.5 * (prob.lower + prob.upper)
    s = 0.5 * (prob.upper - prob.lower)
    s = np.where(s > 0.0, s, 1.0)  # a failed actuator (lower == upper) stays at u = 0
    h = s[:, None] * prob.H * s[None, :]
    g = s * (prob.H @ c + prob.g)
    a, b = prob.A * s[None, :], prob.b - prob.A @ c
    lo, hi = (prob.lower - c) / s, (prob.upper - c) / s
    cons = [{"type": "eq", "fun": lambda u: a @ u - b, "jac": lambda u: a}]
    res = minimize(lambda u: 0.5 * u @ h @ u + g @ u, np.zeros_like(c), jac=lambda u: h @ u + g,
                   bounds=list(zip(lo, hi)), constraints=cons,
                   method="SLSQP", options={"ftol": 1e-12, "maxiter": 1000})
    assert res.success, f"SLSQP's reference did not converge: {res.message}"
    return c + s * res.x


def least_squares_optimum(hessian, g, jat, f_q, lower, upper, priority, rho):
    """Argmin 1/2 f'Hf + g'f + rho/2 (Jf - f_q)' P (Jf - f_q) over the box (diagonal H), by BVLS.

    The slack is eliminated (not the allocator's formulation): a bounded linear
    least-squares problem ``||M f - c||^2``, solved exactly by scipy.
    """
    hd = np.diag(hessian)
    sq = np.sqrt(hd)
    m = np.vstack([np.diag(sq), np.sqrt(rho * priority)[:, None] * jat])
    c = np.concatenate([-g / sq, np.sqrt(rho * priority) * f_q])
    fixed = upper - lower <= 0.0  # failed actuators (lower == upper): eliminated
    x = np.where(fixed, lower, 0.0)
    free = ~fixed
    c = c - m[:, fixed] @ x[fixed]
    x[free] = lsq_linear(m[:, free], c, bounds=(lower[free], upper[free]), method="bvls",
                         tol=1e-14).x
    return x


def least_squares_cost(hessian, g, jat, f_q, priority, rho, f):
    """The least-squares objective at ``f``."""
    s = jat @ f - f_q
    return 0.5 * f @ hessian @ f + g @ f + 0.5 * rho * s @ (priority * s)


def largest_scale(jat, f_q, lower, upper):
    """Max t in [0, 1] with t f_q = J f, f in the box: an LP (HiGHS via scipy)."""
    n = jat.shape[1]
    c = np.zeros(n + 1)
    c[-1] = -1.0
    a_eq = np.hstack([jat, -f_q[:, None]])
    res = linprog(c, A_eq=a_eq, b_eq=np.zeros(jat.shape[0]),
                  bounds=list(zip(lower, upper)) + [(0.0, 1.0)], method="highs")
    return float(res.x[-1]) if res.status == 0 else float("nan")


def rel(x, ref):
    """Largest entry of ``|x - ref|`` relative to ``max(1, max |ref|)``."""
    return float(np.max(np.abs(x - ref)) / max(1.0, float(np.max(np.abs(ref)))))


def kkt_holds(p, x) -> bool:
    """Whether ``x`` passes :func:`check_kkt`."""
    try:
        check_kkt(p, x)
    except AssertionError:
        return False
    return True


def lp_feasible(p):
    """Whether the QP ``p`` has a feasible point (an LP, HiGHS)."""
    r = linprog(np.zeros(p.H.shape[0]), A_eq=p.A, b_eq=p.b,
                bounds=list(zip(p.lower, p.upper)), method="highs")
    return r.status == 0


def check_kkt(p, x, tol=1e-8):
    """Independent KKT check of ``x``: bounds, equality, and multipliers found by an LP.

    The LP looks for equality multipliers ``y`` with ``grad - A^T y`` zero on
    the free variables, >= 0 at a lower bound and <= 0 at an upper one (each
    to 1e-7 of the gradient's size); it exists exactly when ``x`` is optimal.
    """
    lo, hi = p.lower, p.upper
    assert np.all(x >= lo) and np.all(x <= hi)
    scale = max(1.0, float(np.max(np.abs(p.b))))
    assert p.equality_residual(x) <= tol * scale
    grad = p.H @ x + p.g
    eps = 1e-7 * (np.abs(grad) + np.abs(p.H @ x).max() + 1.0)
    near_lo = x <= lo + 1e-9 * (1 + np.abs(lo))
    near_hi = x >= hi - 1e-9 * (1 + np.abs(hi))
    fixed = lo == hi
    # (A^T y)_j <= grad_j + eps_j where z_j >= 0 may hold (at a lower bound or free) ...
    up = ~fixed & ~near_hi | near_lo
    # ... and (A^T y)_j >= grad_j - eps_j where z_j <= 0 may hold (at an upper bound or free)
    down = ~fixed & ~near_lo | near_hi
    a_ub = np.vstack([p.A.T[up & ~fixed], -p.A.T[down & ~fixed]])
    b_ub = np.concatenate([(grad + eps)[up & ~fixed], (eps - grad)[down & ~fixed]])
    r = linprog(np.zeros(p.A.shape[0]), A_ub=a_ub, b_ub=b_ub,
                bounds=[(None, None)] * p.A.shape[0], method="highs")
    assert r.status == 0, "no sign-correct multipliers: x is not optimal"


def check_optimal_allocation(prob, res, fq):
    """Assert that ``res`` is the optimum of ``prob`` (KKT, and SLSQP's objective not beaten).

    ``res`` is an :class:`~hctctrl.allocation.AllocationResult` for the feasible
    request ``fq``; returns the command and SLSQP's reference optimum.
    """
    from hctctrl.allocation import AllocationStatus

    assert res.status is AllocationStatus.OPTIMAL, res.note
    x = np.array(res.f_a)
    assert kkt_residual(prob.H, prob.g, prob.A, prob.b, prob.lower, prob.upper, x) < 1e-5
    ref = slsqp_optimum(prob)
    assert prob.equality_residual(ref) < 1e-6 * max(1.0, np.max(np.abs(fq)))
    assert prob.objective(x) <= prob.objective(ref) + 1e-7 * max(1.0, abs(prob.objective(ref)))
    return x, ref


def lp_alpha(jat, lo, hi, je, h, s):
    """Min and max alpha with J_a^T f_a = h + J_e^T alpha s, lo <= f_a <= hi (HiGHS)."""
    n, m = jat.shape
    a_eq = np.hstack([jat, -(je.T @ s)[:, None]])
    bounds = [(lo[j], hi[j]) for j in range(m)] + [(None, None)]
    out = []
    for sign in (1.0, -1.0):
        c = np.zeros(m + 1)
        c[-1] = sign
        r = linprog(c, A_eq=a_eq, b_eq=h, bounds=bounds, method="highs")
        if r.status == 2:
            return np.nan, np.nan
        out.append(-sign * np.inf if r.status == 3 else r.x[-1])
    return out[0], out[1]
