"""Compiled (numba) kernel of the dual semismooth Newton solver (``dualnewton`` backend).

The problem, with a *diagonal* positive Hessian ``D``::

    minimise    1/2 x^T D x + g^T x
    subject to  A x = b,   lower <= x <= upper

Its Lagrange dual is a concave, piecewise-quadratic, C^1 function of the
``m = A.shape[0]`` multipliers ``y``::

    theta(y) = min_{lower <= x <= upper} 1/2 x^T D x + g^T x - y^T (A x - b)

minimised over the box by ``x(y) = clip(D^-1 (A^T y - g), lower, upper)``, with
gradient ``b - A x(y)``. The kernel maximises ``theta``:

* **Newton direction**: ``M dy = b - A x(y)`` with ``M = A_F D_F^-1 A_F^T``
  over the free (unclipped) variables F, one m x m Cholesky. Where M is
  singular (too few free actuators, zero-width boxes such as failed
  actuators, R = 0 changes nothing here: only ``D = W + R > 0`` matters), a
  *modified* Cholesky raises every pivot below ``PIVOT_REL * max_i (A D^-1
  A^T)_ii`` to that floor, i.e. it factors ``M + E`` with ``E >= 0`` diagonal:
  the direction stays an ascent direction, and the exact line search below
  makes its length irrelevant.
* **Exact line search** along ``dy``: ``phi(t) = theta(y + t dy)`` is concave
  piecewise quadratic; its derivative is piecewise linear and non-increasing
  with one breakpoint per bound crossing, so its root is found exactly by
  walking the sorted breakpoints. Convergence: every direction is
  gradient-related (finitely many free sets, each ``M + E`` positive
  definite) and each step maximises ``theta`` along it, so ``theta(y_k)``
  increases to its supremum; and ``||x(y) - x*||_D^2 <= 2 (p* - theta(y))``
  (``L(., y)`` is D-strongly convex), so the primal iterate converges to the
  unique optimum whenever the QP is feasible. Once F is the optimal free set
  the full step ``t = 1`` is exact.
* **Infeasibility**: if ``phi'`` stays positive beyond the last breakpoint the
  dual is unbounded along ``dy``; the kernel then checks the Farkas
  certificate ``dy^T b > max_{box} dy^T A x`` with a rounding margin before
  saying "infeasible".
* **Least-squares polish**: when the last ``m`` columns of ``A`` are ``-I``
  with free bounds (the allocator's slack QP, ``rho = 1e6``), the multipliers
  are huge (``y = -rho P s``) and ``x(y)`` loses about ``eps |y| |A| / D``
  (1e-3 N) to cancellation. The kernel then eliminates the slacks and solves
  the primal reduced system ``(D_F + J_F^T R J_F) f_F = ...`` on the free set
  the dual found (a few primal-dual active-set corrections if a bound is
  crossed), and recomputes ``s`` and ``y`` from ``f``.
* **Certificate**: at the end the KKT conditions of the returned pair
  ``(x, y)`` are checked: equality residual ``|A x - b|`` (relative to the
  size of its terms), bound violation, stationarity ``z = D x + g - A^T y``
  (zero on free variables) and the bound multipliers' signs (``z >= 0`` at a
  lower bound, ``z <= 0`` at an upper one), all within ``CERT_REL``.

No validation here: the backend interprets the returned status code.

Speed: the helpers of :func:`solve` on its hot path are inlined into it at
numba's IR level (``inline="always"``): a call between compiled functions
passes every array as a struct and reference-counts it, which cost more than
the arithmetic at this size (the same bits either way; benchmarks/allocation.py
times the tick).
"""

from __future__ import annotations

import math

import numba as nb

from hctctrl._borrowed import borrowed

#: Status codes returned by :func:`solve`.
SOLVED, INFEASIBLE, MAX_ITER, STALLED, BAD_DATA, UNCERTIFIED = 0, 1, 2, 3, 4, 5
#: Pivot floor of the modified Cholesky, relative to the largest diagonal of A D^-1 A^T.
PIVOT_REL = 1e-13
#: Relative equality residual at which the iteration stops.
STOP_REL = 1e-13
#: After this many iterations the loop also stops once the residual is within CERT_REL
#: (degenerate requests can creep at rounding level; the KKT check still decides).
LATE_ITER = 15
#: Relative KKT tolerance of the certificate (equality, stationarity, multiplier signs).
CERT_REL = 1e-9
#: Relative rounding allowed in a sum of products (a few thousand eps).
ROUND = 1e-12
#: Unit roundoff of float64.
EPS = 2.220446049250313e-16
#: Largest estimated relative forward error of a least-squares answer: above it the
#: problem is handed over (the estimates are rough: a factor 100 below the 1e-9 goal).
FORWARD_REL = 1e-11
#: Bounds at least this large (in magnitude) count as absent (the allocator uses 1e20).
FREE_BOUND = 1e19
#: Primal-dual active-set corrections of the least-squares polish.
POLISH_ITER = 8
#: Entries of the diagnostics array filled by :func:`solve`, in order: relative equality
#: residual, bound violation, relative stationarity residual, worst multiplier-sign
#: violation, last step length, pivots raised on the last Newton matrix (or, for an
#: infeasible problem, the relative Farkas margin), ``scale / scale_x`` of the last dual
#: iterate (how much larger the terms ``x(y)`` is computed from are than ``A x``).
INFO_FIELDS = ("equality", "bound", "stationarity", "sign", "step", "raised", "terms")
(INFO_EQUALITY, INFO_BOUND, INFO_STATIONARITY, INFO_SIGN, INFO_STEP, INFO_RAISED,
 INFO_TERMS) = range(len(INFO_FIELDS))
#: Number of entries of the diagnostics array.
N_INFO = len(INFO_FIELDS)
#: Multipliers whose terms exceed ``A x`` by this factor (``info[INFO_TERMS]``) are not kept
#: as a warm start (degenerate requests can leave them huge; least-squares mode always does).
WARM_LIMIT = 1e6


@nb.njit(cache=True)
def work_size(n: int, m: int) -> int:  # compiled: the tick's workspace calls it too
    """Length of the scratch array :func:`solve` needs for ``n`` variables, ``m`` rows.

    The first ``n`` entries must hold ``1 / D`` (the caller sets them when D changes).
    """
    return 10 * n + 4 * m + m * m + n * n


def ray_slice(n: int, m: int) -> slice:
    """Where :func:`solve` leaves the last direction ``dy`` in ``work`` (the Farkas ray)."""
    return slice(8 * n + m, 8 * n + 2 * m)


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _residual(a, b, x, r):  # pragma: no cover - compiled
    """``r = b - A x``; returns ``(|r|_inf, max(1, max_i |b_i| + sum_j |A_ij x_j|))``."""
    m, n = a.shape
    rn = 0.0
    scale = 1.0
    for i in range(m):
        s = 0.0
        sa = abs(b[i])
        for j in range(n):
            t = a[i, j] * x[j]
            s += t
            sa += abs(t)
        r[i] = b[i] - s
        if not abs(r[i]) <= rn:
            rn = abs(r[i])  # NaN propagates
        if sa > scale:
            scale = sa
    return rn, scale


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _primal(dinv, g, a, b, lower, upper, y, atv, x, r, mag):  # pragma: no cover - compiled
    """``atv = A^T y``, ``x = clip(D^-1 (atv - g))``, ``r = b - A x``.

    Returns ``(|r|_inf, scale_x, scale)``: ``scale_x = max(1, max_i |b_i| +
    sum_j |A_ij x_j|)`` is the size of the terms of ``A x - b``; ``scale``
    also covers ``sum_{j free} |A_ij| mag_j``, where ``mag_j = (sum_i |A_ij
    y_i| + |g_j|) / D_j`` (filled here, 0 for a clipped ``x_j``) is the size of
    the terms the free ``x_j`` is computed from: with large multipliers, the
    rounding that no dual iteration can remove.
    """
    m, n = a.shape
    for j in range(n):
        s = 0.0
        sa = abs(g[j])
        for i in range(m):
            t = a[i, j] * y[i]
            s += t
            sa += abs(t)
        atv[j] = s
        v = (s - g[j]) * dinv[j]
        mag[j] = 0.0
        if v < lower[j]:
            v = lower[j]
        elif v > upper[j]:
            v = upper[j]
        else:
            mag[j] = sa * dinv[j]
        x[j] = v
    rn, scale_x = _residual(a, b, x, r)
    scale = scale_x
    for i in range(m):
        sm = 0.0
        for j in range(n):
            sm += abs(a[i, j]) * mag[j]
        if sm > scale:
            scale = sm
    return rn, scale_x, scale


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _refine(dinv, g, a, b, lower, upper, y, x, atv, r, free, mat, dy, floor, rn, scale
            ):  # pragma: no cover - compiled
    """Primal refinement on the current free set: ``x_F += D_F^-1 A_F^T dy``, ``M dy = r``.

    The dual loop recomputes ``x`` from ``y``, which loses ``eps |A^T y| / D``
    to cancellation when the multipliers are large (a request near the edge of
    F_q); updating ``x`` by the small correction instead keeps ``A x = b`` at
    rounding level. A step that crosses a bound is clipped (the KKT check then
    judges). Returns the new ``(|r|_inf, scale_x)``; the caller keeps the old pair
    when the residual did not fall.
    """
    m, n = a.shape
    for j in range(n):
        v = (atv[j] - g[j]) * dinv[j]
        free[j] = 1.0 if lower[j] < v < upper[j] else 0.0
    for _ in range(3):
        if rn <= STOP_REL * scale:
            break
        for i in range(m * m):
            mat[i] = 0.0
        for j in range(n):
            if free[j] > 0.0:
                for i in range(m):
                    aij = a[i, j] * dinv[j]
                    for k in range(i + 1):
                        mat[i * m + k] += aij * a[k, j]
        _cholesky_solve(mat, m, r, dy, floor)
        for i in range(m):
            y[i] += dy[i]
        for j in range(n):
            if free[j] > 0.0:
                s = 0.0
                for i in range(m):
                    s += a[i, j] * dy[i]
                v = x[j] + s * dinv[j]
                x[j] = lower[j] if v < lower[j] else (upper[j] if v > upper[j] else v)
        rn, scale = _residual(a, b, x, r)
    return rn, scale


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _cholesky_solve(mat, k, rhs, out, floor):  # pragma: no cover - compiled
    """Solve ``(S + E) out = rhs`` for the k x k matrix in ``mat`` (flat, lower part filled).

    Modified Cholesky in place: a pivot below ``floor`` is raised to it (``E >= 0``
    diagonal). Returns the number of raised pivots.
    """
    raised = 0
    for c in range(k):
        s = mat[c * k + c]
        for p in range(c):
            s -= mat[c * k + p] * mat[c * k + p]
        if not s > floor:
            s = floor
            raised += 1
        piv = math.sqrt(s)
        mat[c * k + c] = piv
        for i in range(c + 1, k):
            s2 = mat[i * k + c]
            for p in range(c):
                s2 -= mat[i * k + p] * mat[c * k + p]
            mat[i * k + c] = s2 / piv
    for i in range(k):  # L z = rhs
        s = rhs[i]
        for p in range(i):
            s -= mat[i * k + p] * out[p]
        out[i] = s / mat[i * k + i]
    for i in range(k - 1, -1, -1):  # L^T out = z
        s = out[i]
        for p in range(i + 1, k):
            s -= mat[p * k + i] * out[p]
        out[i] = s / mat[i * k + i]
    return raised


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _newton_direction(dinv, g, a, lower, upper, atv, r, mat, dy, floor):  # pragma: no cover
    """Solve ``(M + E) dy = r``, ``M = A_F D_F^-1 A_F^T``; returns the raised pivots."""
    m, n = a.shape
    for i in range(m * m):
        mat[i] = 0.0
    for j in range(n):
        v = (atv[j] - g[j]) * dinv[j]
        if lower[j] < v < upper[j]:  # free: contributes a_j a_j^T / d_j
            for i in range(m):
                aij = a[i, j] * dinv[j]
                for k in range(i + 1):
                    mat[i * m + k] += aij * a[k, j]
    return _cholesky_solve(mat, m, r, dy, floor)


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _line_search(dinv, g, a, lower, upper, atv, r, dy, w, ev_t, ev_c):  # pragma: no cover
    """Exact maximiser ``t > 0`` of ``theta(y + t dy)``, and the last breakpoint.

    Returns ``(t, t_last)``; ``t = inf`` when ``phi'`` stays positive beyond
    the last breakpoint ``t_last`` (unbounded along ``dy``, or flat there up
    to rounding).

    ``w = D^-1 A^T dy`` (the velocity of the unclipped point). Along the ray
    ``phi'(t) = dy^T (b - A x(t))`` falls with slope ``-sum_free D_j w_j^2``;
    the free set changes at the breakpoints ``(bound - v_j) / w_j``.
    """
    m, n = a.shape
    phi = 0.0
    for i in range(m):
        phi += dy[i] * r[i]
    if not phi > 0.0:
        return 0.0, 0.0
    n_ev = 0
    slope = 0.0
    n_free = 0
    for j in range(n):
        s = 0.0
        for i in range(m):
            s += a[i, j] * dy[i]
        wj = s * dinv[j]
        w[j] = wj
        if wj == 0.0 or not lower[j] < upper[j]:
            continue
        v = (atv[j] - g[j]) * dinv[j]
        t1 = (lower[j] - v) / wj
        t2 = (upper[j] - v) / wj
        t_in, t_out = (t1, t2) if t1 < t2 else (t2, t1)
        if t_out <= 0.0:
            continue  # leaves (or never enters) the free range at t <= 0
        c = s * wj  # D_j w_j^2
        if t_in <= 0.0:
            slope += c
            n_free += 1
        else:
            ev_t[n_ev] = t_in
            ev_c[n_ev] = c
            n_ev += 1
        ev_t[n_ev] = t_out
        ev_c[n_ev] = -c
        n_ev += 1
    # walk the breakpoints in increasing order (selection by repeated minimum:
    # the root is usually found after a few of them)
    t_cur = 0.0
    for _ in range(n_ev):
        k = 0
        for e in range(1, n_ev):
            if ev_t[e] < ev_t[k]:
                k = e
        te = ev_t[k]
        ev_t[k] = math.inf
        if n_free > 0 and slope > 0.0:
            t_root = t_cur + phi / slope
            if t_root <= te:
                return t_root, 0.0
        phi -= slope * (te - t_cur)
        t_cur = te
        slope += ev_c[k]
        n_free += 1 if ev_c[k] > 0.0 else -1
        if n_free == 0:
            slope = 0.0
    if n_free > 0 and slope > 0.0:
        return t_cur + phi / slope, 0.0
    return math.inf, t_cur


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _farkas_margin(a, b, lower, upper, dy):  # pragma: no cover - compiled
    """``(dy^T b - max_box dy^T A x, rounding scale)``: a positive margin proves infeasibility."""
    m, n = a.shape
    s = 0.0
    scale = 0.0
    for i in range(m):
        s += dy[i] * b[i]
        scale += abs(dy[i] * b[i])
    for j in range(n):
        c = 0.0
        for i in range(m):
            c += a[i, j] * dy[i]
        hi = c * upper[j] if c * upper[j] > c * lower[j] else c * lower[j]
        s -= hi
        scale += abs(hi)
    return s, scale


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _kkt(d, g, a, lower, upper, x, y, rn, scale, extra, info):  # pragma: no cover
    """KKT residuals of the final pair ``(x, y)`` into ``info``; True when they certify.

    ``rn = |A x - b|_inf`` and ``scale = max(1, max_i |b_i| + sum_j |A_ij
    x_j|)`` come from the last evaluation at ``x``; it certifies when ``rn <=
    CERT_REL scale``. Stationarity ``z = D x + g - A^T y`` is recomputed here;
    on a free variable ``|z_j|`` and, at a bound, the wrong-signed part of
    ``z_j`` may be at most ``CERT_REL (|D_j x_j| + |g_j|) + ROUND (sum_i |A_ij
    y_i| + extra_j)``: relative error ``CERT_REL`` in the gradient, plus the
    rounding of ``A^T y`` (``extra``: the rounding ``y`` carries when it was
    computed from ``x``, nonzero after the least-squares polish only).
    """
    m, n = a.shape
    bound = 0.0
    stat = 0.0
    sign = 0.0
    for j in range(n):
        s = 0.0
        sy = extra[j]
        for i in range(m):
            t = a[i, j] * y[i]
            s += t
            sy += abs(t)
        z = d[j] * x[j] + g[j] - s  # multiplier of the lower bound minus the upper's
        zs = (CERT_REL * (abs(d[j] * x[j]) + abs(g[j])) + ROUND * sy) / CERT_REL + 1e-300
        lo = lower[j] - x[j]
        hi = x[j] - upper[j]
        if lo > bound:
            bound = lo
        if hi > bound:
            bound = hi
        if lower[j] < x[j] < upper[j]:
            if abs(z) > stat * zs:
                stat = abs(z) / zs
        elif lower[j] < upper[j]:
            wrong = -z if x[j] == lower[j] else z  # z >= 0 at lower, z <= 0 at upper
            if wrong > sign * zs:
                sign = wrong / zs
    info[INFO_EQUALITY] = rn / scale
    info[INFO_BOUND] = bound
    info[INFO_STATIONARITY] = stat
    info[INFO_SIGN] = sign
    return rn <= CERT_REL * scale and bound == 0.0 and stat <= CERT_REL and sign <= CERT_REL


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _is_slack_form(a, g, lower, upper):  # pragma: no cover - compiled
    """The last ``m`` columns of ``A`` are ``-I`` with free bounds (the least-squares QP)."""
    m, n = a.shape
    nf = n - m
    if nf < 1:
        return False
    for k in range(m):
        j = nf + k
        if lower[j] > -FREE_BOUND or upper[j] < FREE_BOUND:
            return False
        for i in range(m):
            if a[i, j] != (-1.0 if i == k else 0.0):
                return False
    return True


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _polish_slack(d, dinv, g, a, b, lower, upper, y, x, atv, r, mag, free, hmat, rhs, sol,
                  floor):  # pragma: no cover - compiled
    """Least-squares polish: primal reduced solve with the slacks eliminated.

    Variables ``x = (f, s)``, ``A = [J, -I]``, ``s = J f - b``; the objective in
    ``f`` is ``1/2 f^T D_f f + g_f^T f + sum_i (R_i/2 s_i^2 + g_s,i s_i)``.
    Starting from the dual's free set, solve for the free ``f``, then move
    variables across bounds (primal-dual active set) until none is crossed or
    wrongly signed. Leaves ``x, y, atv, r`` consistent and ``mag_j = sum_i
    |J_ij| R_i (sum_k |J_ik f_k| + |b_i|)``, the rounding scale ``y`` carries
    into the stationarity of ``f_j`` (``s = J f - b`` is a difference);
    returns ``(|r|, scale, cond)`` with ``cond`` the squared ratio of the
    extreme Cholesky pivots, an estimate of the condition of the reduced system.
    """
    d = borrowed(d)
    dinv = borrowed(dinv)
    g = borrowed(g)
    a = borrowed(a)
    b = borrowed(b)
    lower = borrowed(lower)
    upper = borrowed(upper)
    y = borrowed(y)
    x = borrowed(x)
    atv = borrowed(atv)
    r = borrowed(r)
    mag = borrowed(mag)
    free = borrowed(free)
    hmat = borrowed(hmat)
    rhs = borrowed(rhs)
    sol = borrowed(sol)
    m, n = a.shape
    nf = n - m
    for j in range(nf):
        v = (atv[j] - g[j]) * dinv[j]
        free[j] = 1.0 if lower[j] < v < upper[j] else 0.0
    for _ in range(POLISH_ITER):
        k = 0
        for j in range(nf):
            if free[j] > 0.0:
                mag[k] = j  # index list of the free f
                k += 1
        # c = b - J_C f_C; rhs = -g_F + J_F^T (R c - g_s)
        for i in range(m):
            c = b[i]
            for j in range(nf):
                if free[j] == 0.0:
                    c -= a[i, j] * x[j]
            r[i] = d[nf + i] * c - g[nf + i]
        for p in range(k):
            j = int(mag[p])
            s = -g[j]
            for i in range(m):
                s += a[i, j] * r[i]
            rhs[p] = s
            for q in range(p + 1):
                jq = int(mag[q])
                h = d[j] if q == p else 0.0
                for i in range(m):
                    h += a[i, j] * d[nf + i] * a[i, jq]
                hmat[p * k + q] = h
        cond = 1.0
        if k:
            _cholesky_solve(hmat, k, rhs, sol, floor)
            lmin = math.inf
            lmax = 0.0
            for p in range(k):
                lmin = min(lmin, hmat[p * k + p])
                lmax = max(lmax, hmat[p * k + p])
            cond = (lmax / lmin) ** 2
        for p in range(k):
            x[int(mag[p])] = sol[p]
        # slacks, multipliers and the reduced gradient z_j = D_j f_j + g_j - (J^T y)_j
        for i in range(m):
            s = -b[i]
            for j in range(nf):
                s += a[i, j] * x[j]
            x[nf + i] = s
            y[i] = -(d[nf + i] * s + g[nf + i])
        changed = False
        for j in range(nf):
            s = 0.0
            za = abs(d[j] * x[j]) + abs(g[j])
            for i in range(m):
                t = a[i, j] * y[i]
                s += t
                za += abs(t)
            atv[j] = s
            if not lower[j] < upper[j]:
                continue
            z = d[j] * x[j] + g[j] - s
            if abs(z) <= 1e-12 * za:
                z = 0.0  # rounding level: no sign
            if free[j] > 0.0:
                if x[j] < lower[j] or x[j] > upper[j]:
                    x[j] = lower[j] if x[j] < lower[j] else upper[j]
                    free[j] = 0.0
                    changed = True
            elif (x[j] == lower[j] and z < 0.0) or (x[j] == upper[j] and z > 0.0):
                free[j] = 1.0
                changed = True
        if not changed:
            break
    for i in range(m):
        atv[nf + i] = -y[i]
    for j in range(n):
        mag[j] = 0.0
    for i in range(m):
        sa = abs(b[i])
        for j in range(n):
            sa += abs(a[i, j] * x[j])
        for j in range(nf):
            mag[j] += abs(a[i, j]) * d[nf + i] * sa
    rn, scale = _residual(a, b, x, r)
    return rn, scale, cond


@nb.njit(cache=True, nogil=True, error_model="numpy")
def solve(d, g, a, b, lower, upper, y, x, work, info, max_iter):  # pragma: no cover - compiled
    """Dual semismooth Newton with exact line search; ``y`` (warm start) and ``x`` in/out.

    ``work`` is scratch of length :func:`work_size` ``(n, m)`` whose first ``n``
    entries hold ``1 / D``. Returns ``(status, iterations)``. ``info``
    receives the relative equality residual, the bound violation, the relative
    stationarity residual, the worst multiplier-sign violation, the last step
    length, and the number of pivots raised on the last Newton matrix (0 when
    M was regular) or, for an infeasible problem, the relative Farkas margin,
    and ``scale / scale_x`` of the last dual iterate (see :func:`_primal`): how
    much larger the terms ``x(y)`` is computed from are than ``A x`` itself
    (above about 1e6 the multipliers are a poor warm start).
    """
    d = borrowed(d)
    g = borrowed(g)
    a = borrowed(a)
    b = borrowed(b)
    lower = borrowed(lower)
    upper = borrowed(upper)
    y = borrowed(y)
    x = borrowed(x)
    work = borrowed(work)
    info = borrowed(info)
    m, n = a.shape
    dinv = work[:n]
    atv = work[n:2 * n]
    mag = work[2 * n:3 * n]
    w = work[3 * n:4 * n]
    ev_t = work[4 * n:6 * n]
    ev_c = work[6 * n:8 * n]
    o = 8 * n
    r = work[o:o + m]
    dy = work[o + m:o + 2 * m]
    mat = work[o + 2 * m:o + 2 * m + m * m]
    fl = 0.0  # pivot floor from the full A D^-1 A^T
    for i in range(m):
        s = 0.0
        for j in range(n):
            s += a[i, j] * a[i, j] * dinv[j]
        if s > fl:
            fl = s
    floor = PIVOT_REL * fl if fl > 0.0 else 1e-300
    rn, scale_x, scale = _primal(dinv, g, a, b, lower, upper, y, atv, x, r, mag)
    if rn != rn or not scale < math.inf:
        info[INFO_EQUALITY] = math.nan
        return BAD_DATA, 0
    best = rn
    stall = 0
    t = 0.0
    raised = 0
    iters = 0
    while iters < max_iter and rn > STOP_REL * scale_x:
        raised = _newton_direction(dinv, g, a, lower, upper, atv, r, mat, dy, floor)
        t, t_last = _line_search(dinv, g, a, lower, upper, atv, r, dy, w, ev_t, ev_c)
        iters += 1
        if t == math.inf:
            margin, mscale = _farkas_margin(a, b, lower, upper, dy)
            if margin > 1e-12 * mscale:
                info[INFO_STEP] = t
                info[INFO_RAISED] = margin / mscale
                return INFEASIBLE, iters
            # flat beyond the last breakpoint up to rounding: no ascent past it
            t = t_last
        if not t > 0.0:
            break  # no ascent left along the Newton direction (rounding level)
        for i in range(m):
            y[i] += t * dy[i]
        rn, scale_x, scale = _primal(dinv, g, a, b, lower, upper, y, atv, x, r, mag)
        if rn != rn:
            info[INFO_EQUALITY] = math.nan
            return BAD_DATA, iters
        if iters >= LATE_ITER and rn <= CERT_REL * scale_x:
            break  # slow (degenerate) progress already within the certificate's tolerance
        if rn < 0.5 * best:
            best = rn
            stall = 0
        elif rn <= 1e3 * STOP_REL * scale and 0.5 <= t <= 2.0:
            stall += 1  # near-full Newton steps at the rounding level of x(y) do not help
            if stall >= 3:
                break
    info[INFO_TERMS] = scale / scale_x
    if _is_slack_form(a, g, lower, upper):
        # forward-error estimates: the dual's x(y) loses eps max_j mag_j to
        # cancellation; the polish loses eps cond(reduced system) |f|
        xmax = 1.0
        mmax = 0.0
        for j in range(n):
            xmax = max(xmax, abs(x[j]))
            mmax = max(mmax, mag[j])
        err_dual = EPS * mmax / xmax
        q = o + 2 * m + m * m
        keep = work[q + n * n:q + n * n + 2 * n + m]
        for j in range(n):
            keep[j] = x[j]
            keep[n + j] = atv[j]
        for i in range(m):
            keep[2 * n + i] = y[i]
        rn_d, scale_d = rn, scale_x
        rn, scale_x, cond = _polish_slack(d, dinv, g, a, b, lower, upper, y, x, atv, r, mag,
                                          w, work[q:q + n * n], ev_t, ev_c, floor)
        err = EPS * cond
        if err_dual < err:  # the dual's pair is the more accurate one: restore it
            for j in range(n):
                x[j] = keep[j]
                atv[j] = keep[n + j]
                mag[j] = 0.0
            for i in range(m):
                y[i] = keep[2 * n + i]
            rn, scale_x, err = rn_d, scale_d, err_dual
        ok = err <= FORWARD_REL and _kkt(d, g, a, lower, upper, x, y, rn, scale_x, mag, info)
    else:
        for j in range(n):
            mag[j] = 0.0
        ok = False
        if rn > STOP_REL * scale_x:
            for j in range(n):
                ev_t[j] = x[j]
            for i in range(m):
                ev_c[i] = y[i]
            rn2, scale2 = _refine(dinv, g, a, b, lower, upper, y, x, atv, r, w, mat, dy,
                                  floor, rn, scale_x)
            ok = rn2 < rn and _kkt(d, g, a, lower, upper, x, y, rn2, scale2, mag, info)
            if not ok:  # keep the dual's own pair (a singular M can spoil the correction)
                for j in range(n):
                    x[j] = ev_t[j]
                for i in range(m):
                    y[i] = ev_c[i]
        if not ok:
            ok = _kkt(d, g, a, lower, upper, x, y, rn, scale_x, mag, info)
    info[INFO_STEP] = t
    info[INFO_RAISED] = raised
    if ok:
        return SOLVED, iters
    if iters >= max_iter:
        return MAX_ITER, iters
    return (STALLED if rn > CERT_REL * scale_x else UNCERTIFIED), iters
