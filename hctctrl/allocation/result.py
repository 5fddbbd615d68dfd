"""The result of one allocation: commands, what happened, and diagnostics."""

from __future__ import annotations

from dataclasses import dataclass, fields
from enum import Enum
from typing import TYPE_CHECKING, Any, NamedTuple, cast

import numpy as np

from hctctrl._validation import FloatArray

if TYPE_CHECKING:
    from hctctrl.model.system import HCTSystem


class AllocationStatus(Enum):
    """What the allocator did with a request."""

    #: Feasible request; the QP optimum reproduces f_q exactly.
    OPTIMAL = "optimal"
    #: Feasible request solved by a fallback backend after the chosen one failed.
    FALLBACK = "fallback"
    #: Infeasible request: weighted least-squares approximation of f_q.
    LEAST_SQUARES = "least_squares"
    #: Infeasible request: lambda * f_q allocated, lambda < 1 the largest feasible scale.
    SCALED = "scaled"
    #: A baseline's command with actuators saturated does not reproduce f_q (pseudo-inverses).
    SATURATED = "saturated"
    #: Every solver failed: the previous (or preferred) command clipped to the bounds.
    HOLD = "hold"


class ResultLayout(NamedTuple):
    """What the entries of a result's arrays are: one per allocator, shared by its results.

    Attributes
    ----------
    thrusters, cables, joints : slice
        Where each kind of actuator sits in ``f_a``.
    actuator_names : tuple of str
        (n_a,) thrusters, cables, joints.
    coordinate_names, coordinate_units : tuple of str
        (n_q,) the generalized coordinates of ``f_q`` and their force units.
    feasibility_tol : float
        Relative residual the allocator accepts as exact (what :attr:`AllocationResult.given_up`
        counts as achieved).
    """

    thrusters: slice
    cables: slice
    joints: slice
    actuator_names: tuple[str, ...]
    coordinate_names: tuple[str, ...]
    coordinate_units: tuple[str, ...]
    feasibility_tol: float

    @classmethod
    def of(cls, system: HCTSystem, feasibility_tol: float) -> ResultLayout:
        """The layout of ``system``'s results.

        Parameters
        ----------
        system : HCTSystem
            The system.
        feasibility_tol : float
            Relative equality residual accepted as exact.
        """
        return cls(system.thrusters, system.cables, system.joints, system.actuator_names,
                   system.coordinate_names, system.coordinate_units, float(feasibility_tol))


@dataclass(frozen=True, eq=False, slots=True)
class AllocationResult:
    """Actuator commands for one request, with diagnostics. Never ``None``, never NaN.

    ``f_a`` is ordered thrusters, cables, joints (eq. 7) and is always inside the
    bounds (the solver output is clipped to the box; the residual is computed
    after clipping). Use :attr:`thrust`, :attr:`tension`, :attr:`torque` rather
    than slicing by hand.

    Attributes
    ----------
    f_a : numpy.ndarray
        (n_a,) commands [N, N, N m]; read-only.
    status : AllocationStatus
    feasible : bool
        Whether the *request* lies in F_q (it could be produced exactly).
    f_q : numpy.ndarray
        The request (n_q,) [N, N m].
    achieved : numpy.ndarray
        ``J_a^T(q) f_a`` (n_q,) [N, N m].
    scale : float
        lambda of the direction-preserving mode; 1.0 otherwise.
    solver : str
        Backend that produced ``f_a`` (``"none"`` for HOLD; ``"face"`` when the
        scale mode's command is the only one on F_q's face, a linear solve).
    iterations : int
        Solver iterations (-1 where the backend does not say).
    solve_time : float
        Wall time of the whole ``allocate`` call [s].
    precheck : str
        F_q pre-check verdict, a :class:`~hctctrl.allocation.PrecheckVerdict`
        (a ``str`` enum) from the allocator: ``"inside"``, ``"outside"``,
        ``"band"`` (the QP decided) or ``"off"``.
    violated : numpy.ndarray
        Indices of the F_q facets the request violates (when known).
    violation : numpy.ndarray
        How much each is violated [N, N m] (unit normals).
    note : str
        Why a fallback or mode change happened, and for an approximate command
        what it gave up (the coordinates not achieved, by how much, and the
        priorities that decided it); empty when all went to plan.
    """

    f_a: FloatArray
    status: AllocationStatus
    feasible: bool
    f_q: FloatArray
    achieved: FloatArray
    scale: float
    solver: str
    iterations: int
    solve_time: float
    precheck: str  # a PrecheckVerdict (a str enum) from the allocator
    violated: np.ndarray
    violation: FloatArray
    note: str
    _layout: ResultLayout

    @classmethod
    def build(cls, f_a: FloatArray, status: AllocationStatus, feasible: bool, f_q: FloatArray,
              achieved: FloatArray, scale: float, solver: str, iterations: int,
              solve_time: float, precheck: str, violated: np.ndarray, violation: FloatArray,
              note: str, layout: ResultLayout) -> AllocationResult:
        """Build without the frozen ``__init__``'s per-field ``object.__setattr__`` (hot path).

        Arguments in field order, unchecked (the allocator's tick uses it). The
        fields are set on a mutable twin with the same slots, whose class is then
        switched to :class:`AllocationResult` (several times faster than the
        frozen ``__init__``): the instance is as frozen as any other.

        Parameters
        ----------
        f_a : FloatArray
            Actuator commands (n_a,) [N, N m]: thrusters, cables, joints.
        status : AllocationStatus
            How the call ended.
        feasible : bool
            Whether the request was met exactly.
        f_q : FloatArray
            Desired generalized force (n_q,) [N, N m].
        achieved : FloatArray
            ``J_a^T f_a`` (n_q,) [N, N m].
        scale : float
            Share of the request produced (1: all of it).
        solver : str
            Name of the QP backend that answered.
        iterations : int
            Solver iterations.
        solve_time : float
            Time of the call [s].
        precheck : str
            The F_q pre-check's verdict.
        violated : numpy.ndarray
            Indices of the violated F_q facets.
        violation : FloatArray
            By how much each is violated [N, N m].
        note : str
            What happened, in words (empty: nothing to say).
        layout : ResultLayout
            What the entries of the arrays are (:meth:`ResultLayout.of`).
        """
        obj: Any = object.__new__(_MutableResult)
        obj.f_a = f_a
        obj.status = status
        obj.feasible = feasible
        obj.f_q = f_q
        obj.achieved = achieved
        obj.scale = scale
        obj.solver = solver
        obj.iterations = iterations
        obj.solve_time = solve_time
        obj.precheck = precheck
        obj.violated = violated
        obj.violation = violation
        obj.note = note
        obj._layout = layout
        obj.__class__ = cls
        return cast(AllocationResult, obj)

    @property
    def thrust(self) -> FloatArray:
        """Thruster forces [N]."""
        return self.f_a[self._layout.thrusters]

    @property
    def tension(self) -> FloatArray:
        """Cable tensions [N]."""
        return self.f_a[self._layout.cables]

    @property
    def torque(self) -> FloatArray:
        """Joint torques [N m]."""
        return self.f_a[self._layout.joints]

    @property
    def shortfall(self) -> FloatArray:
        """``f_q - J_a^T f_a`` [N, N m]: what was asked and not delivered."""
        return self.f_q - self.achieved

    @property
    def residual(self) -> float:
        """Largest absolute entry of the shortfall [N or N m]."""
        return float(np.max(np.abs(self.f_q - self.achieved)))

    @property
    def commands(self) -> dict[str, float]:
        """``f_a`` by actuator name, e.g. ``{"thruster_1": 12.0, ..., "cable_1": 240.5}``."""
        return dict(zip(self._layout.actuator_names, self.f_a.tolist()))

    @property
    def shortfall_by_coordinate(self) -> dict[str, float]:
        """:attr:`shortfall` by coordinate name (``"x"``, ``"z"``, ``"pitch"``, joints)."""
        return dict(zip(self._layout.coordinate_names, self.shortfall.tolist()))

    @property
    def given_up(self) -> dict[str, float]:
        """The coordinates not achieved: shortfall ``f_q - J_a^T f_a`` [N or N m] by name.

        Only entries above the allocator's feasibility tolerance
        (``feasibility_tol * max(1, |f_q|)``); empty for an exact command.
        """
        e = self.shortfall
        tol = self._layout.feasibility_tol * max(1.0, float(np.linalg.norm(self.f_q)))
        return {n: float(v) for n, v in zip(self._layout.coordinate_names, e) if abs(v) > tol}


@dataclass(frozen=True, eq=False)
class BatchAllocationResult:
    """The results of :meth:`Allocator.allocate_many`, row by row (N requests).

    Attributes
    ----------
    f_a : numpy.ndarray
        (N, n_a) commands [N, N, N m], thrusters, cables, joints; read-only.
    f_q : numpy.ndarray
        (N, n_q) the requests (a copy) [N, N m].
    achieved : numpy.ndarray
        (N, n_q) ``J_a^T(q_i) f_a[i]`` [N, N m].
    status : tuple of AllocationStatus
        Per row, as :attr:`AllocationResult.status`.
    feasible : numpy.ndarray
        (N,) bool, as :attr:`AllocationResult.feasible`.
    iterations : numpy.ndarray
        (N,) solver iterations.
    compiled : numpy.ndarray
        (N,) bool: the row was done by the compiled tick (else by the general path).
    notes : tuple of str
        Per row, as :attr:`AllocationResult.note`.
    solve_time : float
        Wall time of the whole call [s].
    """

    f_a: FloatArray
    f_q: FloatArray
    achieved: FloatArray
    status: tuple[AllocationStatus, ...]
    feasible: np.ndarray
    iterations: np.ndarray
    compiled: np.ndarray
    notes: tuple[str, ...]
    solve_time: float

    @property
    def rate(self) -> float:
        """Allocations per second of wall time [1/s]."""
        return self.f_a.shape[0] / self.solve_time if self.solve_time > 0.0 else float("inf")


@dataclass(frozen=True)
class AllocatorDiagnostics:
    """What an allocator has done so far (see :meth:`Allocator.diagnostics`).

    Attributes
    ----------
    ticks : int
        ``allocate`` calls since construction (the warm-up not counted).
    precheck : str
        ``"on"``, or why the F_q pre-check is off (``precheck=False``; F_q too
        large to build, then the allocator runs without it; F_q flat after a
        fault).
    precheck_refreshes : int
        F_q recomputations so far.
    backends : tuple of str
        The backend chain, chosen one first.
    """

    ticks: int
    precheck: str
    precheck_refreshes: int
    backends: tuple[str, ...]


class _MutableResult:
    """Same slots as :class:`AllocationResult`, not frozen (used by ``build`` only)."""

    __slots__ = tuple(f.name for f in fields(AllocationResult))

