"""Wrench-feasible workspace maps: the capability over a grid of vehicle poses and arm postures.

The grid is the product of the vehicle's position along the span (x), its
depth (z, positive down), its pitch and the arm's joint angles (each joint on
its own axis, or fixed at the system's default posture). At every
configuration (static equilibrium) :func:`hctctrl.capability.batch.capability_batch`
gives alpha_min, alpha_max along ``s`` (eq. 18) and the margin of the task
force ``task * s``; the task *fits* where that margin is >= 0
(``alpha_min <= task <= alpha_max``). The same grid is evaluated on the
cable-free system (eq. 9) for comparison.

The grid is cut into chunks of whole (x, depth) rows; each chunk is one task
of the engine (:mod:`hctctrl.studies.engine`) and one Parquet file. A worker
rebuilds the system from its TOML text once (:func:`_cached_system`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import FloatArray
from hctctrl.exceptions import HCTError
from hctctrl.model.system import HCTSystem

#: Axis names of a grid spec, in the order of the grid.
AXES = ("x", "depth", "pitch", "arm")

#: Largest chunk [configurations] (a chunk holds whole (x, depth) cells). A chunk of 8192 is
#: about 40 ms of CPU in the worker (both systems, nogil compiled calls) and Dask costs a few ms
#: of CPU per chunk besides (client, scheduler, worker event loop; 3-5 ms with threads on a
#: shared machine), which with 2 workers on 2 cores competes with the chunks. On the map of
#: 1,031,632 configurations an idle-machine run scaled 1.87x / 1.71x
#: (threads / processes) with chunks of 32768 against 1.74x / 1.68x with 8192. A chunk of
#: 32768 configurations holds about 3 MB of result columns and some 10 MB of temporaries.
CHUNK_TARGET = 32768

#: Chunks per worker at least, so the map does not end on a long chunk running alone while
#: the other workers idle (the default map of 119,952 configurations: 8 chunks of about 72 ms
#: with 2 workers, not the 4 that CHUNK_TARGET alone gives). Equal chunks in a multiple of the
#: workers leave no tail unless the workers' speeds differ; each task costs Dask about 3-5 ms
#: of CPU and of latency between a worker's chunks (threads), while a chunk's own CPU
#: hardly depends on its size (the default map in 4 to 32 chunks: 0.573-0.596 s).
CHUNKS_PER_WORKER = 4


class GridError(HCTError, ValueError):
    """A bad ``--grid`` specification."""


@dataclass(frozen=True)
class WorkspaceGrid:
    """Grid axes [m, m, rad, rad]; ``arm`` is None for the fixed default posture.

    Attributes
    ----------
    x, depth, pitch : numpy.ndarray
        Vehicle position along the span, depth, pitch.
    arm : numpy.ndarray or None
        Values every joint takes (the arm grid is their product over the joints).
    """

    x: FloatArray
    depth: FloatArray
    pitch: FloatArray
    arm: FloatArray | None = None

    def postures(self, system: HCTSystem) -> FloatArray:
        """(n_arm, n_m) arm postures [rad].

        Parameters
        ----------
        system : HCTSystem
            The system.
        """
        if self.arm is None or system.n_m == 0:
            return system.default_configuration()[system.n_v:][None, :].copy()
        mesh = np.meshgrid(*([self.arm] * system.n_m), indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)

    def size(self, system: HCTSystem) -> int:
        """Configurations in the grid (counted, the postures are not built).

        Parameters
        ----------
        system : HCTSystem
            The system.
        """
        arms = 1 if self.arm is None or system.n_m == 0 else self.arm.size ** system.n_m
        return self.x.size * self.depth.size * self.pitch.size * arms

    def describe(self) -> dict[str, Any]:
        """The axes as JSON-friendly lists."""
        return {"x": self.x.tolist(), "depth": self.depth.tolist(), "pitch": self.pitch.tolist(),
                "arm": None if self.arm is None else self.arm.tolist()}


#: The default grid of the paper's system: 51 x 21 x 7 x 4^2 = 119,952 configurations.
DEFAULT_GRID = "x=1:49:51,depth=2:22:21,pitch=-0.3:0.3:7,arm=-1.2:1.2:4"

_AXIS = re.compile(r"^(x|depth|pitch|arm)=(.+)$")


def parse_grid(text: str) -> WorkspaceGrid:
    """A grid from ``x=LO:HI:N,depth=LO:HI:N,pitch=LO:HI:N,arm=LO:HI:N|fixed``.

    Each axis is ``LO:HI:N`` (N evenly spaced values, ends included) or a
    single value; ``arm=fixed`` keeps the default posture. Axes not given take
    their value from :data:`DEFAULT_GRID`. Units: x, depth [m]; pitch, arm [rad].

    Parameters
    ----------
    text : str
        The text given.
    """
    axes: dict[str, FloatArray | None] = {}
    for part in [p.strip() for p in str(text).split(",") if p.strip()]:
        m = _AXIS.match(part)
        if m is None:
            raise GridError(f"--grid item {part!r} is not AXIS=LO:HI:N with AXIS one of "
                            f"{', '.join(AXES)}; e.g. {DEFAULT_GRID}")
        name, value = m.groups()
        if name in axes:
            raise GridError(f"--grid gives {name} twice; give each axis once")
        axes[name] = None if (name == "arm" and value == "fixed") else _axis(name, value)
    if text != DEFAULT_GRID:
        base = parse_grid(DEFAULT_GRID)
        for name in AXES:
            axes.setdefault(name, getattr(base, name))
    x, depth, pitch = axes["x"], axes["depth"], axes["pitch"]
    if x is None or depth is None or pitch is None:  # pragma: no cover - filled above
        raise GridError("internal: missing axis")
    if depth.min() < 0.0:
        raise GridError(f"--grid depth reaches {depth.min():g} m, above the surface (depth is "
                        "positive down and the models assume a submerged vehicle); give "
                        "depth=LO:HI:N with LO >= 0")
    return WorkspaceGrid(x, depth, pitch, axes["arm"])


def refine_grid_spec(text: str, factor: int, axes: tuple[str, ...] = ("x", "depth")) -> str:
    """A ``--grid`` spec of the same ranges with ``factor`` times finer steps along ``axes``.

    Every ``LO:HI:N`` axis named in ``axes`` gets ``factor * (N - 1) + 1``
    values (the same ends, the step divided by ``factor``), so the refined grid
    holds every point of the original one; the other axes, and axes of one
    value, stay as they are. Axes missing from ``text`` are taken from
    :data:`DEFAULT_GRID`, as :func:`parse_grid` does. The result is the text
    to give ``hctctrl workspace --grid`` (or :func:`parse_grid`).

    Parameters
    ----------
    text : str
        A grid spec (see :func:`parse_grid`).
    factor : int
        Refinement factor (>= 1; 1 returns the grid unchanged).
    axes : tuple of str
        Names of the axes to refine (from :data:`AXES`).

    Returns
    -------
    str
        The refined spec, axes in the order of :data:`AXES`.
    """
    if isinstance(factor, bool) or not isinstance(factor, int) or factor < 1:
        raise GridError(f"factor = {factor!r} must be an integer >= 1 (1 keeps the grid)")
    unknown = [a for a in axes if a not in AXES]
    if unknown:
        raise GridError(f"axes = {list(axes)!r}: {unknown[0]!r} is not one of {', '.join(AXES)}")
    parse_grid(text)  # the same checks and messages as --grid
    items = dict(_items(DEFAULT_GRID))
    items.update(_items(text))
    out = []
    for name in AXES:
        value = items[name]
        bits = value.split(":")
        if name in axes and len(bits) == 3 and int(bits[2]) > 1:
            value = f"{bits[0]}:{bits[1]}:{factor * (int(bits[2]) - 1) + 1}"
        out.append(f"{name}={value}")
    return ",".join(out)


def _items(text: str) -> list[tuple[str, str]]:
    """``(axis, value)`` pairs of a spec that :func:`parse_grid` accepts."""
    pairs = []
    for part in [p.strip() for p in str(text).split(",") if p.strip()]:
        m = _AXIS.match(part)
        if m is not None:
            pairs.append((m.group(1), m.group(2)))
    return pairs


def _axis(name: str, value: str) -> FloatArray:
    bits = value.split(":")
    try:
        nums = [float(b) for b in bits[:2]]
        count = int(bits[2]) if len(bits) == 3 else 1
    except ValueError:
        raise GridError(f"--grid {name}={value!r}: give LO:HI:N (numbers, N an integer) or "
                        "one number") from None
    if len(bits) not in (1, 3) or not all(math.isfinite(v) for v in nums):
        raise GridError(f"--grid {name}={value!r}: give finite LO:HI:N or one finite number")
    if count < 1 or count > 100_000:
        raise GridError(f"--grid {name}={value!r}: N = {count} must be between 1 and 100000")
    low, high, unit, why = AXIS_RANGES[name]
    bad = [v for v in nums if not low <= v <= high]
    if bad:
        raise GridError(f"--grid {name}={value!r}: {bad[0]:g} {unit} is outside {low:g} to "
                        f"{high:g} {unit} ({why})")
    if len(bits) == 1:
        return np.array(nums[:1])
    return np.linspace(nums[0], nums[1], count)


#: The physical range of each grid axis: (low, high, unit, the reason).
AXIS_RANGES = {
    "x": (-1e4, 1e4, "m", "10 km along the span either way is beyond any structure"),
    "depth": (-1e9, 11_000.0, "m", "the deepest ocean floor is about 11 km down"),
    "pitch": (-0.5 * math.pi, 0.5 * math.pi, "rad", "a quarter turn either way; a larger "
              "value is usually degrees typed as radians"),
    "arm": (-2.0 * math.pi, 2.0 * math.pi, "rad", "one turn either way; a larger value is "
            "usually degrees typed as radians"),
}


@lru_cache(maxsize=4)
def _cached_system(toml_text: str) -> HCTSystem:
    """The system of a TOML text, built once per process (per worker)."""
    from hctctrl.model.toml_io import description_from_dict, tomllib

    return HCTSystem(description_from_dict(tomllib.loads(toml_text)))


@dataclass(frozen=True)
class Chunk:
    """Whole (x, depth) cells ``cells[start:stop]`` of the grid (row-major over x, depth)."""

    index: int
    start: int
    stop: int


def chunks_of(grid: WorkspaceGrid, system: HCTSystem, target: int = CHUNK_TARGET,
              workers: int = 1, per_worker: int = CHUNKS_PER_WORKER) -> list[Chunk]:
    """The grid cut into equal chunks of whole cells, their number a multiple of ``workers``.

    The number of chunks is the smallest multiple of ``workers`` that is at
    least ``per_worker * workers`` and keeps every chunk at or below ``target``
    configurations (no more than the cells; a cell larger than ``target`` is a
    chunk of its own); the cells are shared out as evenly as possible (chunk
    sizes differ by at most one cell). Equal chunks
    in a multiple of the workers end the map with every worker busy to the
    last chunk, unless the workers' speeds differ.

    Parameters
    ----------
    grid : WorkspaceGrid
    system : HCTSystem
        The system (its arm's joints give the postures per cell).
    target : int
        Largest chunk [configurations] (a cell is never split: a cell larger than
        ``target`` is one chunk).
    workers : int
        Workers (threads of the cluster) the chunks are balanced over (>= 1).
    per_worker : int
        Chunks per worker at least (>= 1).

    Returns
    -------
    list of Chunk
        In order of the cells, indexed from 0.
    """
    for name, value in (("target", target), ("workers", workers), ("per_worker", per_worker)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise HCTError(f"{name} = {value!r} must be an integer >= 1")
    per_cell = grid.pitch.size * grid.postures(system).shape[0]
    cells = grid.x.size * grid.depth.size
    n = max(-(-cells // max(1, target // per_cell)), per_worker * workers)
    n = min(-(-n // workers) * workers, cells)
    bounds = [cells * i // n for i in range(n + 1)]
    return [Chunk(i, a, b) for i, (a, b) in enumerate(zip(bounds[:-1], bounds[1:]))]


def chunk_configurations(grid: WorkspaceGrid, system: HCTSystem, chunk: Chunk) -> FloatArray:
    """(k, n_q) configurations of a chunk: cells, then pitch, then arm posture (row-major).

    Parameters
    ----------
    grid : WorkspaceGrid
        The grid.
    system : HCTSystem
        The system.
    chunk : Chunk
        The chunk.
    """
    arms = grid.postures(system)
    cell = np.arange(chunk.start, chunk.stop)
    ix, iz = np.divmod(cell, grid.depth.size)
    n_cell, n_p, n_arm = cell.size, grid.pitch.size, arms.shape[0]
    q = np.repeat(system.default_configuration()[None, :], n_cell * n_p * n_arm, axis=0)
    shape = (n_cell, n_p, n_arm)
    ipos, iz_q, ip_q = (0, 1, 2) if system.planar else (0, 2, 4)
    q[:, ipos] = np.broadcast_to(grid.x[ix][:, None, None], shape).ravel()
    q[:, iz_q] = np.broadcast_to(grid.depth[iz][:, None, None], shape).ravel()
    q[:, ip_q] = np.broadcast_to(grid.pitch[None, :, None], shape).ravel()
    q[:, system.n_v:] = np.broadcast_to(arms[None, None, :, :], shape + (arms.shape[1],)).reshape(
        -1, arms.shape[1])
    return q


@dataclass(frozen=True)
class StudyArgs:
    """What a chunk needs besides its index range (sent to every worker)."""

    toml_hct: str
    toml_free: str
    grid: WorkspaceGrid
    direction: tuple[float, ...]
    task: float


def evaluate_chunk(chunk: Chunk, study: StudyArgs) -> dict[str, np.ndarray]:
    """Capability of one chunk on the HCT and the cable-free system: columns of equal length.

    Columns: ``x``, ``depth``, ``pitch``, ``arm_<joint>``, then per system
    (``hct_``, ``free_``) ``alpha_min``, ``alpha_max``, ``margin`` [N],
    ``fits`` (bool) and ``status`` (int8 :class:`~hctctrl.capability.ForceSetStatus`:
    0 a range, 1 the line misses F_e, 2 F_q flat), and for the HCT
    ``bind_<actuator>`` (int8: +1 at its upper limit, -1 at its lower, 0 free,
    at alpha_max).

    Parameters
    ----------
    chunk : Chunk
        The chunk.
    study : StudyArgs
        Shared arguments of the workspace study.
    """
    from hctctrl.capability.batch import capability_batch

    hct, free = _cached_system(study.toml_hct), _cached_system(study.toml_free)
    q = chunk_configurations(study.grid, hct, chunk)
    s = np.asarray(study.direction, dtype=float)
    s = s / np.linalg.norm(s)
    out: dict[str, np.ndarray] = {}
    ipos, iz_q, ip_q = (0, 1, 2) if hct.planar else (0, 2, 4)
    out["x"], out["depth"], out["pitch"] = q[:, ipos], q[:, iz_q], q[:, ip_q]
    for j, name in enumerate(hct.actuator_names[hct.n_t + hct.n_c:]):
        out[f"arm_{name}"] = q[:, hct.n_v + j]
    for tag, system in (("hct", hct), ("free", free)):
        cap = capability_batch(system, q, s, task_force=study.task * s, compiled=True)
        out[f"{tag}_alpha_min"] = cap.alpha_min
        out[f"{tag}_alpha_max"] = cap.alpha_max
        out[f"{tag}_margin"] = cap.margin
        out[f"{tag}_fits"] = cap.margin >= 0.0
        out[f"{tag}_status"] = cap.status
        if tag == "hct":
            for j, name in enumerate(system.actuator_names):
                out[f"bind_{name}"] = cap.binding_max[:, j]
    return out


def _warm_worker(study: StudyArgs) -> None:
    """Build a worker's set-up (systems, compiled kernels) before the first chunk."""
    evaluate_chunk(Chunk(-1, 0, 1), study)


@dataclass
class CellMaps:
    """Per (x, depth) cell: the best alpha_max over pitch and posture, where the task fits.

    Arrays (n_x, n_depth); alpha [N], nan where F_e is empty at every pitch and
    posture; ``fits_*`` the share of the cell's (pitch, posture) pairs where the
    task force fits (0 to 1).
    """

    best_hct: FloatArray
    best_free: FloatArray
    fits_hct: np.ndarray
    fits_free: np.ndarray
    filled: np.ndarray = field(repr=False)

    @classmethod
    def empty(cls, grid: WorkspaceGrid) -> CellMaps:
        """Maps of nan / False to fill chunk by chunk.

        Parameters
        ----------
        grid : WorkspaceGrid
            The grid.
        """
        shape = (grid.x.size, grid.depth.size)
        return cls(np.full(shape, np.nan), np.full(shape, np.nan), np.zeros(shape),
                   np.zeros(shape), np.zeros(shape, bool))

    def add(self, chunk: Chunk, cols: dict[str, np.ndarray]) -> None:
        """Reduce a chunk's columns onto its cells.

        Parameters
        ----------
        chunk : Chunk
            The chunk.
        cols : dict[str, np.ndarray]
            The chunk's columns, by name.
        """
        n_cell = chunk.stop - chunk.start
        cells = np.arange(chunk.start, chunk.stop)
        ix, iz = np.divmod(cells, self.best_hct.shape[1])
        for tag, best, fits in (("hct", self.best_hct, self.fits_hct),
                                ("free", self.best_free, self.fits_free)):
            a = cols[f"{tag}_alpha_max"].reshape(n_cell, -1)
            ok = np.isfinite(a) | np.isinf(a)
            best[ix, iz] = np.where(ok.any(axis=1), np.max(np.where(ok, a, -np.inf), axis=1),
                                    np.nan)
            fits[ix, iz] = cols[f"{tag}_fits"].reshape(n_cell, -1).mean(axis=1)
        self.filled[ix, iz] = True


def quantiles(values: FloatArray) -> dict[str, float | None]:
    """min, p5, p25, p50, p75, p95, max of the finite values [N] (None when there are none).

    Parameters
    ----------
    values : FloatArray
        Values [N]; non-finite ones are left out.
    """
    v = values[np.isfinite(values)]
    keys = ("min", "p5", "p25", "p50", "p75", "p95", "max")
    if v.size == 0:
        return dict.fromkeys(keys)
    qs = np.quantile(v, [0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0])
    return {k: float(x) for k, x in zip(keys, qs)}


@dataclass(frozen=True)
class WorkspaceResult:
    """A finished workspace study.

    Attributes
    ----------
    summary : dict
        What ``workspace.json`` holds (points, shares, quantiles, grid, engine).
    maps : CellMaps
        The per-cell best alpha_max and fit regions.
    grid : WorkspaceGrid
    """

    summary: dict[str, Any]
    maps: CellMaps
    grid: WorkspaceGrid


def _status_counts(counts: np.ndarray) -> dict[str, int]:
    """Configurations per :class:`~hctctrl.capability.ForceSetStatus` label."""
    from hctctrl.capability.status import ForceSetStatus

    return {st.label: int(counts[st]) for st in ForceSetStatus}


def _status_note(name: str, counts: np.ndarray, points: int) -> str:
    """A sentence when F_q is flat or the line misses F_e somewhere ("" otherwise)."""
    from hctctrl.capability.status import ForceSetStatus

    flat, misses = int(counts[ForceSetStatus.FLAT]), int(counts[ForceSetStatus.MISSES])
    parts = []
    if flat:
        where = "every configuration" if flat == points else f"{flat:,} of {points:,} " + (
            "configurations" if points > 1 else "configuration")
        parts.append(f"F_q is flat at {where} "
                     "(zero-width, parallel or missing actuators: J_a^T times the ranges has "
                     "rank < n_q), so F_e there is empty or has no interior: no force range, "
                     "the task fits nowhere on it")
    if misses:
        parts.append(f"the line alpha s misses F_e at {misses:,} of {points:,} configurations")
    return f"{name}: " + "; ".join(parts) if parts else ""


def run_workspace(
    system: HCTSystem, grid: WorkspaceGrid, direction: ArrayLike = (0.0, -1.0), task: float = 150.0,
    scheduler: str = "local", workers: int | None = None, chunk_size: int = CHUNK_TARGET,
    on_chunk: Callable[[Chunk, dict[str, np.ndarray]], Any] | None = None,
    balance: int | None = None, per_worker: int = CHUNKS_PER_WORKER,
    on_plan: Callable[[list[Chunk]], Any] | None = None,
) -> WorkspaceResult:
    """Evaluate the grid on ``system`` and its cable-free version with the engine.

    Parameters
    ----------
    system : HCTSystem
        A system with cables (compared with :meth:`HCTSystem.without_cables`).
    grid : WorkspaceGrid
    direction : array_like
        (n_e,) direction s of the task force.
    task : float
        Task force magnitude along s [N].
    scheduler : str
        ``local``, ``processes``, ``synchronous`` or a scheduler address.
    workers : int, optional
        Workers of a local cluster (default: the number of cores).
    chunk_size : int
        Largest chunk [configurations] (see :func:`chunks_of`).
    on_chunk : callable, optional
        ``on_chunk(chunk, columns)`` as each chunk finishes (e.g. to write it).
    balance : int, optional
        Workers the chunks are balanced over (default: the worker threads of the
        cluster once connected, 1 for ``synchronous``). Give the same value to
        compare clusters of different sizes on the same chunks.
    per_worker : int
        Chunks per worker at least (see :func:`chunks_of`).
    on_plan : callable, optional
        ``on_plan(chunks)`` with the list of chunks, once the scheduler answered and
        before the first chunk is submitted (e.g. to size a progress bar).

    Returns
    -------
    WorkspaceResult
    """
    import time

    from hctctrl.model.toml_io import description_to_toml
    from hctctrl.studies.engine import client_for, map_chunks, run_on_workers, worker_threads

    s = np.asarray(direction, dtype=float).ravel()
    if s.size != system.n_e or not np.all(np.isfinite(s)) or not np.any(s):
        raise HCTError(f"direction = {s.tolist()} must be {system.n_e} finite numbers, not all 0")
    if not math.isfinite(task):
        raise HCTError(f"task = {task} must be a finite force [N]")
    if system.n_c == 0:
        raise HCTError(f"model {system.name!r} has no cables: nothing to compare with its "
                       "cable-free version; give a model with cables")
    study = StudyArgs(description_to_toml(system.description),
                      description_to_toml(system.without_cables().description),
                      grid, tuple(float(v) for v in s), float(task))
    chunks: list[Chunk] = []
    maps = CellMaps.empty(grid)
    alpha: dict[str, list[np.ndarray]] = {"hct": [], "free": []}
    fits = {"hct": 0, "free": 0, "both": 0}
    status = {"hct": np.zeros(3, dtype=np.int64), "free": np.zeros(3, dtype=np.int64)}
    points = 0

    def done(i: int, cols: dict[str, np.ndarray]) -> None:
        nonlocal points
        maps.add(chunks[i], cols)
        for tag in alpha:
            alpha[tag].append(cols[f"{tag}_alpha_max"])
            fits[tag] += int(cols[f"{tag}_fits"].sum())
            status[tag] += np.bincount(cols[f"{tag}_status"], minlength=3)[:3]
        fits["both"] += int((cols["hct_fits"] & cols["free_fits"]).sum())
        points += cols["x"].size
        if on_chunk is not None:
            on_chunk(chunks[i], cols)

    t0 = time.perf_counter()
    with client_for(scheduler, workers) as client:
        threads = worker_threads(client)
        chunks[:] = chunks_of(grid, system, chunk_size, balance or threads, per_worker)
        if on_plan is not None:
            on_plan(chunks)
        if client is not None:  # each worker imports, builds the systems, loads the kernels
            run_on_workers(client, _warm_worker, study)
        t1 = time.perf_counter()
        times = map_chunks(client, evaluate_chunk, chunks, study, done=done)
    elapsed = time.perf_counter() - t0
    share = {k: v / points if points else float("nan") for k, v in fits.items()}
    per_cell = grid.pitch.size * grid.postures(system).shape[0]
    summary = {
        "system": system.name,
        "points_evaluated": points,
        "points_per_system": points,
        "systems": ["hct", "cable_free"],
        "direction": (s / np.linalg.norm(s)).tolist(),
        "task_force_N": float(task),
        "share_task_fits": {"hct": share["hct"], "cable_free": share["free"],
                            "both": share["both"]},
        "force_set_status": {name: _status_counts(status[tag]) for tag, name in
                             (("hct", "hct"), ("free", "cable_free"))},
        "notes": [n for tag, name in (("hct", "HCT"), ("free", "cable-free"))
                  if (n := _status_note(name, status[tag], points))],
        "share_cells_task_fits_some_pose": {
            "hct": float((maps.fits_hct > 0).mean()),
            "cable_free": float((maps.fits_free > 0).mean())},
        "alpha_max_quantiles_N": {
            "hct": quantiles(np.concatenate(alpha["hct"]) if alpha["hct"] else np.zeros(0)),
            "cable_free": quantiles(np.concatenate(alpha["free"]) if alpha["free"]
                                    else np.zeros(0))},
        "grid": grid.describe(),
        "grid_shape": [grid.x.size, grid.depth.size, grid.pitch.size,
                       grid.postures(system).shape[0]],
        "chunks": len(chunks),
        "chunk_plan": {"largest_chunk": chunk_size, "balanced_over_workers": balance or threads,
                       "chunks_per_worker_at_least": per_worker,
                       "configurations_per_chunk": [(c.stop - c.start) * per_cell
                                                    for c in chunks]},
        "engine": {"scheduler": scheduler, "workers": workers, "worker_threads": threads,
                   "startup_s": t1 - t0,  # cluster start and worker warm-up
                   "elapsed_s": elapsed,
                   "map_s": times.map_s,  # the map alone: no cluster start or close
                   "chunk_cpu_s": list(times.cpu_s),  # in the worker, per chunk
                   "chunk_wall_s": list(times.wall_s),
                   "client_cpu_s": times.client_cpu_s,  # this process, over the map
                   "worker_cpu_s": list(times.worker_cpu_s),  # worker processes, over the map
                   "nanny_cpu_s": list(times.nanny_cpu_s)},
    }
    return WorkspaceResult(summary, maps, grid)
