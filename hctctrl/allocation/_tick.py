"""The allocator's kernels on ``(model, data)``: the feasible tick, a batch of ticks, the front.

``tick(model, data, q, f_q, f_prev, f_a, achieved)`` does what
:meth:`~hctctrl.allocation.Allocator.allocate` does for a request it can
produce exactly: the finiteness check, the linear term ``g = -W f_ref - R
f_prev``, J_a^T(q) (:func:`hctctrl.model._compiled.planar_fill` or
``spatial_fill``), the box (rate-limited around ``f_prev`` when the model
has a rate limit), the warm-started dual Newton solve
(:func:`hctctrl.allocation._dualnewton.solve`, once more from zero when the
warm start is not certified), its KKT certificate, clipping, and the
allocator's own test ``|J f_a - f_q| <= tol max(1, |f_q|)``. ``model`` is a
:class:`~hctctrl.allocation._tick_model.TickModel` (read only), ``data`` a
:class:`~hctctrl.allocation._tick_model.TickData` (written: J_a^T, ``g``,
the box, the multipliers kept as the next call's warm start, the scratch,
``info``). The general path's :func:`front` takes the same pair.

Codes returned by :func:`tick` (defined in :mod:`hctctrl.allocation.tick`):
:data:`OPTIMAL` (``f_a`` is the QP's certified optimum), :data:`BAD_INPUT`
(``q`` or ``f_q`` not finite; nothing written), :data:`ZERO_CABLE` (a cable
of zero length; nothing written),
:data:`INFEASIBLE` (a Farkas certificate: no command in the box produces
``f_q``), :data:`FAILED` (the solver could not certify an answer). For the
last two ``f_a`` is ``f_prev`` clipped to the box (a hold) and ``achieved``
its image; :meth:`~hctctrl.allocation.Allocator.allocate` then takes its
general path (pre-check, fallbacks, the infeasible modes).

:func:`tick_at` is :func:`tick` with the pair given by its addresses
(:func:`hctctrl.allocation._tick_model.addresses`): what ``allocate()``
calls from Python, where unboxing a ``structref`` argument costs several
times an array's (benchmarks/allocation.py times both entries).

Developers: numba's on-disk cache of these kernels does not notice edits to
:mod:`hctctrl.allocation._dualnewton`, :mod:`hctctrl.allocation._compiled`,
:mod:`hctctrl.allocation._tick_model`, :mod:`hctctrl.model._compiled` or
:mod:`hctctrl._borrowed`,
which they call; after changing those, delete the ``*.nbi``/``*.nbc`` files
under ``hctctrl/*/__pycache__``.
"""

from __future__ import annotations

from typing import Any

import numba as nb

from hctctrl._borrowed import borrowed
from hctctrl.allocation import _dualnewton as dn
from hctctrl.allocation import _tick_model
from hctctrl.allocation._compiled import (
    clip_and_residual,
    hausdorff_bound,
    linear_term,
    min_slack,
)
from hctctrl.allocation._tick_model import bind_precheck, data_at, model_at
from hctctrl.allocation.tick import BAD_INPUT, FAILED, INFEASIBLE, OPTIMAL, ZERO_CABLE
from hctctrl.model._compiled import planar_fill, spatial_fill

#: ``borrow(obj, "field")``: a field of the model or data without a reference count
borrow: Any = _tick_model.borrow

__all__ = ["BAD_INPUT", "FAILED", "INFEASIBLE", "OPTIMAL", "ZERO_CABLE", "bind_precheck",
           "front", "front_at", "tick", "tick_at", "tick_many"]


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _fill(model, data, q):  # pragma: no cover - compiled
    """J_a^T(q) into ``data.jat`` (the fill's scratch in ``data``); -1 when done."""
    tw, anchors, attach = (borrow(model, "thruster_wrench"), borrow(model, "anchors"),
                           borrow(model, "attach"))
    if model.spatial:
        return spatial_fill(q, tw, anchors, attach, borrow(data, "jat"), borrow(data, "rot"),
                            borrow(data, "euler_rate"), borrow(data, "unit"),
                            borrow(data, "moment"))
    return planar_fill(q, tw, anchors, attach, borrow(data, "jat"), borrow(data, "rot"),
                       borrow(data, "unit"))


@nb.njit(cache=True, nogil=True, error_model="numpy")
def tick(model, data, q, f_q, f_prev, f_a, achieved):  # pragma: no cover - compiled
    """One feasible allocation tick: ``f_a`` and ``achieved = J_a^T(q) f_a`` in place.

    ``q``, ``f_q`` (n_q,), ``f_prev`` (n_a,) read; ``f_a`` (n_a,) and
    ``achieved`` (n_q,) written. Returns ``(code, iterations)`` (the codes are
    in the module docstring). ``data.y`` is kept for the next call after a
    certified answer whose terms are not huge (``_dualnewton.WARM_LIMIT``),
    else reset to zero.
    """
    # Every argument and field is read here, before the first branch, as a view
    # without a reference count (hctctrl._borrowed): numba's increments of the
    # arguments then cancel in this block instead of costing an atomic pair each.
    q, f_q, f_prev = borrowed(q), borrowed(f_q), borrowed(f_prev)
    f_a, achieved = borrowed(f_a), borrowed(achieved)
    n_a, n_q, spatial, has_rate = model.n_a, model.n_q, model.spatial, model.has_rate
    tol2, max_iter = model.tol2, model.max_iter
    tw, anchors, attach = (borrow(model, "thruster_wrench"), borrow(model, "anchors"),
                           borrow(model, "attach"))
    neg_wf, r, d = borrow(model, "neg_wf"), borrow(model, "r"), borrow(model, "d")
    lo, hi, rate = borrow(model, "lower"), borrow(model, "upper"), borrow(model, "rate")
    g, jat, y = borrow(data, "g"), borrow(data, "jat"), borrow(data, "y")
    work, info = borrow(data, "work"), borrow(data, "info")
    rate_lo, rate_hi = borrow(data, "lo"), borrow(data, "hi")
    rot, euler_rate = borrow(data, "rot"), borrow(data, "euler_rate")
    unit, moment = borrow(data, "unit"), borrow(data, "moment")
    fq2 = linear_term(q, f_q, neg_wf, r, f_prev, g)
    if fq2 != fq2:
        return BAD_INPUT, 0
    if spatial:
        code = spatial_fill(q, tw, anchors, attach, jat, rot, euler_rate, unit, moment)
    else:
        code = planar_fill(q, tw, anchors, attach, jat, rot, unit)
    if code != -1:
        return ZERO_CABLE, 0
    if has_rate:  # lo = max(lower, f_prev - rate), hi = max(lo, min(upper, ...))
        lower, upper = lo, hi
        lo, hi = rate_lo, rate_hi
        for k in range(n_a):
            a = max(lower[k], f_prev[k] - rate[k])
            lo[k] = a
            hi[k] = max(a, min(upper[k], f_prev[k] + rate[k]))
    warm = False
    for i in range(n_q):
        if y[i] != 0.0:
            warm = True
            break
    iters = 0
    for _ in range(2):  # one call site: the solve is inlined here once
        status, more = dn.solve(d, g, jat, f_q, lo, hi, y, f_a, work, info, max_iter)
        iters += more
        if status <= dn.INFEASIBLE or not warm:
            break
        warm = False  # not certified from the warm start: once more from y = 0
        y[:] = 0.0
    if status != dn.SOLVED or not info[dn.INFO_TERMS] <= dn.WARM_LIMIT:
        y[:] = 0.0  # a ray, a failed run or huge multipliers are no warm start
    if status == dn.SOLVED:
        d2 = clip_and_residual(f_a, lo, hi, jat, f_q, achieved)
        if d2 <= tol2 * (fq2 if fq2 > 1.0 else 1.0):
            return OPTIMAL, iters
    for k in range(n_a):  # hold: the previous command, clipped
        f_a[k] = min(max(f_prev[k], lo[k]), hi[k])
    clip_and_residual(f_a, lo, hi, jat, f_q, achieved)
    return (INFEASIBLE if status == dn.INFEASIBLE else FAILED), iters


@nb.njit(cache=True, nogil=True, error_model="numpy")
def tick_at(pair, q, f_q, f_prev, f_a, achieved):  # pragma: no cover - compiled
    """:func:`tick` on the model and data whose addresses ``pair`` holds (``addresses``)."""
    return tick(model_at(pair[0]), data_at(pair[1]), q, f_q, f_prev, f_a, achieved)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def tick_many(model, data, qs, f_qs, f_prev, f_a, achieved, iterations, start
              ):  # pragma: no cover - compiled
    """:func:`tick` on rows ``start, start + 1, ...`` of a batch, each from the previous command.

    Row ``i`` starts from ``f_a[i - 1]`` (``f_prev`` for ``i == start``) and
    writes ``f_a[i]``, ``achieved[i]``, ``iterations[i]``. Stops at the first
    row whose code is not OPTIMAL; returns ``(row, code)``, or ``(len(qs),
    OPTIMAL)`` when every row was done.
    """
    prev = f_prev
    for i in range(start, qs.shape[0]):
        code, it = tick(model, data, qs[i], f_qs[i], prev, f_a[i], achieved[i])
        iterations[i] = it
        if code != OPTIMAL:
            return i, code
        prev = f_a[i]
    return qs.shape[0], OPTIMAL


@nb.njit(cache=True, nogil=True, error_model="numpy")
def front(model, data, q, f_q, f_prev, g):  # pragma: no cover - compiled
    """The general path's front in one compiled call.

    ``g = -W f_ref - R f_prev`` (:func:`~hctctrl.allocation._compiled.linear_term`),
    then J_a^T(q) into ``data.jat``, then the pre-check's
    :func:`~hctctrl.allocation._compiled.hausdorff_bound` and
    :func:`~hctctrl.allocation._compiled.min_slack` against the F_q bound to
    ``data``. Returns ``(code, f_q . f_q, delta, min slack)``; ``code`` is 0
    when done, :data:`BAD_INPUT` when ``q`` or ``f_q`` is not finite,
    :data:`ZERO_CABLE` when a cable has zero length (the steps after the
    failing one are not done).
    """
    q, f_q, f_prev, g = borrowed(q), borrowed(f_q), borrowed(f_prev), borrowed(g)
    fq2 = linear_term(q, f_q, borrow(model, "neg_wf"), borrow(model, "r"), f_prev, g)
    if fq2 != fq2:
        return BAD_INPUT, fq2, 0.0, 0.0
    if _fill(model, data, q) != -1:
        return ZERO_CABLE, fq2, 0.0, 0.0
    delta = hausdorff_bound(borrow(data, "jat"), borrow(data, "fq_j_ref"),
                            borrow(data, "fq_bmax"))
    return 0, fq2, delta, min_slack(borrow(data, "fq_normals"), borrow(data, "fq_offsets"), f_q,
                                    borrow(data, "fq_slack"))


@nb.njit(cache=True, nogil=True, error_model="numpy")
def front_at(pair, q, f_q, f_prev, g):  # pragma: no cover - compiled
    """:func:`front` on the model and data whose addresses ``pair`` holds."""
    return front(model_at(pair[0]), data_at(pair[1]), q, f_q, f_prev, g)
