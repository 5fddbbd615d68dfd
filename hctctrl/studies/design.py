"""Design search: the variables of a study that maximise the worst-case alpha_M along the task.

The objective of a design (the model with the study's variables set, see
:mod:`hctctrl.studies.design_study`) is the one the closed loop lives with on
the simulator's circular task: the end-effector goes once around the circle
while the vehicle alone translates (:func:`hctctrl.capability.paths.vehicle_circle_path`),
attitude and arm held at one posture. For every posture of the study's grid
(pitch x joint angles, collision-free at the start) :func:`capability_batch`
gives alpha_min, alpha_max along s (eq. 18) at every point of the path; the
posture is *valid* where, at every point, the system hovers (``0`` in F_e:
``alpha_min <= 0 <= alpha_max``, since 0 is on the line ``alpha s``) and the
task force fits (``alpha_min <= F <= alpha_max``). The design's objective is
the largest, over its valid postures, of the smallest alpha_max along the
path [N] (-inf when no posture is valid).

The search is a grid over the variables (the product of each one's values),
then ``refine`` rounds of the same grid in a box around the best design so
far, shrunk by ``shrink`` each round; the base model's own values are
evaluated first, so the best is never worse than the base. Each design is a
task of the engine (:mod:`hctctrl.studies.engine`).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.exceptions import CapabilityError, HCTError, ModelError
from hctctrl.model.description import SystemDescription
from hctctrl.model.system import HCTSystem
from hctctrl.studies.design_study import DesignStudy

#: Configurations per call of the batch (as the workspace's chunks: cache-sized temporaries).
_SLICE = 2048


@dataclass(frozen=True)
class TaskPostures:
    """The path configurations of every posture of the grid (design independent).

    Attributes
    ----------
    q : numpy.ndarray
        (n_postures, n_points, n_q) configurations [m, rad].
    postures : numpy.ndarray
        (n_postures, 1 + n_m) pitch and joint angles [rad].
    clear : numpy.ndarray
        (n_postures,) bool: no link collides at the path start (planar check;
        True for spatial models, which have no collision model).
    angle : numpy.ndarray
        (n_points,) circle parameter [rad].
    """

    q: FloatArray
    postures: FloatArray
    clear: np.ndarray
    angle: FloatArray


def _joint_values(system: HCTSystem, values: FloatArray) -> list[list[float]]:
    """The study's joint angles [rad] each joint can take: those within its posture range.

    The range is the joint's limits a margin inside
    (:meth:`hctctrl.HCTSystem.posture_range`); a joint whose range holds
    none of the values gets the value clipped into it; without limits every
    joint gets all ``values``.
    """
    span = float(np.max(np.abs(values))) if len(values) else 0.0
    lower, upper = system.posture_range(span)
    out = []
    for lo, hi in zip(lower, upper):
        inside = [float(v) for v in values if lo <= v <= hi]
        out.append(inside or [float(np.clip(values[0], lo, hi))])
    return out


def task_postures(study: DesignStudy) -> TaskPostures:
    """The posture grid and its circle paths for the study's base model.

    The variables change cables and thrusters only, not the kinematics, so the
    configurations are the same for every design. Joint angles outside a
    joint's position limits are left out of the grid.

    Parameters
    ----------
    study : DesignStudy
        The design study.
    """
    from hctctrl.capability.paths import posture, vehicle_circle_path
    from hctctrl.model.collision import check_collisions

    system = HCTSystem(study.base)
    base = system.default_configuration().copy()
    if study.start is not None:
        base[0] = study.start[0]
        base[1 if system.planar else 2] = study.start[1]
    grid = list(itertools.product(study.pitch, *_joint_values(system, study.joints)))
    qs, clear = [], []
    angle = np.zeros(0)
    for combo in grid:
        q0 = posture(system, pitch=combo[0], arm=combo[1:], base=base)
        path = vehicle_circle_path(system, q0, study.radius, study.points)
        qs.append(path.q)
        angle = path.angle
        clear.append(check_collisions(system, q0).free if system.planar else True)
    return TaskPostures(np.stack(qs), np.array(grid, dtype=float), np.array(clear), angle)


@dataclass(frozen=True)
class DesignArgs:
    """What every design task needs (scattered to the workers once)."""

    study: DesignStudy
    task: TaskPostures


@dataclass(frozen=True)
class DesignChunk:
    """Designs ``values`` (d, n_variables) with their row numbers in the result table."""

    rows: tuple[int, ...]
    values: FloatArray


@dataclass(frozen=True)
class PostureTable:
    """alpha_min, alpha_max (n_postures, n_points) of one design and its valid postures."""

    alpha_min: FloatArray
    alpha_max: FloatArray
    valid: np.ndarray


def posture_table(system: HCTSystem, study: DesignStudy, task: TaskPostures) -> PostureTable:
    """The alpha range along the path for every posture of the grid; the valid postures.

    Valid: collision-free at the start, and at every point of the path
    ``alpha_min <= 0 <= alpha_max`` (hovers) and ``alpha_min <= force <=
    alpha_max`` (the task fits).

    Parameters
    ----------
    system : HCTSystem
        The system.
    study : DesignStudy
        The design study.
    task : TaskPostures
        The task's path and posture grid.
    """
    from hctctrl.capability.batch import capability_batch

    n_post, n_pts, n_q = task.q.shape
    flat = task.q.reshape(-1, n_q)
    amin = np.empty(flat.shape[0])
    amax = np.empty(flat.shape[0])
    for a in range(0, flat.shape[0], _SLICE):
        cap = capability_batch(system, flat[a:a + _SLICE], study.direction)
        amin[a:a + _SLICE], amax[a:a + _SLICE] = cap.alpha_min, cap.alpha_max
    a_lo, a_hi = amin.reshape(n_post, n_pts), amax.reshape(n_post, n_pts)
    lo, hi = min(0.0, study.force), max(0.0, study.force)
    with np.errstate(invalid="ignore"):
        ok = (a_lo <= lo) & (a_hi >= hi)  # False where F_e misses the line (nan)
    return PostureTable(a_lo, a_hi, task.clear & ok.all(axis=1))


@dataclass(frozen=True)
class DesignValue:
    """The objective of one design.

    Attributes
    ----------
    objective : float
        Worst-case alpha_max along the path at the best valid posture [N];
        -inf when no posture is valid or the design is not a valid model.
    posture : int
        Index of that posture in :attr:`TaskPostures.postures` (-1: none).
    worst_point : int
        Index of the path point where alpha_max is smallest (-1: none).
    valid_postures : int
        How many postures of the grid are valid.
    status : str
        ``ok``, ``no valid posture`` or ``invalid model: <reason>``.
    """

    objective: float
    posture: int
    worst_point: int
    valid_postures: int
    status: str


def design_value(system: HCTSystem, study: DesignStudy, task: TaskPostures) -> DesignValue:
    """The objective of a built design (module notes).

    Parameters
    ----------
    system : HCTSystem
        The system.
    study : DesignStudy
        The design study.
    task : TaskPostures
        The task's path and posture grid.
    """
    table = posture_table(system, study, task)
    if not table.valid.any():
        return DesignValue(-math.inf, -1, -1, 0, "no valid posture")
    worst = np.where(table.valid, table.alpha_max.min(axis=1), -np.inf)
    best = int(np.argmax(worst))
    return DesignValue(float(worst[best]), best, int(np.argmin(table.alpha_max[best])),
                       int(table.valid.sum()), "ok")


def evaluate_designs(chunk: DesignChunk, args: DesignArgs) -> list[DesignValue]:
    """The objective of every design of a chunk (an engine task).

    Parameters
    ----------
    chunk : DesignChunk
        The chunk.
    args : DesignArgs
        Shared arguments of the study.
    """
    out = []
    for values in chunk.values:
        try:
            system = HCTSystem(args.study.apply(values))
            out.append(design_value(system, args.study, args.task))
        except (ModelError, CapabilityError) as exc:
            out.append(DesignValue(-math.inf, -1, -1, 0, f"invalid model: {exc}"))
    return out


def _grid(study: DesignStudy, lower: FloatArray, upper: FloatArray) -> FloatArray:
    axes = [np.linspace(lo, hi, v.steps) for v, lo, hi in zip(study.variables, lower, upper)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


@dataclass(frozen=True)
class DesignResult:
    """A finished design search.

    Attributes
    ----------
    values : numpy.ndarray
        (N, n_variables) every design evaluated, in order [units of the variables].
    round : numpy.ndarray
        (N,) int: -1 for the base model's values, else the grid round (0, 1, ...).
    evaluations : tuple of DesignValue
        One per row.
    best : int
        Row of the best design (the first of equals).
    base : int
        Row of the base model (-1 when its values are not on the study's parametrisation).
    task : TaskPostures
    summary : dict
        What ``design.json`` holds.
    """

    values: FloatArray
    round: np.ndarray
    evaluations: tuple[DesignValue, ...]
    best: int
    base: int
    task: TaskPostures
    summary: dict[str, Any]

    @property
    def objective(self) -> FloatArray:
        """(N,) objective of every design [N]."""
        return np.array([e.objective for e in self.evaluations])

    def best_description(self, study: DesignStudy) -> SystemDescription:
        """The best design as a description whose default configuration is its posture.

        Parameters
        ----------
        study : DesignStudy
            The study that was run.
        """
        import dataclasses

        desc = study.apply(self.values[self.best])
        ev = self.evaluations[self.best]
        q0 = self.task.q[ev.posture, 0] if ev.posture >= 0 else None
        names = ", ".join(f"{v.name} = {x:.6g}" for v, x in
                          zip(study.variables, self.values[self.best]))
        notes = (f"Best design of the study {study.name!r} ({study.source}) on {desc.name}: "
                 f"{names}; worst-case alpha_M along the task path {ev.objective:.1f} N"
                 + (f" (base model: {self.evaluations[self.base].objective:.1f} N)"
                    if self.base >= 0 else "") + ". Default configuration: the posture of the "
                 "study at the path start.\n" + study.base.notes)
        return dataclasses.replace(
            desc, name=f"{desc.name}_{study.name}", notes=notes,
            default_configuration=None if q0 is None else tuple(float(x) for x in q0))


def run_design(
    study: DesignStudy, scheduler: str = "local", workers: int | None = None,
    on_round: Callable[[int | None, int], Any] | None = None,
) -> DesignResult:
    """Evaluate the base design and the grid rounds of ``study`` on the engine.

    Parameters
    ----------
    study : DesignStudy
    scheduler : str
        ``local``, ``processes``, ``synchronous`` or a scheduler address.
    workers : int, optional
        Workers of a local cluster (default: the number of cores).
    on_round : callable, optional
        ``on_round(round, n_designs)`` before each round, and ``on_round(None, 1)``
        after each design (e.g. a progress bar).

    Returns
    -------
    DesignResult
    """
    from hctctrl.studies.engine import client_for, map_chunks

    t0 = time.perf_counter()
    task = task_postures(study)
    if not task.clear.any():
        raise HCTError(f"study {study.name!r}: every posture of the grid collides at the path "
                       "start; widen [posture] pitch/joints")
    args = DesignArgs(study, task)
    rows: list[FloatArray] = []
    rounds: list[int] = []
    evals: list[DesignValue] = []
    base_values = study.base_values()
    lo = np.array([v.lower for v in study.variables])
    hi = np.array([v.upper for v in study.variables])
    t_setup = time.perf_counter() - t0
    with client_for(scheduler, workers) as client:
        t1 = time.perf_counter()

        def evaluate(designs: FloatArray, label: int) -> None:
            start = len(rows)
            rows.extend(designs)
            rounds.extend([label] * designs.shape[0])
            evals.extend([DesignValue(-math.inf, -1, -1, 0, "not run")] * designs.shape[0])
            if on_round is not None:
                on_round(label, designs.shape[0])
            chunks = [DesignChunk((start + i,), designs[i:i + 1]) for i in range(designs.shape[0])]

            def done(i: int, values: list[DesignValue]) -> None:
                for row, v in zip(chunks[i].rows, values):
                    evals[row] = v
                if on_round is not None:
                    on_round(None, len(values))

            map_chunks(client, evaluate_designs, chunks, args, done=done)

        if base_values is not None:
            evaluate(base_values[None, :], -1)
        box_lo, box_hi = lo.copy(), hi.copy()
        for r in range(study.refine + 1):
            if r:
                centre = np.array(rows[int(np.argmax([e.objective for e in evals]))])
                half = 0.5 * (box_hi - box_lo) * study.shrink
                box_lo, box_hi = np.maximum(lo, centre - half), np.minimum(hi, centre + half)
            designs = _grid(study, box_lo, box_hi)
            seen = {tuple(x) for x in rows}
            designs = np.array([d for d in designs if tuple(d) not in seen]).reshape(
                -1, lo.size)
            if designs.shape[0]:
                evaluate(designs, r)
        t_map = time.perf_counter() - t1
    objective = np.array([e.objective for e in evals])
    best = int(np.argmax(objective))
    base_row = 0 if base_values is not None else -1
    values = np.array(rows)
    result = DesignResult(values, np.array(rounds), tuple(evals), best, base_row, task, {})
    result.summary.update(_summary(study, result, scheduler, workers, t_setup, t_map))
    return result


def _design_entry(study: DesignStudy, result: DesignResult, row: int) -> dict[str, Any]:
    ev = result.evaluations[row]
    post = result.task.postures[ev.posture] if ev.posture >= 0 else None
    return {
        "row": row,
        "values": {v.name: float(x) for v, x in zip(study.variables, result.values[row])},
        "worst_case_alpha_max_N": ev.objective if math.isfinite(ev.objective) else None,
        "status": ev.status,
        "valid_postures": ev.valid_postures,
        "posture": None if post is None else {"pitch_rad": float(post[0]),
                                              "joints_rad": post[1:].tolist()},
        "worst_point_angle_deg": (float(np.degrees(result.task.angle[ev.worst_point]))
                                  if ev.worst_point >= 0 else None),
    }


def _summary(study: DesignStudy, result: DesignResult, scheduler: str, workers: int | None,
             t_setup: float, t_map: float) -> dict[str, Any]:
    obj = result.objective
    return {
        "study": study.name,
        "source": study.source,
        "model": study.base.name,
        "objective": "largest over valid postures of the smallest alpha_max along the path [N]",
        "task": {"radius_m": study.radius, "points": study.points,
                 "direction": study.direction.tolist(), "force_N": study.force,
                 "start": None if study.start is None else list(study.start)},
        "postures": int(result.task.postures.shape[0]),
        "postures_collision_free": int(result.task.clear.sum()),
        "variables": [{"name": v.name, "lower": v.lower, "upper": v.upper, "steps": v.steps,
                       "targets": [t.text for t in v.targets]} for v in study.variables],
        "designs_evaluated": int(obj.size),
        "designs_with_a_valid_posture": int(np.isfinite(obj).sum()),
        "configurations_evaluated": int(obj.size * result.task.q.shape[0]
                                        * result.task.q.shape[1]),
        "base": None if result.base < 0 else _design_entry(study, result, result.base),
        "best": _design_entry(study, result, result.best),
        "improvement_N": (float(obj[result.best] - obj[result.base])
                          if result.base >= 0 and np.isfinite(obj[result.base]) else None),
        "engine": {"scheduler": scheduler, "workers": workers, "setup_s": t_setup,
                   "search_s": t_map},
    }
