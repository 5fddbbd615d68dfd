"""Figures of a simulation: path, contact force, actuators, force capability."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hctctrl.plotting import pyplot

COLORS = {"hct": "tab:blue", "cable_free": "tab:red"}
LABELS = {"hct": "HCT (with cables)", "cable_free": "cable-free"}


def make_figures(out: Path, results: list, config: Any) -> list[Path]:
    """Write path.png, force.png, actuators_<label>.png and capability.png to ``out``.

    Parameters
    ----------
    out : Path
        Folder to write the figures into.
    results : list
        The runs.
    config : array_like
        The run's configuration.
    """
    plt = pyplot("the simulation figures")
    written = []
    settle = config.settle_time()
    force = config.contact.force
    # path in the plane
    fig, ax = plt.subplots(figsize=(6, 5.5))
    for r in results:
        log = r.log
        c = COLORS.get(r.label, None)
        ax.plot(log["x_e"][:, 0], log["x_e"][:, 1], color=c, label=f"tip, {LABELS.get(r.label)}")
        ax.plot(log["q"][:, 0], log["q"][:, 1], color=c, ls=":", lw=1,
                label=f"vehicle, {LABELS.get(r.label)}")
        ref = log["x_ref"]  # each run starts the circle at the tip of its own posture
        ax.plot(ref[:, 0], ref[:, 1], "k--", lw=1,
                label="reference circles" if r is results[0] else None)
    spatial = results[0].log["x_e"].shape[1] == 3  # spatial: the horizontal circle, top view
    ax.set_xlabel("x [m]")
    if spatial:
        ax.set_ylabel("y [m]")
    else:
        ax.set_ylabel("z [m] (down)")
        ax.invert_yaxis()
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("path in the horizontal plane (top view)" if spatial
                 else "path in the vertical plane")
    written.append(_save(fig, out / "path.png", plt))
    # contact force
    fig, ax = plt.subplots(figsize=(8, 3.8))
    for r in results:
        ax.plot(r.log["t"], r.log["force"], color=COLORS.get(r.label), lw=1,
                label=LABELS.get(r.label))
    ax.axhline(force, color="k", ls="--", lw=1, label=f"task {force:g} N")
    ax.axvspan(0, settle, color="0.9", label="settling")
    for r in results:
        _fault_marks(ax, r)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("contact force along s [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    written.append(_save(fig, out / "force.png", plt))
    # actuators
    for r in results:
        written.append(_actuators(plt, out, r))
    # capability along the executed path
    fig, ax = plt.subplots(figsize=(8, 3.8))
    for r in results:
        s = r.summary
        t = np.array(s["capability_t"])
        ax.plot(t, s["capability_alpha_max_N"], color=COLORS.get(r.label),
                label=rf"$\alpha_M$, {LABELS.get(r.label)}")
        ax.plot(t, s["capability_alpha_min_N"], color=COLORS.get(r.label), ls=":",
                label=rf"$\alpha_m$, {LABELS.get(r.label)}")
    ax.axhline(force, color="k", ls="--", lw=1, label=f"task {force:g} N")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force range along s [N]")
    ax.set_title("force capability along the executed path (eq. 18, static)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    written.append(_save(fig, out / "capability.png", plt))
    if spatial:  # the 3-D F_e at each run's start posture, drawn as two sections
        sections = _force_sets(out, results, force)
        if sections is not None:
            written.append(sections)
    return written


def _fault_marks(ax: Any, r: Any) -> None:
    """A run's faults on the force axes: a line where each broke, its lowered set-point."""
    c = COLORS.get(r.label)
    t_end = float(r.log["t"][-1]) if len(r.log["t"]) else 0.0
    for rep in r.summary.get("faults", []):
        ax.axvline(rep["broken_at_s"], color=c, ls="-.", lw=1,
                   label=f"{rep['actuator']} broken, {LABELS.get(r.label, r.label)}")
        told = rep.get("told_at_s")
        before, after = rep.get("force_setpoint_before_N"), rep.get("force_setpoint_after_N")
        if told is not None and before is not None and after is not None and after != before:
            ax.plot([told, told, max(told, t_end)], [before, after, after], color=c, ls="--",
                    lw=1.2, label=f"set-point {before:g} -> {after:.0f} N after the fault, "
                    f"{LABELS.get(r.label, r.label)}")


def _force_sets(out: Path, results: list, force: float) -> Path | None:
    """``force_sets.png``: sections of F_e at each run's start posture (spatial runs).

    A run whose F_q is flat there is left out and said in the title; None when
    every one is flat (no figure).
    """
    from hctctrl.capability.sections import force_set_sections_figure, sets_to_draw

    sets, note = sets_to_draw({f"{LABELS.get(r.label, r.label)}, start posture":
                               (r.system, np.array(r.summary["posture"])) for r in results})
    if not sets:
        return None
    return force_set_sections_figure(out / "force_sets.png", sets, force,
                                     title="F_e (static, with the current), sections"
                                     + (f"; {note}" if note else ""))


def _actuators(plt: Any, out: Path, r: Any) -> Path:
    log = r.log
    sysm = r.system
    lo, hi = sysm.actuator_bounds()
    kinds = np.array(sysm.actuator_kinds)
    groups = [("thruster", "thrust [N]"), ("cable", "tension [N]"), ("joint", "torque [N m]")]
    groups = [g for g in groups if np.any(kinds == g[0])]
    fig, axes = plt.subplots(len(groups), 1, figsize=(8, 2.4 * len(groups)), sharex=True,
                             squeeze=False)
    for ax, (kind, ylabel) in zip(axes[:, 0], groups):
        idx = np.nonzero(kinds == kind)[0]
        for j in idx:
            ax.plot(log["t"], log["f_a_applied"][:, j], lw=1, label=sysm.actuator_names[j])
        ax.axhline(hi[idx[0]], color="k", ls="--", lw=0.8)
        ax.axhline(lo[idx[0]], color="k", ls="--", lw=0.8)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
    axes[-1, 0].set_xlabel("time [s]")
    # applied: the true actuators' output (dynamics, true gains), which may pass the limits
    axes[0, 0].set_title(f"applied actuator forces, {LABELS.get(r.label, r.label)} (after the "
                         "actuator dynamics and true gains; dashed: command limits)", fontsize=9)
    return _save(fig, out / f"actuators_{r.label}.png", plt)


def _save(fig: Any, path: Path, plt: Any) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
