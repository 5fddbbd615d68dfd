"""Closed-loop check of a design study: the best candidates run as ``hctctrl simulate`` runs them.

The study's objective (:mod:`hctctrl.studies.design`) is static: the worst-case
alpha_M along the task path at the best posture of the study's grid. The loop
does not hold that posture: it starts at the posture of largest alpha_M at the
path start (:func:`hctctrl.sim.task.capable_posture`), then the posture
re-planner (:mod:`hctctrl.sim.posture_replan`) moves it to the largest *margin*
of the task force learnt from the filter's disturbance estimate, which can be
the same posture for designs whose static objectives differ by hundreds of
newtons. So the ``candidates`` designs of largest static objective and the base
model are simulated, each as ``hctctrl simulate --file best.toml`` would run it
(the HCT system, simulate's default configuration at the study's task force),
and scored by what the run measures: the smallest alpha_M along the executed
path (``alpha_max_min_along_path_N`` of the run's summary, eq. 18 at the
plant's configurations over the whole run). The best of the check is the
design the study writes to ``best.toml``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from hctctrl.model.description import SystemDescription
from hctctrl.model.system import HCTSystem
from hctctrl.sim.config import SimConfig
from hctctrl.sim.loop import Components
from hctctrl.studies.design import DesignResult
from hctctrl.studies.design_study import DesignStudy


@dataclass(frozen=True)
class CheckedDesign:
    """One design of the closed-loop check.

    Attributes
    ----------
    row : int
        Its row in the study's result table.
    static_N : float
        The study's (static) objective [N].
    closed_loop_N : float
        Smallest alpha_M along the executed path of its run [N] (nan: the run
        gave none, e.g. diverged before the first sample).
    status : str
        The run's status (``completed`` or ``diverged: ...``).
    force_rms_error_N : float
        The run's force RMS error after settling [N].
    postures : tuple of tuple of float
        Pitch and joint angles the loop held [rad]: the start posture, then
        the posture of each re-plan that moved it.
    """

    row: int
    static_N: float
    closed_loop_N: float
    status: str
    force_rms_error_N: float
    postures: tuple[tuple[float, ...], ...]


@dataclass(frozen=True)
class ClosedLoopCheck:
    """The closed-loop check of a study (module notes).

    Attributes
    ----------
    designs : tuple of CheckedDesign
        The base first (when the study has it), then the candidates by static objective.
    best : int
        Row (in the study's table) of the design with the largest closed-loop alpha_M.
    base : int
        Row of the base model (-1: not checked).
    duration_s : float
        Simulated time of each run [s].
    force_N : float
        Task force of each run [N].
    verdict : str
        One sentence: which design holds the most in closed loop and, when it
        is the base or no better than it, why not.
    """

    designs: tuple[CheckedDesign, ...]
    best: int
    base: int
    duration_s: float
    force_N: float
    verdict: str

    def summary(self) -> dict[str, Any]:
        """JSON-ready record (``design.json``'s ``closed_loop``)."""
        def num(x: float) -> float | None:
            return float(x) if math.isfinite(x) else None

        return {
            "what": "each design run as hctctrl simulate --file runs it (HCT system); scored by "
                    "the smallest alpha_M along the executed path [N]",
            "duration_s": self.duration_s, "force_N": self.force_N,
            "best_row": self.best, "base_row": self.base, "verdict": self.verdict,
            "designs": [{"row": d.row, "static_N": num(d.static_N),
                         "closed_loop_N": num(d.closed_loop_N), "status": d.status,
                         "force_rms_error_N": num(d.force_rms_error_N),
                         "postures_rad": [list(p) for p in d.postures]}
                        for d in self.designs],
        }


def candidate_rows(result: DesignResult, candidates: int) -> list[int]:
    """The base row (if any), then the ``candidates`` rows of largest finite static objective.

    Parameters
    ----------
    result : DesignResult
        The finished search.
    candidates : int
        How many designs besides the base (>= 0).
    """
    obj = result.objective
    order = [int(i) for i in np.argsort(-obj, kind="stable")
             if math.isfinite(obj[i]) and int(i) != result.base]
    rows = [result.base] if result.base >= 0 else []
    return rows + order[:max(0, int(candidates))]


def design_description(study: DesignStudy, result: DesignResult, row: int) -> SystemDescription:
    """The description of design ``row`` as ``best.toml`` would hold it.

    The base row is the base model itself (the geometry one compares
    against, its own default configuration); any other row is
    :meth:`hctctrl.studies.design.DesignResult.best_description` of that row.

    Parameters
    ----------
    study : DesignStudy
        The study that was run.
    result : DesignResult
        The finished search.
    row : int
        The row.
    """
    if row == result.base:
        return study.base
    return dataclasses.replace(result, best=row).best_description(study)


def _postures(summary: dict[str, Any], start: tuple[float, ...]) -> tuple[tuple[float, ...], ...]:
    moved = [tuple(float(v) for v in r["posture"]) for r in summary.get("posture_replans", [])
             if r.get("moved")]
    return (start, *moved)


def _verdict(designs: list[CheckedDesign], best: int, base: int) -> str:
    by_row = {d.row: d for d in designs}
    top = by_row[best]
    if base < 0:
        return f"row {best} holds the most in closed loop ({top.closed_loop_N:.1f} N)"
    b = by_row[base]
    others = [d for d in designs if d.row != base]
    if best != base:
        gain = top.closed_loop_N - b.closed_loop_N
        return (f"row {best} holds {top.closed_loop_N:.1f} N of alpha_M along the executed path "
                f"against {b.closed_loop_N:.1f} N for the base ({gain:+.1f} N)")
    if not others:
        return ("no candidate besides the base has a valid posture: best.toml is the base "
                f"({b.closed_loop_N:.1f} N along the executed path)")
    gain = max(d.static_N for d in others) - b.static_N
    same = all(d.postures[-1] == b.postures[-1] for d in others)
    why = ("the loop re-plans every checked design to the same posture as the base, where the "
           "variables change alpha_M little" if same else
           "the loop does not hold the study's posture (it re-plans for the largest margin of "
           "the task force), and at the postures it holds the candidates do no better")
    return (f"no candidate holds more alpha_M along the executed path than the base "
            f"({b.closed_loop_N:.1f} N; candidates "
            + ", ".join(f"row {d.row}: {d.closed_loop_N:.1f} N" for d in others)
            + f"; their static objective was up to {gain:+.1f} N over the base): {why}; "
            "best.toml is the base")


def closed_loop_check(study: DesignStudy, result: DesignResult, config: SimConfig,
                      candidates: int = 3,
                      progress: Callable[[int], Any] | None = None,
                      components: Components | None = None) -> ClosedLoopCheck:
    """Simulate the base and the best ``candidates`` designs; the best by closed-loop alpha_M.

    Parameters
    ----------
    study : DesignStudy
        The study that was run.
    result : DesignResult
        Its finished search.
    config : SimConfig
        Configuration of every run (simulate's, at the study's task force).
    candidates : int
        Designs besides the base, by static objective.
    progress : callable, optional
        ``progress(1)`` after each run.
    components : Components, optional
        The loop's components (:func:`hctctrl.sim.components.spatial_components`
        for a spatial system, as simulate); None: the defaults.
    """
    from hctctrl.sim.runner import run

    checked = []
    for row in candidate_rows(result, candidates):
        desc = design_description(study, result, row)
        system = HCTSystem(desc)
        out = run(system, config, "hct", components=components)
        s = out.summary
        q0 = np.asarray(s.get("posture", ()), dtype=float)  # the start posture q_0
        start: tuple[float, ...] = ()
        if q0.size == system.n_q and system.planar:  # pitch, then the joints
            start = tuple(float(v) for v in np.r_[q0[2], q0[3:]])
        value = float(s.get("alpha_max_min_along_path_N", math.nan))
        checked.append(CheckedDesign(row, float(result.objective[row]), value, str(s["status"]),
                                     float(s.get("force_rms_error_N", math.nan)),
                                     _postures(s, start)))
        if progress is not None:
            progress(1)
    if not checked:
        raise ValueError("closed_loop_check: no design to check (no base and no valid design)")
    score = [d.closed_loop_N if math.isfinite(d.closed_loop_N) else -math.inf for d in checked]
    best = checked[int(np.argmax(score))].row  # the first of equals: the base
    return ClosedLoopCheck(tuple(checked), best, result.base, config.total_time(),
                           config.contact.force, _verdict(checked, best, result.base))
