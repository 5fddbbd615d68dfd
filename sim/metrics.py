"""Summary metrics of a run, computed from its log (definitions in the simulate guide)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hctctrl.capability import capability_along_path
from hctctrl.model.system import HCTSystem
from hctctrl.sim.config import SimConfig
from hctctrl.sim.frames import PLANAR, TaskFrame

#: What each count of :func:`saturation` (and of the summary) means.
SATURATION_DEFINITIONS = {
    "saturated_ticks": "ticks with a thruster or joint command at one of its limits, or a cable "
                       "commanded at its maximum tension (a cable at its minimum tension is "
                       "resting, not saturated)",
    "thruster_saturated_ticks": "ticks with a thruster command at its minimum or maximum thrust",
    "cable_at_min_tension_ticks": "ticks with a cable commanded at its minimum tension "
                                  "(information, not saturation)",
}


def saturation(system: HCTSystem, command: np.ndarray, rel_tol: float = 1e-6
               ) -> dict[str, int]:
    """Tick counts of commands at their limits (see :data:`SATURATION_DEFINITIONS`).

    Parameters
    ----------
    system : HCTSystem
        Gives the bounds and the thruster/cable/joint slices.
    command : numpy.ndarray
        Commanded f_a per tick (n, n_a) [N, N m].
    rel_tol : float
        A command within ``rel_tol`` times the actuator's range of a bound is at it.
    """
    lo, hi = system.actuator_bounds()
    span = hi - lo
    tol = rel_tol * np.maximum(span, 1e-12)
    live = span > 0  # an actuator with no range (lower == upper) is never counted
    at_lo = (command - lo <= tol) & live
    at_hi = (hi - command <= tol) & live
    th, ca = system.thrusters, system.cables
    saturated = at_hi.copy()  # upper limits of all; lower limits of thrusters and joints only
    saturated[:, th] |= at_lo[:, th]
    saturated[:, system.joints] |= at_lo[:, system.joints]
    return {
        "saturated_ticks": int(np.sum(saturated.any(axis=1))),
        "thruster_saturated_ticks": int(np.sum((at_lo[:, th] | at_hi[:, th]).any(axis=1))),
        "cable_at_min_tension_ticks": int(np.sum(at_lo[:, ca].any(axis=1))),
    }


def summarize(system: HCTSystem, log: dict[str, np.ndarray], cfg: SimConfig, wall: float,
              n_done: int, reason: str, alpha0: float, frame: TaskFrame = PLANAR
              ) -> dict[str, Any]:
    """Metrics of a run.

    Parameters
    ----------
    system : HCTSystem
        The run's system (bounds, capability along the path).
    log : dict
        The (trimmed) log channels.
    cfg : SimConfig
        The run's configuration (task force, settling time, dt).
    wall : float
        Wall-clock time of the loop [s].
    n_done : int
        Ticks done.
    reason : str
        Why the run stopped early ("" if it completed).
    alpha0 : float
        alpha_M at the start posture [N].
    frame : TaskFrame
        Task direction of the capability.
    """
    t = log["t"]
    after = t >= cfg.settle_time()
    force_err = log["force"] - cfg.contact.force
    pos_err = np.linalg.norm(log["x_e"] - log["x_ref"], axis=1)
    sat = saturation(system, log["f_a_command"])
    sample = np.linspace(0, n_done - 1, min(120, n_done)).astype(int)
    cap = capability_along_path(system, log["q"][sample], frame.s, explain=False)

    def rms(x: np.ndarray) -> float:
        return float(np.sqrt(np.mean(x * x))) if x.size else float("nan")

    simulated = n_done * cfg.dt
    return {
        "status": "diverged: " + reason if reason else "completed",
        "simulated_time_s": simulated,
        "settling_time_s": cfg.settle_time(),
        "force_rms_error_N": rms(force_err[after]),
        "position_rms_error_m": rms(pos_err[after]),
        "max_force_error_N": float(np.max(np.abs(force_err[after]))) if after.any() else math.nan,
        "max_position_error_m": float(np.max(pos_err[after])) if after.any() else math.nan,
        "infeasible_ticks": int(np.sum(~log["feasible"])),
        **sat,
        "ticks": int(n_done),
        "real_time_factor": simulated / wall if wall > 0 else math.inf,
        "allocation_median_us": float(np.median(log["alloc_time"]) * 1e6),
        "allocation_p99_us": float(np.percentile(log["alloc_time"], 99) * 1e6),
        "alpha_max_start_N": alpha0,
        "alpha_max_min_along_path_N": float(np.nanmin(cap.alpha_max))
        if np.isfinite(cap.alpha_max).any() else math.nan,
        "capability_t": t[sample].tolist(),
        "capability_alpha_max_N": [float(v) for v in cap.alpha_max],
        "capability_alpha_min_N": [float(v) for v in cap.alpha_min],
    }
