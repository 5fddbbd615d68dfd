"""What a run achieved, in one word and its reason: the verdict computed from the log.

``completed`` says only that the loop ran to the end; a run that lost contact,
held half the force or turned the vehicle over also completes. The verdict
reads the log after the settling time against stated thresholds
(:class:`VerdictThresholds`), in this order:

* ``diverged``: the run stopped early (the divergence guard, a plant error),
  or the vehicle's roll or pitch left ``max_tilt`` of its start [rad];
* ``task_abandoned``: contact (a force above ``contact_share`` of the
  set-point) was lost on more than ``max_lost_share`` of the ticks; ``when``
  is the first time it stayed lost for ``lost_for`` seconds;
* ``task_degraded``: contact kept, but the force error or the path error is
  above its threshold (``force_rms`` [N] or ``force_rel`` of the set-point,
  whichever is larger; ``path_rms`` [m]); the force actually held (the median
  after settling) is reported;
* ``task_met``: none of the above;
* ``not_measured``: the run completed upright but no tick lies after the
  settling time (a run shorter than ``settle``), so there is no force or path
  error to judge the task by.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from hctctrl.sim.frames import TaskFrame

#: The verdicts, best first; ``not_measured`` (no tick after settling) is no judgement.
VERDICTS = ("task_met", "task_degraded", "task_abandoned", "diverged", "not_measured")


@dataclass(frozen=True)
class VerdictThresholds:
    """The thresholds of :func:`verdict` (module notes).

    Attributes
    ----------
    max_tilt : float
        Largest roll or pitch excursion from the start a run may have [rad].
    contact_share : float
        A tick is in contact when the force exceeds this share of the set-point [-].
    max_lost_share : float
        Largest share of the ticks after settling without contact [-].
    lost_for : float
        How long contact must stay lost for ``when`` [s].
    force_rms : float
        Force RMS error that is always acceptable [N].
    force_rel : float
        Force RMS error acceptable as a share of the set-point [-].
    path_rms : float
        Largest path RMS error [m].
    """

    max_tilt: float = 0.5
    contact_share: float = 0.1
    max_lost_share: float = 0.1
    lost_for: float = 0.5
    force_rms: float = 10.0
    force_rel: float = 0.05
    path_rms: float = 0.05


def _first_long_run(mask: np.ndarray, t: np.ndarray, length: float) -> float | None:
    """The start time [s] of the first run of True in ``mask`` lasting ``length`` [s], or None."""
    start = None
    for k in range(mask.size):
        if mask[k]:
            if start is None:
                start = k
            if t[k] - t[start] >= length:
                return float(t[start])
        else:
            start = None
    return None


def verdict(log: dict[str, np.ndarray], summary: dict[str, Any], force_setpoint: float,
            settle: float, frame: TaskFrame,
            thresholds: VerdictThresholds | None = None) -> dict[str, Any]:
    """The run's verdict with its reason and the numbers it was decided on.

    Parameters
    ----------
    log : dict
        The run's (trimmed) log channels: ``t``, ``q``, ``force``, ``x_e``, ``x_ref``.
    summary : dict
        The run's summary so far (its ``status``, ``force_rms_error_N``,
        ``position_rms_error_m``).
    force_setpoint : float
        The task force [N].
    settle : float
        The settling time [s]: the verdict reads the ticks after it.
    frame : TaskFrame
        Where the vehicle's attitude is in ``q``.
    thresholds : VerdictThresholds, optional
        Defaults of :class:`VerdictThresholds`.

    Returns
    -------
    dict
        ``verdict`` (one of :data:`VERDICTS`), ``reason`` (one sentence),
        ``force_held_N``, ``contact_lost_share``, ``max_tilt_rad``,
        ``max_depth_excursion_m`` (the largest ``|z - z(0)|`` of the vehicle over
        the run [m], recorded, not judged), ``abandoned_at_s`` and ``thresholds``.
    """
    th = thresholds if thresholds is not None else VerdictThresholds()
    t, q = log["t"], log["q"]
    after = t >= settle
    att = q[:, frame.attitude]
    tilt_cols = att[:, : min(2, att.shape[1])]  # roll and pitch (planar: pitch)
    tilt = float(np.max(np.abs(tilt_cols - tilt_cols[:1]))) if len(t) else 0.0
    depth = q[:, frame.position.start + frame.normal_axis]  # z, down
    sink = float(np.max(np.abs(depth - depth[0]))) if len(t) else 0.0
    force = log["force"][after]
    in_contact = force > th.contact_share * force_setpoint
    lost = float(np.mean(~in_contact)) if force.size else 0.0
    held = float(np.median(force)) if force.size else float("nan")
    out: dict[str, Any] = {"force_held_N": held, "contact_lost_share": lost,
                           "max_tilt_rad": tilt, "max_depth_excursion_m": sink,
                           "abandoned_at_s": None,
                           "thresholds": asdict(th)}
    force_tol = max(th.force_rms, th.force_rel * force_setpoint)
    f_rms, p_rms = summary["force_rms_error_N"], summary["position_rms_error_m"]
    if summary["status"] != "completed":
        out.update(verdict="diverged", reason=f"the run stopped early ({summary['status']})")
    elif tilt > th.max_tilt:
        out.update(verdict="diverged", reason=f"the vehicle tilted {tilt:.3g} rad from its "
                                              f"start (limit {th.max_tilt:g} rad)")
    elif not force.size:
        out.update(verdict="not_measured",
                   reason=f"no tick after the settling time {settle:g} s (the run ends at "
                          f"{float(t[-1]) if len(t) else 0.0:.3g} s): give a settling time "
                          f"below the duration to judge the task")
    elif force_setpoint > 0 and lost > th.max_lost_share:
        when = _first_long_run(~in_contact, t[after], th.lost_for)
        out.update(verdict="task_abandoned", abandoned_at_s=when,
                   reason=f"contact lost on {100 * lost:.1f} % of the ticks after settling "
                          f"(limit {100 * th.max_lost_share:g} %)"
                          + (f", for good from {when:.3g} s" if when is not None else ""))
    elif not (f_rms <= force_tol) or not (p_rms <= th.path_rms):
        parts = []
        if not f_rms <= force_tol:
            parts.append(f"force RMS error {f_rms:.3g} N above {force_tol:.3g} N")
        if not p_rms <= th.path_rms:
            parts.append(f"path RMS error {100 * p_rms:.3g} cm above {100 * th.path_rms:g} cm")
        out.update(verdict="task_degraded",
                   reason="; ".join(parts) + f" (force held {held:.4g} N of "
                                              f"{force_setpoint:g} N)")
    else:
        out.update(verdict="task_met", reason=f"force RMS error {f_rms:.3g} N, path RMS error "
                                              f"{100 * p_rms:.3g} cm, contact kept")
    return out


#: The columns of :func:`safety_columns` (a batch's rows).
SAFETY_COLUMNS = ("max_pitch_rad", "max_depth_excursion_m", "min_clearance_m",
                  "supervisor_mode")


def safety_columns(summary: dict[str, Any]) -> dict[str, Any]:
    """What a batch row records of a run's safety, from its summary (None where unknown).

    ``max_pitch_rad`` the largest roll/pitch excursion from the start (the
    verdict's ``max_tilt_rad``) [rad], ``max_depth_excursion_m`` the largest
    ``|z - z(0)|`` of the vehicle [m], ``min_clearance_m`` the smallest
    link-hull clearance (negative: a link in the hull) [m] and
    ``supervisor_mode`` the supervisor's mode at the end (None: no supervisor).

    Parameters
    ----------
    summary : dict
        A run's summary (:attr:`hctctrl.sim.loop.RunResult.summary`).
    """
    detail = summary.get("verdict_detail") or {}
    clearance = summary.get("clearance") or {}
    supervisor = summary.get("supervisor") or {}
    return {"max_pitch_rad": detail.get("max_tilt_rad"),
            "max_depth_excursion_m": detail.get("max_depth_excursion_m"),
            "min_clearance_m": clearance.get("min_m"),
            "supervisor_mode": supervisor.get("mode")}
