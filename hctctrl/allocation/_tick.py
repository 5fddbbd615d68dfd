"""The allocator's feasible tick in one compiled (numba) call, on one flat workspace.

``tick(ws, q, f_q, f_prev, f_a, achieved)`` does what
:meth:`~hctctrl.allocation.Allocator.allocate` does for a request it can
produce exactly: the finiteness check, the linear term ``g = -W f_ref - R
f_prev``, J_a^T(q) (:func:`hctctrl.model._compiled.planar_fill` or
``spatial_fill``), the box (rate-limited around ``f_prev`` when the allocator
has a rate limit), the warm-started dual Newton solve
(:func:`hctctrl.allocation._dualnewton.solve`, once more from zero when the
warm start is not certified), its KKT certificate, clipping, and the
allocator's own test ``|J f_a - f_q| <= tol max(1, |f_q|)``.

The workspace is *one* float64 array (:func:`new_workspace`): a header of
sizes, flags and offsets, then every array the tick reads or writes. One
array because numba's dispatcher unboxes an array argument in about 0.2 us
and a ``structref`` in about 2 us: the tick is called with six arrays and
nothing else. Views into it are taken inside the compiled code as
*borrowed* views (:func:`_v`: no reference count, no ``reshape`` helper;
numba's own views cost about 12 ns each, ``reshape`` about 30 ns, and the
tick takes some 25 of them), and the J_a^T fill writes its rotation and
unit vectors into the workspace (no allocation per tick).

Codes returned by :func:`tick` (defined in :mod:`hctctrl.allocation.tick`):
:data:`OPTIMAL` (``f_a`` is the QP's certified optimum), :data:`BAD_INPUT`
(``q`` or ``f_q`` not finite; nothing written), :data:`ZERO_CABLE` (a cable
of zero length; nothing written),
:data:`INFEASIBLE` (a Farkas certificate: no command in the box produces
``f_q``), :data:`FAILED` (the solver could not certify an answer). For the
last two ``f_a`` is ``f_prev`` clipped to the box (a hold) and ``achieved``
its image; :meth:`~hctctrl.allocation.Allocator.allocate` then takes its
general path (pre-check, fallbacks, the infeasible modes).

Developers: numba's on-disk cache of :func:`tick` does not notice edits to
:mod:`hctctrl.allocation._dualnewton`, :mod:`hctctrl.allocation._compiled`
or :mod:`hctctrl.model._compiled`, which it calls; after changing those,
delete the ``*.nbi``/``*.nbc`` files under ``hctctrl/*/__pycache__``.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numba.core import cgutils, types
from numba.extending import intrinsic

from hctctrl._validation import FloatArray
from hctctrl.allocation import _dualnewton as dn
from hctctrl.allocation._compiled import clip_and_residual, linear_term
from hctctrl.allocation.tick import BAD_INPUT, FAILED, INFEASIBLE, OPTIMAL, ZERO_CABLE
from hctctrl.model._compiled import planar_fill, spatial_fill

__all__ = ["BAD_INPUT", "FAILED", "INFEASIBLE", "OPTIMAL", "ZERO_CABLE", "new_workspace",
           "tick", "tick_many"]

# header: sizes and flags, then the offset of each array (in this order)
_N_A, _N_Q, _N_T, _N_C, _N_W, _DIM, _SPATIAL, _HAS_RATE, _TOL2, _MAX_ITER = range(10)
_ARRAYS = ("tw", "anchors", "attach", "jat", "neg_wf", "r", "g", "d", "work", "y", "kkt",
           "lower", "upper", "rate", "lo", "hi", "fill")
_OFF = {name: 10 + k for k, name in enumerate(_ARRAYS)}
HEADER = 10 + len(_ARRAYS)
(_O_TW, _O_ANCHORS, _O_ATTACH, _O_JAT, _O_NEG_WF, _O_R, _O_G, _O_D, _O_WORK, _O_Y, _O_KKT,
 _O_LOWER, _O_UPPER, _O_RATE, _O_LO, _O_HI, _O_FILL) = range(10, HEADER)


def _sizes(n_a: int, n_q: int, n_t: int, n_c: int, n_w: int, dim: int) -> dict[str, int]:
    nv = {name: n_a for name in ("neg_wf", "r", "g", "d", "lower", "upper", "rate", "lo", "hi")}
    return {"tw": n_w * n_t, "anchors": dim * n_c, "attach": dim * n_c, "jat": n_q * n_a,
            "work": int(dn.work_size(n_a, n_q)), "y": n_q, "kkt": dn.N_INFO,
            "fill": 2 * dim * dim + 2 * dim, **nv}  # fill: the J_a^T fill's scratch


def new_workspace(thruster_wrench: FloatArray, anchors: FloatArray, attach: FloatArray,
                  spatial: bool, n_q: int, neg_wf: FloatArray, r: FloatArray, d: FloatArray,
                  rate: FloatArray | None, tol2: float, max_iter: int) -> FloatArray:
    """The flat workspace of one allocator (copies of every argument).

    Parameters
    ----------
    thruster_wrench : numpy.ndarray
        (n_w, n_t) J_t^T in the vehicle frame.
    anchors, attach : numpy.ndarray
        (dim, n_c) cable anchors and attachment points [m].
    spatial : bool
        Spatial (True) or planar system.
    n_q : int
        Generalized coordinates.
    neg_wf, r, d : numpy.ndarray
        (n_a,) ``-W f_ref`` [N, N m], diag R and ``diag(W + R) > 0``.
    rate : numpy.ndarray or None
        (n_a,) per-tick rate limit [N, N m], or None.
    tol2 : float
        Squared relative feasibility tolerance.
    max_iter : int
        Newton iteration cap.

    The box is zero until :func:`set_box`; J_a^T's constant entries until
    :func:`jat_view` is filled by the actuation model's ``fill_constant``.
    """
    n_w, n_t = thruster_wrench.shape
    dim, n_c = anchors.shape
    n_a = neg_wf.shape[0]
    sizes = _sizes(n_a, n_q, n_t, n_c, n_w, dim)
    ws = np.zeros(HEADER + sum(sizes.values()))
    ws[:10] = (n_a, n_q, n_t, n_c, n_w, dim, float(spatial), float(rate is not None), tol2,
               max_iter)
    o = HEADER
    for name in _ARRAYS:
        ws[_OFF[name]] = o
        o += sizes[name]
    _view(ws, "tw")[:] = thruster_wrench.ravel()
    _view(ws, "anchors")[:] = anchors.ravel()
    _view(ws, "attach")[:] = attach.ravel()
    _view(ws, "neg_wf")[:] = neg_wf
    _view(ws, "r")[:] = r
    _view(ws, "d")[:] = d
    _view(ws, "work")[:n_a] = 1.0 / d  # the dual Newton kernel reads 1/D there
    if rate is not None:
        _view(ws, "rate")[:] = rate
    return ws


def _view(ws: FloatArray, name: str) -> FloatArray:
    o = int(ws[_OFF[name]])
    k = _ARRAYS.index(name)
    end = int(ws[_OFF[_ARRAYS[k + 1]]]) if k + 1 < len(_ARRAYS) else ws.shape[0]
    return ws[o:end]


def jat_view(ws: FloatArray) -> FloatArray:
    """The workspace's J_a^T buffer (n_q, n_a), a writable view (fill its constant entries)."""
    return _view(ws, "jat").reshape(int(ws[_N_Q]), int(ws[_N_A]))


def multipliers(ws: FloatArray) -> FloatArray:
    """The workspace's equality multipliers (n_q,), a writable view (zero: a cold start)."""
    return _view(ws, "y")


def set_box(ws: FloatArray, lower: FloatArray, upper: FloatArray) -> None:
    """Copy the box (after faults) into the workspace."""
    _view(ws, "lower")[:] = lower
    _view(ws, "upper")[:] = upper


def _borrowed_view(context, builder, ws_type, ws, offset, shape):  # pragma: no cover
    """LLVM: a C-contiguous float64 view of ``ws`` from ``offset`` with ``shape``, no reference."""
    intp = context.get_value_type(types.intp)
    parent = context.make_array(ws_type)(context, builder, value=ws)
    out = context.make_array(types.Array(types.float64, len(shape), "C"))(context, builder)
    dims = [builder.sext(s, intp) if s.type.width < intp.width else s for s in shape]
    itemsize = context.get_constant(types.intp, 8)
    strides = [itemsize]
    for s in reversed(dims[1:]):
        strides.insert(0, builder.mul(strides[0], s))
    context.populate_array(out, data=builder.gep(parent.data, [offset]),
                           shape=cgutils.pack_array(builder, dims, intp),
                           strides=cgutils.pack_array(builder, strides, intp),
                           itemsize=itemsize, meminfo=None)
    return out._getvalue()


@intrinsic
def _view1(typingctx, ws, offset, n):  # pragma: no cover - compiled
    """``ws[offset:offset + n]`` without reference counting (see :func:`_v`)."""
    def codegen(context, builder, sig, args):
        return _borrowed_view(context, builder, sig.args[0], args[0], args[1], [args[2]])
    return types.Array(types.float64, 1, "C")(ws, offset, n), codegen


@intrinsic
def _view2(typingctx, ws, offset, rows, cols):  # pragma: no cover - compiled
    """``ws[offset:offset + rows cols].reshape((rows, cols))`` without reference counting."""
    def codegen(context, builder, sig, args):
        return _borrowed_view(context, builder, sig.args[0], args[0], args[1],
                              [args[2], args[3]])
    return types.Array(types.float64, 2, "C")(ws, offset, rows, cols), codegen


@nb.njit(cache=True, nogil=True, inline="always")
def _v(ws, k, n):  # pragma: no cover - compiled
    """The workspace's array at header slot ``k`` (``n`` entries), a *borrowed* view.

    A numba view keeps its parent alive with an atomic reference count
    (about 12 ns per view) and ``reshape`` calls a C helper (about 30 ns);
    the tick takes some 25 views per call. These views carry no reference
    (their ``meminfo`` is null): valid while ``ws`` is, i.e. inside the
    tick, and never returned.
    """
    return _view1(ws, int(ws[k]), n)  # type: ignore[call-arg]


@nb.njit(cache=True, nogil=True, inline="always")
def _v2(ws, k, rows, cols):  # pragma: no cover - compiled
    """As :func:`_v`, the (rows, cols) C-ordered array at header slot ``k``."""
    return _view2(ws, int(ws[k]), rows, cols)  # type: ignore[call-arg]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def tick(ws, q, f_q, f_prev, f_a, achieved):  # pragma: no cover - compiled
    """One feasible allocation tick: ``f_a`` and ``achieved = J_a^T(q) f_a`` in place.

    ``ws`` from :func:`new_workspace`; ``q``, ``f_q`` (n_q,), ``f_prev``
    (n_a,) read; ``f_a`` (n_a,) and ``achieved`` (n_q,) written. Returns
    ``(code, iterations)`` (the codes are in the module docstring). The
    workspace's multipliers are kept for the next call after a certified
    answer whose terms are not huge (``_dualnewton.WARM_LIMIT``), else reset
    to zero.
    """
    n_a, n_q = int(ws[_N_A]), int(ws[_N_Q])
    g = _v(ws, _O_G, n_a)
    fq2 = linear_term(q, f_q, _v(ws, _O_NEG_WF, n_a), _v(ws, _O_R, n_a), f_prev, g)
    if fq2 != fq2:
        return BAD_INPUT, 0
    n_t, n_c, n_w, dim = int(ws[_N_T]), int(ws[_N_C]), int(ws[_N_W]), int(ws[_DIM])
    tw = _v2(ws, _O_TW, n_w, n_t)
    anchors = _v2(ws, _O_ANCHORS, dim, n_c)
    attach = _v2(ws, _O_ATTACH, dim, n_c)
    jat = _v2(ws, _O_JAT, n_q, n_a)
    o = int(ws[_O_FILL])  # the fill's scratch: no allocation per tick
    if ws[_SPATIAL] != 0.0:
        code = spatial_fill(q, tw, anchors, attach, jat,
                            _view2(ws, o, 3, 3), _view2(ws, o + 9, 3, 3),  # type: ignore[call-arg]
                            _view1(ws, o + 18, 3), _view1(ws, o + 21, 3))  # type: ignore[call-arg]
    else:
        code = planar_fill(q, tw, anchors, attach, jat,
                           _view2(ws, o, 2, 2), _view1(ws, o + 4, 2))  # type: ignore[call-arg]
    if code != -1:
        return ZERO_CABLE, 0
    lo, hi = _v(ws, _O_LOWER, n_a), _v(ws, _O_UPPER, n_a)
    if ws[_HAS_RATE] != 0.0:  # lo = max(lower, f_prev - rate), hi = max(lo, min(upper, ...))
        lower, upper, rate = lo, hi, _v(ws, _O_RATE, n_a)
        lo, hi = _v(ws, _O_LO, n_a), _v(ws, _O_HI, n_a)
        for k in range(n_a):
            a = max(lower[k], f_prev[k] - rate[k])
            lo[k] = a
            hi[k] = max(a, min(upper[k], f_prev[k] + rate[k]))
    y = _v(ws, _O_Y, n_q)
    d, work, kkt = _v(ws, _O_D, n_a), _v(ws, _O_WORK, int(ws[_O_Y] - ws[_O_WORK])), \
        _v(ws, _O_KKT, dn.N_INFO)
    max_iter = int(ws[_MAX_ITER])
    warm = False
    for i in range(n_q):
        if y[i] != 0.0:
            warm = True
            break
    iters = 0
    for _ in range(2):  # one call site: the solve is inlined here once
        status, more = dn.solve(d, g, jat, f_q, lo, hi, y, f_a, work, kkt, max_iter)
        iters += more
        if status <= dn.INFEASIBLE or not warm:
            break
        warm = False  # not certified from the warm start: once more from y = 0
        y[:] = 0.0
    if status != dn.SOLVED or not kkt[6] <= dn.WARM_LIMIT:
        y[:] = 0.0  # a ray, a failed run or huge multipliers are no warm start
    if status == dn.SOLVED:
        d2 = clip_and_residual(f_a, lo, hi, jat, f_q, achieved)
        if d2 <= ws[_TOL2] * (fq2 if fq2 > 1.0 else 1.0):
            return OPTIMAL, iters
    for k in range(n_a):  # hold: the previous command, clipped
        f_a[k] = min(max(f_prev[k], lo[k]), hi[k])
    clip_and_residual(f_a, lo, hi, jat, f_q, achieved)
    return (INFEASIBLE if status == dn.INFEASIBLE else FAILED), iters


@nb.njit(cache=True, nogil=True, error_model="numpy")
def tick_many(ws, qs, f_qs, f_prev, f_a, achieved, iterations, start
              ):  # pragma: no cover - compiled
    """:func:`tick` on rows ``start, start + 1, ...`` of a batch, each from the previous command.

    Row ``i`` starts from ``f_a[i - 1]`` (``f_prev`` for ``i == start``) and
    writes ``f_a[i]``, ``achieved[i]``, ``iterations[i]``. Stops at the first
    row whose code is not OPTIMAL; returns ``(row, code)``, or ``(len(qs),
    OPTIMAL)`` when every row was done.
    """
    prev = f_prev
    for i in range(start, qs.shape[0]):
        code, it = tick(ws, qs[i], f_qs[i], prev, f_a[i], achieved[i])
        iterations[i] = it
        if code != OPTIMAL:
            return i, code
        prev = f_a[i]
    return qs.shape[0], OPTIMAL
