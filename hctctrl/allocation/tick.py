"""The allocator's compiled tick for a user's own numba-compiled control loop.

:meth:`hctctrl.allocation.Allocator.compiled_tick` returns a
:class:`CompiledTick`: the numba function that :meth:`~hctctrl.allocation.Allocator.allocate`
calls first (the same for every allocator: :func:`kernel`), the allocator's
:class:`~hctctrl.allocation._tick_model.TickModel` (the constants: actuation,
cost, box after faults, rate limit, tolerance) and a
:class:`~hctctrl.allocation._tick_model.TickData` of its own (J_a^T, the
linear term, the warm-start multipliers, the solver's scratch and
diagnostics), after pinocchio's ``model`` / ``model.createData()``. The call
is ``tick(model, data, q, f_q, f_prev, f_a, achieved) -> (code,
iterations)``. From compiled code::

    from hctctrl.allocation import tick

    TICK = tick.kernel()         # a module global: numba compiles it in, and caches

    @numba.njit(cache=True)
    def control_loop(model, data, qs, f_qs, f_prev, f_a, achieved):
        for i in range(qs.shape[0]):
            code, iterations = TICK(model, data, qs[i], f_qs[i], f_prev, f_a, achieved)
            if code != tick.OPTIMAL:
                ...              # INFEASIBLE or FAILED: f_a holds f_prev clipped to the box
            f_prev[:] = f_a      # the next tick's continuity term and rate limit

    ct = alloc.compiled_tick()
    f_prev, f_a, achieved = ct.buffers()
    control_loop(ct.model, ct.data, qs, f_qs, f_prev, f_a, achieved)

(Passing the function as an argument works too, but numba then neither
caches the loop nor avoids recompiling the tick into it: tens of seconds.)
``compiled_tick(warm_start=True)`` gives a copy of the allocator's own data
(its multipliers included): the loop then continues the allocator's
``allocate()`` answers bit for bit. Several data for one model are independent
ticks (one per thread, say): :meth:`CompiledTick.new_data`. Without an
allocator, the pair is built as pinocchio builds its own::

    from hctctrl.allocation._tick_model import TickModel

    model = TickModel.build(system.actuation, alloc.options, lower, upper, max_iter=50)
    data = model.create_data()   # model.createData()

Fields are named (``model.lower``, ``data.jat``, ``data.y``, ``data.info``;
the class docstrings list them), in compiled code and, read-only, from Python.

No Python runs between ticks; no validation either (a non-finite ``q`` or
``f_q`` returns :data:`BAD_INPUT`). The tick solves the allocator's exact QP
(weights, ``f_ref``, continuity, rate limits and faults as they were when
``compiled_tick()`` was called: :meth:`~hctctrl.allocation.Allocator.set_available`
builds a new model, the old one is unchanged) with the dual Newton solver and
answers :data:`OPTIMAL` only with a KKT-certified optimum that reproduces
``f_q`` within the allocator's feasibility tolerance. It has no infeasible
mode: an infeasible request returns :data:`INFEASIBLE` (a Farkas
certificate), and the caller decides (hold the clipped previous command, as
``f_a`` then holds, or call :meth:`~hctctrl.allocation.Allocator.allocate`
for least squares).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from hctctrl._validation import FloatArray

#: Codes returned by the compiled tick.
OPTIMAL, BAD_INPUT, ZERO_CABLE, INFEASIBLE, FAILED = 0, 1, 2, 3, 4
#: Their meaning, by code.
CODE_NAMES = {OPTIMAL: "optimal", BAD_INPUT: "q or f_q not finite",
              ZERO_CABLE: "a cable has zero length", INFEASIBLE: "infeasible (Farkas)",
              FAILED: "not certified"}


def direct_entry(dispatcher: Any, *args: Any) -> Callable[..., Any]:
    """The compiled overload of ``dispatcher`` for the types of ``args``, callable without dispatch.

    numba's dispatcher types every argument on every call before it calls
    the compiled code; the overload's own entry point
    only unboxes them. It does **not** check the arguments' types: it must only
    be called with arrays of exactly the types of ``args`` (dtype, number of
    dimensions, C-contiguous), which the caller guarantees. ``args`` must
    already have been passed to ``dispatcher`` once (it compiled or loaded that
    overload); when numba does not expose it (another numba version), the
    dispatcher itself is returned.

    Parameters
    ----------
    dispatcher : numba dispatcher
        A ``numba.njit`` function.
    *args
        Arguments of a call already made.

    Returns
    -------
    callable
        The overload's entry point, or ``dispatcher``.
    """
    import numba  # lazy: numba only when asked for

    key = tuple(numba.typeof(a) for a in args)
    compiled = getattr(dispatcher, "overloads", {}).get(key)
    entry = getattr(compiled, "entry_point", None)
    return dispatcher if entry is None else cast(Callable[..., Any], entry)


def kernel() -> Callable[..., Any]:
    """The compiled tick, a numba dispatcher (imports numba; compiled on first use, cached).

    ``kernel()(model, data, q, f_q, f_prev, f_a, achieved) -> (code, iterations)``;
    see :class:`CompiledTick`.
    """
    from hctctrl.allocation import _tick  # lazy: numba only when asked for

    return _tick.tick


@dataclass(frozen=True, eq=False)
class CompiledTick:
    """The compiled tick of one allocator, its model and a data of its own.

    Attributes
    ----------
    function : numba dispatcher
        ``function(model, data, q, f_q, f_prev, f_a, achieved) -> (code,
        iterations)``; reads ``q``, ``f_q`` (n_q,) [m, rad; N, N m] and
        ``f_prev`` (n_a,), writes ``f_a`` (n_a,) [N, N, N m] and ``achieved
        = J_a^T(q) f_a`` (n_q,). All float64, contiguous. ``code`` is one of
        :data:`OPTIMAL`, :data:`BAD_INPUT`, :data:`ZERO_CABLE` (nothing
        written for these two), :data:`INFEASIBLE`, :data:`FAILED`.
    model : TickModel
        The allocator's constants when the tick was made (never written; a
        later fault builds the allocator a new one).
    data : TickData
        What the tick writes (J_a^T, the warm-start multipliers, scratch),
        independent of the allocator's. Pass it to every call; do not edit it.
    n_a, n_q : int
        Actuators and generalized coordinates.
    f_prev : numpy.ndarray
        The allocator's previous command when the tick was made (n_a,).
    """

    function: Callable[..., Any]
    model: Any
    data: Any
    n_a: int
    n_q: int
    f_prev: FloatArray

    def buffers(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """New ``(f_prev, f_a, achieved)`` arrays for a loop (``f_prev``: a copy of the field)."""
        return self.f_prev.copy(), np.empty(self.n_a), np.empty(self.n_q)

    def new_data(self) -> Any:
        """Another ``TickData`` for :attr:`model` (a cold start: zero multipliers)."""
        return self.model.create_data()

    def __call__(self, q: FloatArray, f_q: FloatArray, f_prev: FloatArray, f_a: FloatArray,
                 achieved: FloatArray) -> tuple[int, int]:
        """Call the tick from Python on :attr:`data` (tests; a numba loop calls :attr:`function`).

        Parameters
        ----------
        q : numpy.ndarray
            Configuration (n_q,) [m, rad].
        f_q : numpy.ndarray
            Desired generalized force (n_q,) [N, N m].
        f_prev : numpy.ndarray
            Previous command (n_a,) [N, N m].
        f_a : numpy.ndarray
            Output: the command (n_a,) [N, N m].
        achieved : numpy.ndarray
            Output: ``J_a^T(q) f_a`` (n_q,) [N, N m].
        """
        code, iterations = self.function(self.model, self.data, q, f_q, f_prev, f_a, achieved)
        return int(code), int(iterations)
