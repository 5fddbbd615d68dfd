"""The real-time allocator: split a desired generalized force across all actuators.

Typical use, once per control tick::

    alloc = hctctrl.Allocator(system)              # default backend: daqp
    res = alloc.allocate(q, f_q)
    res.thrust, res.tension, res.torque            # commands [N, N, N m]

Each call: (1) validates ``q`` and ``f_q``; (2) evaluates J_a^T(q) into a
preallocated buffer; (3) runs the F_q pre-check (:mod:`.precheck`); (4) solves
the QP of :mod:`.problem` with a persistent backend, warm-started; (5) on an
infeasible request, the chosen mode (least squares by default, or direction
preserving scaling); on a solver failure, the other backends, then least
squares, then a clipped hold; (6) clips to the bounds and reports.

Defaults (all settable at construction and per call):

* weights ``W``: thrusters 1e-2 (thrust costs power), cables 1e-4 (tension is
  cheap on a platform winch), joints 1e-3 [1/N^2, 1/(N m)^2];
* ``f_ref``: zero thrust and torque, cables at a preferred tension
  ``f_min + 0.1 (f_max - f_min)`` (118 N for the paper's cables);
* continuity ``R = 1e-4 I``: a small pull towards the previous command;
* no rate limits; infeasible mode ``"least_squares"`` with priorities 10 on
  rotational vehicle DOFs (attitude wins), 1 elsewhere, penalty 1e6.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.allocation.backends import PERSISTENT, Backend, available_backends, make_backend
from hctctrl.allocation.precheck import EMPTY_F, EMPTY_I, FqPrecheck
from hctctrl.allocation.problem import AllocationProblem, least_squares_terms
from hctctrl.allocation.result import AllocationResult, AllocationStatus
from hctctrl.exceptions import AllocationError, HCTError
from hctctrl.model.system import HCTSystem

DEFAULT_WEIGHTS = {"thruster": 1e-2, "cable": 1e-4, "joint": 1e-3}
MODES = ("least_squares", "scale")


def _finite(x: FloatArray) -> bool:
    return math.isfinite(float(x @ x))


def default_backend() -> str:
    """The fastest installed backend that meets the accuracy bar (daqp, see the README)."""
    names = available_backends()
    for n in PERSISTENT:
        if n in names:
            return n
    return names[0] if names else "daqp"


class Allocator:
    """QP wrench distribution for one :class:`HCTSystem` (thrusters, cables, joints).

    Parameters
    ----------
    system : HCTSystem
    solver : str, optional
        ``"daqp"`` (default), ``"proxsuite"``, ``"osqp"`` or ``"qpsolvers:<name>"``.
    weights : array_like or dict, optional
        Diagonal of W (n_a,), or ``{"thruster": w, "cable": w, "joint": w}``.
    f_ref : array_like, optional
        Preferred command (n_a,) [N, N m].
    continuity : float or array_like
        Diagonal of R.
    rate_limit : float or array_like, optional
        Largest change per call |f - f_prev| (n_a,) [N, N m per tick].
    infeasible : {"least_squares", "scale"}
        What to do with a request outside F_q.
    priority : array_like, optional
        Per-DOF weights P (n_q,) of the least-squares mode.
    ls_weight : float
        Penalty rho of the least-squares mode.
    precheck : bool
        Use the F_q pre-check.
    refresh_tol : float, optional
        F_q refresh threshold [N] (see :mod:`hctctrl.allocation.precheck`).
    feasibility_tol : float
        Relative equality residual accepted as exact.
    fallback : bool
        Try the other backends when the chosen one fails.
    """

    def __init__(
        self,
        system: HCTSystem,
        solver: str | None = None,
        *,
        weights: Any = None,
        f_ref: Any = None,
        continuity: Any = 1e-4,
        rate_limit: Any = None,
        infeasible: str = "least_squares",
        priority: Any = None,
        ls_weight: float = 1e6,
        precheck: bool = True,
        refresh_tol: float | None = None,
        feasibility_tol: float = 1e-6,
        fallback: bool = True,
    ) -> None:
        if not isinstance(system, HCTSystem):
            raise AllocationError(
                f"system must be an HCTSystem, got {type(system).__name__}; build one with "
                "hctctrl.models.paper_planar() or hctctrl.load_system(path)"
            )
        self.system = system
        n, nq = system.n_a, system.n_q
        self.n_a, self.n_q = n, nq
        self.solver = solver or default_backend()
        self._lower0, self._upper0 = (b.copy() for b in system.actuator_bounds())
        self._available = np.ones(n, dtype=bool)
        self._lower, self._upper = self._lower0.copy(), self._upper0.copy()
        kinds = system.actuator_kinds
        self._slices = (system.thrusters, system.cables, system.joints)
        self.weights = self._weights(weights, kinds)
        pref = self._lower0 + 0.1 * (self._upper0 - self._lower0)
        default_ref = np.where(np.array(kinds) == "cable", pref, 0.0)
        self.f_ref = self._vec("f_ref", f_ref, n) if f_ref is not None else np.clip(
            default_ref, self._lower0, self._upper0)
        self.continuity = self._diag("continuity", continuity, n, positive_ok=True)
        self.rate_limit = None if rate_limit is None else self._diag("rate_limit", rate_limit, n)
        self.infeasible = self._mode(infeasible)
        if priority is None:
            pr = np.ones(nq)
            rot = slice(2, 3) if system.planar else slice(3, 6)
            pr[rot] = 10.0
            self.priority = pr
        else:
            self.priority = self._vec("priority", priority, nq)
        self.ls_weight = float(ls_weight)
        self.feasibility_tol = float(feasibility_tol)
        self._tol2 = self.feasibility_tol**2
        self.fallback = bool(fallback)
        self.use_precheck = bool(precheck)
        from hctctrl.allocation import _compiled  # lazy: numba only once an allocator exists

        self._linear_term = _compiled.linear_term
        self._front = _compiled.front
        self._clip_residual = _compiled.clip_and_residual
        self._pre = FqPrecheck(self._lower, self._upper, refresh_tol)
        # persistent work buffers
        self._jat = np.zeros((nq, n))
        system._act.fill_constant(self._jat)
        self._h = np.diag(self.weights + self.continuity)
        self._backends: dict[tuple, Backend] = {}
        self._primary_be = self._backend(self.solver, nq)  # fail now if the solver is missing
        self._backend(self.solver, nq, n + nq)  # least-squares workspace, ready before the loop
        self._ls: tuple[FloatArray, ...] | None = None
        self.f_prev = np.clip(self.f_ref, self._lower, self._upper)
        self._neg_wf = -(self.weights * self.f_ref)
        self._chain = [self.solver] + (
            [n for n in PERSISTENT if n != self.solver] if self.fallback else []
        )
        self.ticks = 0
        self.warm_up()

    def warm_up(self) -> None:
        """Compile (or load from numba's disk cache) the tick's kernels now, not in the loop.

        Called by the constructor: two allocations of a feasible request at the
        default configuration (the first takes the numpy path, the second the
        compiled front), then the allocator forgets them (F_q, ``f_prev``,
        ``ticks``). A later call with other argument types (say read-only or
        non-contiguous arrays) compiles once more, about 1 s the first time on a
        machine, then comes from the cache.
        """
        q = np.array(self.system.default_configuration(), dtype=float)
        f_q = self.actuation_matrix(q) @ np.clip(self.f_ref, self._lower, self._upper)
        for _ in range(2):
            self.allocate(q, f_q)
        self._pre.set_bounds(self._lower, self._upper)
        self._pre.refreshes = 0
        self.reset()
        self.ticks = 0

    # ----------------------------------------------------------- validation
    @staticmethod
    def _vec(name: str, value: Any, n: int) -> FloatArray:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError) as exc:
            raise AllocationError(f"{name} = {value!r} is not numeric") from exc
        if arr.shape != (n,):
            raise AllocationError(f"{name} must have shape ({n},), got {arr.shape}")
        if not np.isfinite(arr).all():
            raise AllocationError(
                f"{name} = {arr.tolist()} contains NaN or inf; pass finite values"
            )
        return arr

    def _diag(self, name: str, value: Any, n: int, positive_ok: bool = False) -> FloatArray:
        arr = np.full(n, value, dtype=float) if np.isscalar(value) else self._vec(name, value, n)
        if not np.isfinite(arr).all() or np.any(arr < 0):
            raise AllocationError(f"{name} = {arr.tolist()} must be finite and >= 0")
        return arr

    def _weights(self, weights: Any, kinds: tuple[str, ...]) -> FloatArray:
        if weights is None or isinstance(weights, dict):
            table = dict(DEFAULT_WEIGHTS)
            if weights is not None:
                unknown = set(weights) - set(table)
                if unknown:
                    raise AllocationError(
                        f"weights has unknown kind(s) {sorted(unknown)}; use {sorted(table)}"
                    )
                table.update(weights)
            w = np.array([float(table[k]) for k in kinds])
        else:
            w = self._vec("weights", weights, self.n_a)
        if not np.isfinite(w).all() or np.any(w <= 0):
            raise AllocationError(
                f"weights = {w.tolist()} must be finite and > 0 (the QP must be strictly convex)"
            )
        return w

    @staticmethod
    def _mode(mode: str) -> str:
        if mode not in MODES:
            raise AllocationError(f"infeasible = {mode!r} is unknown; use one of {MODES}")
        return mode

    # ------------------------------------------------------------- faults
    @property
    def available(self) -> np.ndarray:
        """Which actuators may be used (n_a,) bool; read-only copy."""
        out = self._available.copy()
        out.setflags(write=False)
        return out

    def set_available(self, mask: Any) -> None:
        """Mark actuators available (True) or failed (False) from now on.

        A failed thruster or joint is held at 0; a slack or cut cable is removed
        (its tension is 0, its minimum tension no longer applies). F_q and the
        QP follow at the next call.
        """
        m = np.asarray(mask, dtype=bool)
        if m.shape != (self.n_a,):
            raise AllocationError(
                f"mask must be a boolean array of shape ({self.n_a},), got {m.shape}; order is "
                f"thrusters, cables, joints: {list(self.system.actuator_names)}"
            )
        self._available = m.copy()
        self._lower = np.where(m, self._lower0, 0.0)
        self._upper = np.where(m, self._upper0, 0.0)
        self._pre.set_bounds(self._lower, self._upper)
        self.f_prev = np.clip(self.f_prev, self._lower, self._upper)

    def reset(self) -> None:
        """Forget the previous command (continuity and rate limits restart from f_ref)."""
        self.f_prev = np.clip(self.f_ref, self._lower, self._upper)

    # ------------------------------------------------------------ helpers
    def _backend(self, name: str, n_eq: int, n: int | None = None) -> Backend:
        """Backend ``name`` for ``n`` variables (default n_a) and ``n_eq`` equalities."""
        nv = self.n_a if n is None else n
        key = (name, n_eq) if nv == self.n_a else (name, n_eq, nv)
        be = self._backends.get(key)
        if be is None:
            be = make_backend(name, nv, n_eq)
            self._backends[key] = be
        return be

    def _box(self, rate: FloatArray | None) -> tuple[FloatArray, FloatArray]:
        if rate is None:
            return self._lower, self._upper
        lo = np.maximum(self._lower, self.f_prev - rate)
        hi = np.minimum(self._upper, self.f_prev + rate)
        return lo, np.maximum(lo, hi)

    def actuation_matrix(self, q: FloatArray) -> FloatArray:
        """J_a^T(q) in the allocator's buffer (overwritten by the next call)."""
        self.system._act.fill(q, self._jat)
        return self._jat

    def problem(self, q: Any, f_q: Any) -> AllocationProblem:
        """The exact QP the next :meth:`allocate` would solve (copies, for inspection)."""
        qq = self._vec("q", q, self.n_q)
        fq = self._vec("f_q", f_q, self.n_q)
        jat = self.actuation_matrix(qq).copy()
        lo, hi = self._box(self.rate_limit)
        g = -(self.weights * self.f_ref + self.continuity * self.f_prev)
        return AllocationProblem(self._h.copy(), g, jat, fq.copy(), lo.copy(), hi.copy())

    # ------------------------------------------------------------- the call
    def allocate(self, q: Any, f_q: Any, **overrides: Any) -> AllocationResult:
        """Actuator commands that produce ``f_q`` at ``q`` (eq. 7) within every limit.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        f_q : array_like
            Desired generalized force (n_q,) [N, N m].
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
        t0 = time.perf_counter()
        nq = self.n_q
        qq = np.asarray(q, dtype=float)
        fq = np.asarray(f_q, dtype=float)
        if qq.shape != (nq,) or fq.shape != (nq,):
            self._vec("q", q, nq)
            self._vec("f_q", f_q, nq)
        h, w, r, f_ref, rate, mode = self._h, self.weights, self.continuity, self.f_ref, \
            self.rate_limit, self.infeasible
        h_custom = False
        if overrides:
            h, w, r, f_ref, rate, mode, h_custom = self._overrides(overrides)
        g = np.empty(self.n_a)  # fresh: problem() and the fallbacks may keep it
        neg_wf = self._neg_wf if f_ref is self.f_ref and w is self.weights else -(w * f_ref)
        jat, pre = self._jat, self._pre
        if self.use_precheck and pre.ready:
            # one compiled call: input check, g, J_a^T(q), pre-check bound and slack
            act = self.system._act
            code, fq2, pre.delta, low = self._front(
                qq, fq, neg_wf, r, self.f_prev, g, act._tw, act._anchors_c, act._attach_c, jat,
                pre.j_ref, pre.bmax, pre.normals, pre.offsets, pre._slack, not act.planar)
            if code:
                self._bad_input(q, f_q, qq)
            verdict, bad, amount = pre.classify(jat, fq, low)
        else:
            # g = -W f_ref - R f_prev, and f_q . f_q (NaN if q or f_q is not finite)
            fq2 = self._linear_term(qq, fq, neg_wf, r, self.f_prev, g)
            if fq2 != fq2:
                self._bad_input(q, f_q, qq)
            jat = self.actuation_matrix(qq)
            if self.use_precheck:
                verdict, bad, amount = pre.check(jat, fq)
            else:
                verdict, bad, amount = "off", EMPTY_I, EMPTY_F
        if verdict == "inside" and rate is not None:
            verdict = "band"  # F_q is for the full box, not the rate-limited one
        lo, hi = (self._lower, self._upper) if rate is None else self._box(rate)
        note = ""
        x: FloatArray | None = None
        achieved = None
        status = AllocationStatus.OPTIMAL
        solver_used, iters = self.solver, -1
        feasible = verdict == "inside"
        scale = 1.0
        if verdict != "outside":
            # the chosen backend first (almost always enough), then the others
            failures: list[str] = []
            for k, name in enumerate(self._chain):
                try:
                    be = self._primary_be if k == 0 else self._backend(name, nq)
                except HCTError:
                    continue
                res = self._solve(be, h, g, jat, fq, lo, hi, h_custom)
                if res[1] == "solved":
                    achieved = self._clip_and_check(res[0], jat, fq, lo, hi, fq2)
                    if achieved is None:
                        res = (res[0], "inaccurate: equality residual above feasibility_tol", -1)
                if res[1] == "solved":
                    x, iters, solver_used = res[0], res[2], name
                    feasible = True
                    if failures:
                        status = AllocationStatus.FALLBACK
                        note = f"{'; '.join(failures)}; solved by {name}"
                    break
                if res[1] == "infeasible" and verdict != "inside":
                    break  # a trusted infeasibility verdict: go to the infeasible mode
                failures.append(f"{name} failed ({res[1]})")
            if x is None and failures:
                note = "; ".join(failures)
        if x is None:
            x, status, solver_used, iters, scale, note = self._infeasible(
                mode, h, g, jat, fq, lo, hi, feasible, note, h_custom
            )
        if achieved is None or status is not AllocationStatus.OPTIMAL and \
                status is not AllocationStatus.FALLBACK:
            np.maximum(x, lo, out=x)  # solvers stop at a tolerance: clip to the box
            np.minimum(x, hi, out=x)
            achieved = jat @ x  # the residual is reported after clipping, by the result
        self.f_prev = x
        self.ticks += 1
        x.setflags(write=False)
        return AllocationResult._fast(
            x, status, feasible, fq, achieved, scale, solver_used, iters,
            time.perf_counter() - t0, verdict, bad, amount, note, self._slices,
        )

    def _bad_input(self, q: Any, f_q: Any, qq: FloatArray) -> None:
        """Raise the error that names the bad argument (NaN/inf input or a zero-length cable)."""
        self._vec("q", q, self.n_q)
        self._vec("f_q", f_q, self.n_q)
        self.actuation_matrix(qq)  # raises ModelError for a zero-length cable
        raise AllocationError(f"q = {q!r} or f_q = {f_q!r} was rejected by the compiled check")

    def _clip_and_check(self, x: FloatArray, jat: FloatArray, fq: FloatArray, lo: FloatArray,
                        hi: FloatArray, fq2: float) -> FloatArray | None:
        """Clip ``x`` in place; ``J x`` if ``||J x - f_q|| <= tol max(1, ||f_q||)``, else None.

        ``fq2`` is ``f_q @ f_q``, already computed by the input check.
        """
        achieved = np.empty(self.n_q)
        d2 = self._clip_residual(x, lo, hi, jat, fq, achieved)
        return achieved if d2 <= self._tol2 * (fq2 if fq2 > 1.0 else 1.0) else None

    def _solve(self, be: Backend, h: FloatArray, g: FloatArray, a: FloatArray, b: FloatArray,
               lo: FloatArray, hi: FloatArray, h_custom: bool) -> tuple[FloatArray, str, int]:
        try:
            out = be.solve(h, g, a, b, lo, hi, h_custom or be.h_stale)
        except Exception as exc:  # noqa: BLE001 - any solver exception means "try the next one"
            return (np.full(self.n_a, np.nan), f"exception {type(exc).__name__}: {exc}", -1)
        be.h_stale = h_custom
        return out  # NaN in x fails the accuracy check of _clip_and_check

    def _infeasible(self, mode, h, g, jat, fq, lo, hi, feasible, note, h_custom):
        """Least squares or direction-preserving scaling; HOLD if every solver fails."""
        if mode == "scale" and self.use_precheck:
            if self._pre.delta > 0.0:
                self._pre.refresh(jat)  # lambda must be exact: use F_q at this J
            lam = self._pre.largest_scale(fq)
            if np.isfinite(lam):
                lam *= 1.0 - 1e-9
                res = self._solve(self._backend(self.solver, self.n_q), h, g, jat, lam * fq,
                                  lo, hi, h_custom)
                if res[1] == "solved" and _finite(res[0]):
                    return (res[0], AllocationStatus.SCALED, self.solver, res[2], lam, note)
                note = (note + "; " if note else "") + "scaled request failed, least squares"
            else:
                note = (note + "; " if note else "") + "origin outside F_q, least squares"
        n, nq = self.n_a, self.n_q
        if h_custom or self._ls is None:
            self._ls = least_squares_terms(h, self.priority, self.ls_weight, nq)
        h_ls, a_ls, lo_ls, hi_ls, g_ls = self._ls
        a_ls[:, :n] = jat
        g_ls[:n] = g
        lo_ls[:n] = lo
        hi_ls[:n] = hi
        failures: list[str] = []
        for name in self._chain:
            try:
                be = self._backend(name, nq, n + nq)
            except HCTError:
                continue
            res = self._solve(be, h_ls, g_ls, a_ls, fq, lo_ls, hi_ls, h_custom)
            if res[1] == "solved" and _finite(res[0]):
                if feasible:
                    failures.insert(0, "feasible request, exact solves failed")
                if failures:
                    note = "; ".join(([note] if note else []) + failures)
                return (res[0][:n].copy(), AllocationStatus.LEAST_SQUARES, name, res[2], 1.0,
                        note)
            failures.append(f"least squares with {name} failed ({res[1]})")
        note = "; ".join(([note] if note else []) + failures
                         + ["every solver failed: holding previous command"])
        return (self.f_prev.copy(), AllocationStatus.HOLD, "none", 0, 1.0, note)

    def _overrides(self, ov: dict[str, Any]):
        allowed = {"weights", "f_ref", "continuity", "rate_limit", "infeasible", "f_prev"}
        unknown = set(ov) - allowed
        if unknown:
            raise AllocationError(
                f"allocate() got unknown override(s) {sorted(unknown)}; allowed: {sorted(allowed)}"
            )
        n = self.n_a
        w = self._weights(ov["weights"], self.system.actuator_kinds) if "weights" in ov \
            else self.weights
        r = self._diag("continuity", ov["continuity"], n, True) if "continuity" in ov \
            else self.continuity
        f_ref = self._vec("f_ref", ov["f_ref"], n) if "f_ref" in ov else self.f_ref
        rate = self.rate_limit
        if "rate_limit" in ov:
            rate = None if ov["rate_limit"] is None else self._diag("rate_limit",
                                                                    ov["rate_limit"], n)
        mode = self._mode(ov["infeasible"]) if "infeasible" in ov else self.infeasible
        if "f_prev" in ov:
            self.f_prev = np.clip(self._vec("f_prev", ov["f_prev"], n), self._lower, self._upper)
        custom = "weights" in ov or "continuity" in ov
        h = np.diag(w + r) if custom else self._h
        return h, w, r, f_ref, rate, mode, custom
