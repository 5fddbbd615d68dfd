"""The real-time allocator: split a desired generalized force across all actuators.

Typical use, once per control tick::

    alloc = hctctrl.Allocator(system)              # default backend: dualnewton
    res = alloc.allocate(q, f_q)
    res.thrust, res.tension, res.torque            # commands [N, N, N m]

With the default backend (``dualnewton``) and no per-call overrides, a call
first tries the *compiled tick* (:func:`hctctrl.allocation._tick.tick` on the
allocator's :class:`~hctctrl.allocation._tick_model.TickModel` and ``TickData``):
the finiteness check, J_a^T(q), the linear term, the warm-started dual
Newton solve, its KKT certificate, clipping and the residual test in one
compiled call; a certified answer is returned at once (pre-check verdict
``"certified"``: a KKT-certified optimum proves the request feasible, so the
F_q test is not needed). The call enters the compiled code through the
overload's own entry point (:func:`hctctrl.allocation.tick.direct_entry`:
numba's dispatcher would type the arrays again on every call), with the
model and data given by their addresses (:func:`hctctrl.allocation._tick.tick_at`),
which is why ``q`` must be C-contiguous float64 to pass as it is. Anything else (an
infeasible request, a solve that cannot be certified) takes the general path,
which is exactly what the allocator did before the compiled tick existed:

Each call: (1) validates ``q`` and ``f_q``; (2) evaluates J_a^T(q) into a
preallocated buffer; (3) runs the F_q pre-check (:mod:`.precheck`); (4) solves
the QP of :mod:`.problem` with a persistent backend, warm-started, then the
fallbacks (:mod:`.chain`); (5) for a request the QP cannot produce, the
infeasible mode (:mod:`.infeasible`: :mod:`.least_squares` by default, or
:mod:`.scaling`), and a clipped hold if every solver fails; (6) clips to the
bounds and reports. Steps (1)-(3) are one compiled call
(:func:`hctctrl.allocation._tick.front`, on the same model and data) once
F_q is known. The defaults
of every option are in :mod:`.options`.
"""

from __future__ import annotations

import time
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import FloatArray
from hctctrl.allocation import options as opt
from hctctrl.allocation.backends import BackendStatus
from hctctrl.allocation.infeasible import TickQP, join, resolve
from hctctrl.allocation.overrides import call_settings
from hctctrl.allocation.precheck import EMPTY_F, EMPTY_I, PrecheckVerdict
from hctctrl.allocation.result import (
    AllocationResult,
    AllocationStatus,
    AllocatorDiagnostics,
    BatchAllocationResult,
)
from hctctrl.allocation.shortfall import gave_up_note
from hctctrl.allocation.state import AllocatorState
from hctctrl.allocation.tick import CompiledTick
from hctctrl.exceptions import AllocationError

_F64 = np.dtype(np.float64)
_ND, _empty, _clock = np.ndarray, np.empty, time.perf_counter
_SOLVED, _INFEASIBLE = BackendStatus.SOLVED, BackendStatus.INFEASIBLE
_INSIDE, _OUTSIDE, _BAND, _OFF = (PrecheckVerdict.INSIDE, PrecheckVerdict.OUTSIDE,
                                  PrecheckVerdict.BAND, PrecheckVerdict.OFF)
_OPT = AllocationStatus.OPTIMAL
_build = AllocationResult.build

__all__ = ["Allocator", "AllocatorDiagnostics"]


def _contiguous(a: np.ndarray) -> bool:
    """C-contiguous and aligned (``flags.carray`` also asks for writeable)."""
    flags = a.flags
    return bool(flags.c_contiguous and flags.aligned)


class Allocator(AllocatorState):
    """QP wrench distribution for one :class:`~hctctrl.HCTSystem` (thrusters, cables, joints).

    Parameters
    ----------
    system : HCTSystem
    solver : str, optional
        ``"dualnewton"`` (default), ``"daqp"``, ``"proxsuite"``, ``"osqp"``, ``"qpsolvers:<name>"``
        or a name given to :func:`~hctctrl.allocation.backends.register_backend`.
    weights, f_ref, continuity, rate_limit, infeasible, priority, ls_weight, feasibility_tol
        See :class:`~hctctrl.allocation.options.AllocatorOptions` (W, preferred
        command [N, N m], R, largest change per call [N, N m], mode for requests
        outside F_q, least-squares priorities P and penalty rho, relative
        equality residual accepted as exact).
    precheck : bool
        Use the F_q pre-check.
    refresh_tol : float, optional
        F_q refresh threshold [N] (see :mod:`hctctrl.allocation.precheck`).
    fallback : bool or sequence of str
        After the chosen backend fails: the other built-in backends (True), none
        (False), or these, in this order.
    """

    def allocate(self, q: ArrayLike, f_q: ArrayLike, **overrides: Any) -> AllocationResult:
        """Actuator commands that produce ``f_q`` at ``q`` (eq. 7) within every limit.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad]. A C-contiguous, aligned float64 array
            is read as it is (the fastest call); anything else is converted to
            one first (a copy; the same answer).
        f_q : array_like
            Desired generalized force (n_q,) [N, N m]; copied (the result keeps it).
        **overrides
            Per-call ``weights``, ``f_ref``, ``continuity``, ``rate_limit``,
            ``infeasible``, ``f_prev``.

        Returns
        -------
        AllocationResult
            Never raises inside the loop for an infeasible request or a solver
            failure; bad input raises :class:`~hctctrl.exceptions.AllocationError`
            before any solver runs.
        """
        t0 = _clock()
        # (1) the request: C-contiguous float64 arrays of the right shape pass as they are
        if type(q) is not _ND or q.dtype is not _F64 or q.shape != self._shape_q or not (
                q.flags.carray or _contiguous(q)):
            q = opt.vector("q", q, self.n_q)  # a new C-contiguous array
        if type(f_q) is _ND and f_q.dtype is _F64 and f_q.shape == self._shape_q:
            fq = f_q.copy()  # the caller may reuse its buffer (a copy is C-contiguous)
        else:
            fq = opt.vector("f_q", f_q, self.n_q)
        fast = self._fast_tick
        if fast is not None and not overrides:  # (1)-(6) in one compiled call (_tick.tick)
            call, pair, n_a, n_q, solver, verdict, layout = fast  # _FastTick's fields
            x = _empty(n_a)
            achieved = _empty(n_q)
            code, iters = call(pair, q, fq, self._f_prev, x, achieved)
            if code == 0:
                x.setflags(False)  # type: ignore[call-arg]  # write=False (positional: faster)
                self._f_prev = x  # read-only, as the f_prev setter makes it
                self.ticks += 1
                return _build(x, _OPT, True, fq, achieved, 1.0, solver, iters, _clock() - t0,
                              verdict, EMPTY_I, EMPTY_F, "", layout)
            if code < 3:
                self._bad_input(q, fq)
            # not certified (infeasible, or the solver could not tell): the general path
        return self._allocate_general(q, fq, t0, overrides)

    def _allocate_general(self, q: FloatArray, fq: FloatArray, t0: float,
                          overrides: dict[str, Any]) -> AllocationResult:
        """Steps (2)-(6) of the module docstring for a checked request (``fq`` owned)."""
        hessian, rate, mode, custom = self._hessian, self.rate_limit, self.infeasible, False
        if overrides:
            cs = call_settings(self.options, hessian, overrides, self.system.actuator_kinds)
            hessian, rate, mode, custom = cs.hessian, cs.rate_limit, cs.infeasible, \
                cs.custom_hessian
            if cs.f_prev is not None:
                self.f_prev = np.clip(cs.f_prev, self._lower, self._upper)
        g = np.empty(self.n_a)  # fresh: problem() and the fallbacks may keep it
        jat, pre = self._jat, self._pre
        # (2)-(3) g = -W f_ref - R f_prev, J_a^T(q), the pre-check
        if pre is not None and pre.ready and not overrides:
            if pre.version != self._pre_version:
                self._bind_precheck()
            code, fq2, delta, low = self._tick_kernels.front_at(self._pair, q, fq,
                                                                self._f_prev, g)
            if code:
                self._bad_input(q, fq)
            verdict, bad, amount = pre.classify(jat, fq, delta, low)
        else:
            neg_wf = -(cs.weights * cs.f_ref) if overrides else self._neg_wf
            r = cs.continuity if overrides else self.continuity
            fq2 = self._kernels.linear_term(q, fq, neg_wf, r, self._f_prev, g)
            if fq2 != fq2:
                self._bad_input(q, fq)
            self._act.fill(q, jat)
            verdict, bad, amount = pre.check(jat, fq) if pre is not None else (
                _OFF, EMPTY_I, EMPTY_F)
        if verdict is _INSIDE and rate is not None:
            verdict = _BAND  # F_q is for the full box, not the rate-limited one
        lo, hi = self._box(rate)
        # (4) the exact QP: the chosen backend (almost always enough), then the fallbacks
        status, scale, note, feasible = AllocationStatus.OPTIMAL, 1.0, "", verdict is _INSIDE
        x: FloatArray | None = None
        achieved: FloatArray | None = None
        if verdict is not _OUTSIDE:
            res = self._chain.solve(self._chain.primary, hessian, g, jat, fq, lo, hi, custom)
            if res.status is _SOLVED:
                achieved = self._clip_and_check(res.x, jat, fq, lo, hi, fq2)
            if achieved is not None:
                x, solver_used, iters = res.x, self.solver, res.iterations
            elif not (res.status is _INFEASIBLE and verdict is not _INSIDE):
                check = lambda x: self._clip_and_check(x, jat, fq, lo, hi, fq2)  # noqa: E731
                x, solver_used, iters, achieved, note = self._chain.fallbacks(
                    res, (hessian, g, jat, fq, lo, hi, custom), check, verdict is _INSIDE)
                status = AllocationStatus.FALLBACK if x is not None else status
            feasible = feasible or x is not None
        # (5) infeasible (or every exact solve failed): the mode, then HOLD
        if x is None:
            out = resolve(mode, TickQP(hessian, g, jat, fq, lo, hi, custom), self._ls, pre,
                          self.f_prev, feasible, note, self.options.feasibility_tol)
            x, status, solver_used, iters, scale, note = out
            np.maximum(x, lo, out=x)  # (6) solvers stop at a tolerance: clip to the box
            np.minimum(x, hi, out=x)
            achieved = jat @ x  # the residual is reported after clipping, by the result
            o = self.options
            note = join(gave_up_note(self._layout, fq, achieved, status, o.priority,
                                     o.ls_weight, scale), note)
        if not (x.dtype is _F64 and x.flags.c_contiguous):  # the compiled tick's f_prev type
            x = np.ascontiguousarray(x, dtype=float)
        x.setflags(write=False)
        self._f_prev = x
        self.ticks += 1
        return AllocationResult.build(
            x, status, feasible, fq, cast(FloatArray, achieved), scale, solver_used, iters,
            time.perf_counter() - t0, verdict, bad, amount, note, self._layout,
        )

    def compiled_tick(self, warm_start: bool = False) -> CompiledTick:
        """The feasible tick as a numba-compiled function, for a user's own compiled loop.

        Parameters
        ----------
        warm_start : bool, optional
            False: the data starts cold (zero multipliers); True: it is a copy of
            the allocator's own, multipliers included, so that the compiled loop
            continues the allocator's sequence of ``allocate()`` answers bit for bit.

        Returns
        -------
        CompiledTick
            ``function(model, data, q, f_q, f_prev, f_a, achieved) -> (code,
            iterations)``: the same compiled call :meth:`allocate` makes first,
            with this allocator's model (the box, faults and options as they
            are now: :meth:`set_available` builds the allocator a new one, so
            call again after it) and a data of its own (J_a^T, multipliers and
            buffers). See :class:`~hctctrl.allocation.tick.CompiledTick` for the
            codes and an example.

        Raises
        ------
        AllocationError
            When the allocator's backend is not ``dualnewton`` (the compiled tick
            is that solver).
        """
        if not self._fast:
            raise AllocationError(
                f"compiled_tick() needs the dualnewton backend with W + R > 0; this "
                f"allocator uses solver = {self.solver!r}: build Allocator(system) or "
                "Allocator(system, 'dualnewton')")
        data = self._data.copy() if warm_start else self._model.create_data()
        return CompiledTick(self._tick_kernels.tick, self._model, data, self.n_a, self.n_q,
                            np.array(self.f_prev, dtype=float))

    def allocate_many(self, qs: ArrayLike, f_qs: ArrayLike) -> BatchAllocationResult:
        """:meth:`allocate` on each row in order, compiled over the batch.

        Row ``i`` continues from row ``i - 1``'s command (the continuity term and
        rate limits see the batch as consecutive ticks), exactly as a loop of
        :meth:`allocate` calls would; rows the compiled tick certifies are done in
        one compiled loop, the others (infeasible requests, uncertified solves)
        by :meth:`allocate`'s general path.

        Parameters
        ----------
        qs : array_like
            (N, n_q) configurations [m, rad].
        f_qs : array_like
            (N, n_q) requests [N, N m] (copied).

        Returns
        -------
        BatchAllocationResult
        """
        t0 = time.perf_counter()
        qs, fqs = opt.rows("qs", qs, self.n_q), opt.rows("f_qs", f_qs, self.n_q)
        if qs.shape[0] != fqs.shape[0]:
            raise AllocationError(f"qs has {qs.shape[0]} rows and f_qs {fqs.shape[0]}; pass "
                                  "one request per configuration")
        n = qs.shape[0]
        f_a, achieved = np.empty((n, self.n_a)), np.empty((n, self.n_q))
        iters = np.zeros(n, dtype=np.int64)
        compiled = np.zeros(n, dtype=bool)
        feasible = np.ones(n, dtype=bool)
        status = [_OPT] * n
        notes = [""] * n
        i = 0
        while i < n:
            if self._fast:
                j, code = self._tick_kernels.tick_many(self._model, self._data, qs, fqs,
                                                       self._f_prev.copy(), f_a, achieved, iters, i)
                compiled[i:j] = True
                if j > i:
                    self.f_prev = f_a[j - 1]  # a read-only copy
                    self.ticks += j - i
                i = j
                if i == n:
                    break
                if code < 3:
                    self._bad_input(qs[i], fqs[i])
            res = self._allocate_general(qs[i], fqs[i].copy(), time.perf_counter(), {})
            f_a[i], achieved[i], iters[i] = res.f_a, res.achieved, res.iterations
            feasible[i], status[i], notes[i] = res.feasible, res.status, res.note
            i += 1
        f_a.setflags(write=False)
        return BatchAllocationResult(f_a, fqs, achieved, tuple(status), feasible, iters,
                                     compiled, tuple(notes), time.perf_counter() - t0)

    def _bind_precheck(self) -> None:
        """Point the tick's data at the pre-check's current F_q."""
        pre = self._pre
        if pre is None or pre.j_ref is None:  # never: called once the pre-check is ready
            raise AllocationError("internal: the F_q pre-check was bound before it was built; "
                                  "please report this as a bug")
        self._tick_kernels.bind_precheck(self._data, pre.j_ref, pre.bmax, pre.normals,
                                       pre.offsets, pre.slack)
        self._pre_version = pre.version

    def _bad_input(self, q: FloatArray, f_q: FloatArray) -> None:
        """Raise the error that names the bad argument (NaN/inf input or a zero-length cable)."""
        opt.vector("q", q, self.n_q)
        opt.vector("f_q", f_q, self.n_q)
        self._act.fill(q, self._jat)  # raises ModelError for a zero-length cable
        raise AllocationError(f"q = {q!r} or f_q = {f_q!r} was rejected by the compiled check")

    def _clip_and_check(self, x: FloatArray, jat: FloatArray, fq: FloatArray, lo: FloatArray,
                        hi: FloatArray, fq2: float) -> FloatArray | None:
        """Clip ``x`` in place; ``J x`` if ``||J x - f_q|| <= tol max(1, ||f_q||)``, else None."""
        achieved = np.empty(self.n_q)
        d2 = self._kernels.clip_and_residual(x, lo, hi, jat, fq, achieved)
        return achieved if d2 <= self._tol2 * (fq2 if fq2 > 1.0 else 1.0) else None
