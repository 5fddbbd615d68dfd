"""The allocator's state: options, bounds and faults, backends, buffers, the F_q pre-check.

:class:`AllocatorState` is the base of :class:`~hctctrl.allocation.Allocator`,
whose one method of its own is the tick (:meth:`~hctctrl.allocation.Allocator.allocate`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import FloatArray, MaskLike
from hctctrl.allocation import face
from hctctrl.allocation import options as opt
from hctctrl.allocation.backends.dualnewton_ import MAX_ITER as DUALNEWTON_MAX_ITER
from hctctrl.allocation.backends.dualnewton_ import DualNewtonBackend
from hctctrl.allocation.chain import BackendChain, default_backend, fallback_names
from hctctrl.allocation.least_squares import LeastSquares, least_squares_qp
from hctctrl.allocation.precheck import FqPrecheck, PrecheckVerdict
from hctctrl.allocation.problem import AllocationProblem
from hctctrl.allocation.result import AllocationResult, AllocatorDiagnostics, ResultLayout
from hctctrl.allocation.tick import direct_entry
from hctctrl.exceptions import AllocationError
from hctctrl.model.system import HCTSystem


class _FastTick(NamedTuple):
    """What ``allocate()`` reads for its compiled call, by name (stored as an exact tuple).

    ``allocate()`` unpacks it into these names at once. It keeps ``tuple(_FastTick(...))``:
    CPython unpacks only an exact tuple on its fast path (a NamedTuple's unpack goes
    through its iterator, about 1 % of an ``allocate()`` call).
    """

    entry: Any  #: the entry point of ``_tick.tick_at``'s overload (no dispatch)
    pair: np.ndarray  #: the addresses of the tick's model and data (int64, 2)
    n_a: int
    n_q: int
    solver: str  #: the result's ``solver``
    verdict: PrecheckVerdict  #: the result's ``precheck``
    layout: ResultLayout  #: the result's named views


class AllocatorState:
    """Everything an allocator keeps between ticks: options, bounds, backends, buffers, F_q.

    The tick is :meth:`hctctrl.allocation.Allocator.allocate`; build an
    :class:`~hctctrl.allocation.Allocator` (its docstring lists the parameters).

    Parameters
    ----------
    system : HCTSystem
        The system.
    solver : str | None, optional
        Name of the QP backend.
    weights : array_like, optional
        Diagonal of W (n_a,) or ``{kind: weight}``; None: the defaults.
    f_ref : array_like, optional
        Preferred command (n_a,) [N, N m]; None: the defaults.
    continuity : array_like, optional
        Weight R of the change from the previous command (scalar or (n_a,)).
    rate_limit : array_like, optional
        Largest change per call (n_a,) [N, N m]; None: none.
    infeasible : str, optional
        Mode for requests outside F_q: ``least_squares`` or ``scale``.
    priority : array_like, optional
        Least-squares priorities P of the generalized coordinates (n_q,); None:
        the defaults.
    ls_weight : float, optional
        Least-squares penalty rho.
    precheck : bool, optional
        Use the F_q pre-check (False: the QP decides every request alone).
    refresh_tol : float | None, optional
        Share of the thinnest half-width of F_q that the pre-check's drift bound
        may reach before F_q is recomputed.
    feasibility_tol : array_like, optional
        Relative equality residual accepted as exact.
    fallback : bool | Sequence[str], optional
        True: the other persistent backends after ``solver``; False: none; or
        the names to try.
    """

    def __init__(self, system: HCTSystem, solver: str | None = None, *, weights: Any = None,
                 f_ref: Any = None, continuity: Any = 1e-4, rate_limit: Any = None,
                 infeasible: str = "least_squares", priority: Any = None, ls_weight: Any = 1e6,
                 precheck: bool = True, refresh_tol: float | None = None,
                 feasibility_tol: Any = 1e-6, fallback: bool | Sequence[str] = True) -> None:
        if not isinstance(system, HCTSystem):
            raise AllocationError(
                f"system must be an HCTSystem, got {type(system).__name__}; build one with "
                "hctctrl.models.paper_planar() or hctctrl.load_system(path)")
        self.system = system
        self.n_a, self.n_q = n, nq = system.n_a, system.n_q
        self._shape_q = (nq,)
        self.options = o = opt.AllocatorOptions.build(
            system, weights, f_ref, continuity, rate_limit, infeasible, priority, ls_weight,
            feasibility_tol)
        self.solver = solver or default_backend()
        self._tol2 = o.feasibility_tol**2
        self._lower0, self._upper0 = system.actuator_bounds()
        self._available = np.ones(n, dtype=bool)
        self._lower, self._upper = self._lower0.copy(), self._upper0.copy()
        self._layout = ResultLayout.of(system, o.feasibility_tol)
        self._act = system.actuation
        self._hessian = np.diag(o.weights + o.continuity)
        self._chain = BackendChain(fallback_names(self.solver, fallback), n, nq)
        self._ls = LeastSquares(self._chain, o.priority, o.ls_weight)
        self._pre: FqPrecheck | None = None
        self._precheck_note = "off (precheck=False)"
        if precheck:
            self._pre = FqPrecheck(self._lower, self._upper, refresh_tol)
            self._precheck_note = "on"
        # the compiled kernels (numba: imported once an allocator exists) and their state,
        # split as pinocchio's model and data (hctctrl.allocation._tick_model)
        from hctctrl.allocation import _compiled, _tick
        from hctctrl.allocation._tick_model import TickModel, addresses, shared_arrays

        self._kernels: Any = _compiled  # helpers of the general path (numba dispatchers)
        self._tick_kernels: Any = _tick  # the kernels on (model, data)
        self._addresses = addresses
        d = o.weights + o.continuity
        self._fast = (isinstance(self._chain.primary, DualNewtonBackend)
                      and bool(np.all(d > 0.0)) and bool(np.all(np.isfinite(d))))
        self._max_iter = self._chain.primary.limits.max_iter or DUALNEWTON_MAX_ITER
        #: The tick's constants (rebuilt by set_available) and what it writes.
        self._model = TickModel.build(self._act, o, self._lower, self._upper, self._max_iter)
        self._data = self._model.create_data()
        # the model's -W f_ref (the general path's g), the data's J_a^T(q) (written by every
        # tick) and warm start: the arrays themselves
        self._neg_wf, self._jat, self._y = shared_arrays(self._model, self._data)
        #: The addresses of (model, data) that allocate() passes (kept current by set_available).
        self._pair = addresses(self._model, self._data)
        self._pre_version = -1
        self.f_prev = np.clip(o.f_ref, self._lower, self._upper)
        self.ticks = 0
        #: What allocate() needs for the compiled tick (a :class:`_FastTick` as a tuple), or None.
        self._fast_tick: tuple[Any, ...] | None = None
        self.warm_up()

    # option views (read-only arrays)
    weights = property(lambda self: self.options.weights, doc="Diagonal of W (n_a,).")
    f_ref = property(lambda self: self.options.f_ref, doc="Preferred command (n_a,) [N, N m].")
    continuity = property(lambda self: self.options.continuity, doc="Diagonal of R (n_a,).")
    rate_limit = property(lambda self: self.options.rate_limit, doc="Per-tick limit or None.")
    infeasible = property(lambda self: self.options.infeasible, doc="The infeasible mode.")
    priority = property(lambda self: self.options.priority, doc="Least-squares P (n_q,).")

    @property
    def priorities(self) -> dict[str, float]:
        """The least-squares priorities P by coordinate name (``{"x": 1.0, "pitch": 10.0, ...}``).

        For a request outside F_q the default mode minimises ``rho sum_i P_i
        e_i^2`` (plus the actuators' cost), ``e = f_q - J_a^T f_a``: the higher
        ``P_i``, the closer coordinate ``i`` is held, at the others' expense.
        Set them with ``Allocator(system, priority={"pitch": 1.0})``.
        """
        return dict(zip(self.system.coordinate_names, self.options.priority.tolist()))
    ls_weight = property(lambda self: self.options.ls_weight, doc="Least-squares rho.")
    feasibility_tol = property(lambda self: self.options.feasibility_tol,
                               doc="Relative residual accepted as exact.")
    use_precheck = property(lambda self: self._pre is not None, doc="Pre-check in use.")

    @property
    def f_prev(self) -> FloatArray:
        """The previous command (n_a,) [N, N m]: the continuity term and rate limits use it.

        Read-only; assigning stores a read-only copy (checked: shape, finite), so
        that the compiled kernels always see the same array type (no compilation
        inside a control loop).
        """
        return self._f_prev

    @f_prev.setter
    def f_prev(self, value: ArrayLike) -> None:
        arr = opt.vector("f_prev", value, self.n_a)  # a new array
        arr.setflags(write=False)
        self._f_prev = arr

    def warm_up(self) -> None:
        """Compile (or load from numba's disk cache) the tick's kernels now, not in the loop.

        Called by the constructor: two allocations of a feasible request at the
        default configuration through the general path (the first takes the
        numpy path, the second the compiled front), then two through the
        compiled tick and a call of the scale mode's face kernel, then the
        allocator forgets them (F_q, ``f_prev``, ``ticks``, the multipliers).
        The least-squares finish is loaded by its workspace.
        """
        q = np.array(self.system.default_configuration(), dtype=float)
        f_q = self.actuation_matrix(q) @ np.clip(self.f_ref, self._lower, self._upper)
        self._fast_tick = None  # allocate() takes the general path until it is bound
        fast = self._fast
        for _ in range(2):
            self.allocate(q, f_q)
        if fast:
            self._bind_fast_tick(q, f_q, PrecheckVerdict.CERTIFIED)
            for _ in range(2):
                self.allocate(q, f_q)
        self._y[:] = 0.0
        if self._pre is not None:  # the scale mode (any call may ask for it) runs on F_q's faces
            face.warm_up()
        if self._pre is not None and self._pre.off_reason.startswith("F_q too large"):
            # no F_q at all: every request goes to the QP (exact either way), and we say so
            self._precheck_note = (f"off: {self._pre.off_reason}; the QP decides every "
                                   "request (the scale mode falls back to least squares)")
            self._pre = None
        elif self._pre is not None:
            self._pre.set_bounds(self._lower, self._upper)
            self._pre.refreshes = 0
        if fast:  # a compiled-tick answer reports "certified", or "off" with no pre-check
            self._bind_fast_tick(q, f_q, PrecheckVerdict.CERTIFIED if self._pre is not None
                                 else PrecheckVerdict.OFF)
        self.reset()
        self.ticks = 0

    def _bind_fast_tick(self, q: FloatArray, f_q: FloatArray, verdict: PrecheckVerdict) -> None:
        """Set ``_fast_tick``: the compiled tick's direct entry, the pair, sizes, result fields.

        The entry point skips numba's dispatch, so ``allocate`` passes it only
        C-contiguous float64 arrays of the right shapes (as here, where the
        overload is compiled or loaded first).
        """
        tick, pair = self._tick_kernels.tick_at, self._pair
        args = (pair, q, f_q.copy(), self._f_prev, np.empty(self.n_a), np.empty(self.n_q))
        tick(*args)  # compile or load this overload
        self._y[:] = 0.0
        self._fast_tick = tuple(_FastTick(direct_entry(tick, *args), pair, self.n_a, self.n_q,
                                          self.solver, verdict, self._layout))

    def diagnostics(self) -> AllocatorDiagnostics:
        """Ticks, pre-check state and refreshes, backend chain."""
        pre = self._pre
        note = self._precheck_note
        if pre is not None and pre.flat:
            note = f"off for now: {pre.off_reason}"
        return AllocatorDiagnostics(self.ticks, note, 0 if pre is None else pre.refreshes,
                                    tuple(self._chain.names))

    # ------------------------------------------------------------- faults
    @property
    def available(self) -> np.ndarray:
        """Which actuators may be used (n_a,) bool; read-only copy."""
        out = self._available.copy()
        out.setflags(write=False)
        return out

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The box after faults, ``(lower, upper)`` (n_a,) each [N, N m]; read-only copies."""
        out = (self._lower.copy(), self._upper.copy())
        for a in out:
            a.setflags(write=False)
        return out

    def set_available(self, mask: MaskLike) -> None:
        """Mark actuators available (True) or failed (False) from now on.

        A failed thruster or joint is held at 0; a slack or cut cable is removed
        (its tension is 0, its minimum tension no longer applies). F_q and the
        QP follow at the next call. ``mask`` must be booleans (or 0/1), or a
        dict by name: ``set_available({"cable_1": False})`` fails cable_1 and
        leaves the others as they are.

        Parameters
        ----------
        mask : array_like or dict
            Booleans (or 0/1) in f_a order (n_a,): True = available; or
            ``{actuator name: bool}`` for the actuators that change.
        """
        m = opt.mask(mask, self.system.actuator_names, self._available)
        self._available = m
        self._lower = np.where(m, self._lower0, 0.0)
        self._upper = np.where(m, self._upper0, 0.0)
        if self._pre is not None:
            self._pre.set_bounds(self._lower, self._upper)
        # the one place the compiled tick learns of it: a new model for the new box
        self._model = self._model.build(self._act, self.options, self._lower, self._upper,
                                        self._max_iter)
        self._pair[:] = self._addresses(self._model, self._data)
        self.f_prev = np.clip(self.f_prev, self._lower, self._upper)

    def reset(self) -> None:
        """Forget the previous command (continuity and rate limits restart from f_ref)."""
        self.f_prev = np.clip(self.f_ref, self._lower, self._upper)

    def actuation_matrix(self, q: ArrayLike) -> np.ndarray:
        """J_a^T(q) in the tick data's buffer (overwritten by the next call or allocate()).

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        """
        self._act.fill(np.ascontiguousarray(q, dtype=float), self._jat)
        return self._jat

    def _box(self, rate: FloatArray | None) -> tuple[FloatArray, FloatArray]:
        if rate is None:
            return self._lower, self._upper
        lo = np.maximum(self._lower, self.f_prev - rate)
        hi = np.minimum(self._upper, self.f_prev + rate)
        return lo, np.maximum(lo, hi)

    def problem(self, q: ArrayLike, f_q: ArrayLike) -> AllocationProblem:
        """The exact QP the next :meth:`allocate` would solve (copies, for inspection).

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        f_q : array_like
            Desired generalized force (n_q,) [N, N m].
        """
        qq, fq = opt.vector("q", q, self.n_q), opt.vector("f_q", f_q, self.n_q)
        jat = self.actuation_matrix(qq).copy()
        lo, hi = self._box(self.rate_limit)
        g = -(self.weights * self.f_ref + self.continuity * self.f_prev)
        return AllocationProblem(self._hessian.copy(), g, jat, fq, lo.copy(), hi.copy())

    def least_squares_problem(self, q: ArrayLike, f_q: ArrayLike) -> AllocationProblem:
        """The least-squares mode's QP for the next call (box only, no equality rows).

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        f_q : array_like
            Desired generalized force (n_q,) [N, N m].
        """
        p = self.problem(q, f_q)
        h, g = least_squares_qp(p.H, p.g, p.A, p.b, self._ls.rho_p)
        return AllocationProblem(h, g, np.zeros((0, self.n_a)), np.zeros(0), p.lower, p.upper)

    def allocate(self, q: ArrayLike, f_q: ArrayLike, **overrides: Any) -> AllocationResult:
        """The tick: see :meth:`hctctrl.allocation.Allocator.allocate`.

        Parameters
        ----------
        q : array_like
            Configuration (n_q,) [m, rad].
        f_q : array_like
            Desired generalized force (n_q,) [N, N m].
        **overrides
            Per-call settings: ``weights``, ``f_ref``, ``continuity``, ``rate_limit``,
            ``infeasible``, ``f_prev``.
        """
        raise NotImplementedError
