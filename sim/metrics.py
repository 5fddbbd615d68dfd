"""Summary metrics of a run, computed from its log (definitions in the README)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hctctrl.capability import capability_along_path
from hctctrl.model.system import HCTSystem
from sim.config import SimConfig
from sim.frames import PLANAR, PlanarFrame


def summarize(system: HCTSystem, log: dict[str, np.ndarray], cfg: SimConfig, wall: float,
              n_done: int, reason: str, alpha0: float, frame: PlanarFrame = PLANAR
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
    frame : PlanarFrame
        Task direction of the capability.
    """
    lo, hi = system.actuator_bounds()
    t = log["t"]
    after = t >= cfg.settle_time()
    force_err = log["force"] - cfg.contact.force
    pos_err = np.linalg.norm(log["x_e"] - log["x_ref"], axis=1)
    cmd = log["f_a_command"]
    span = np.maximum(hi - lo, 1e-12)
    at_bound = (cmd - lo <= 1e-6 * span) | (hi - cmd <= 1e-6 * span)
    at_bound[:, (hi - lo) <= 0] = False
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
        "saturated_ticks": int(np.sum(at_bound.any(axis=1))),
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
