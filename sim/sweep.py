"""Force sweep: the largest task force each system sustains in closed loop, against alpha_M.

For every force of the sweep, both systems (with cables and cable-free) run
the honest loop (perturbed truth, real actuators, navigation sensors) with one
seed. A force is *sustained* when the run completes and its force RMS error
after settling is at most ``max(5 N, 5 % of the force)``. The prediction is
the smallest alpha_M of the capability tools along the executed path
(``alpha_max_min_along_path_N`` of the run's summary).
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hctctrl.model.system import HCTSystem
from hctctrl.sim.campaign import Task, run_many
from hctctrl.sim.config import SimConfig


def sustained(force: float, status: str, force_rms: float | None) -> bool:
    """The sweep's criterion: completed, force RMS <= max(5 N, 5 % of the force)."""
    return (status == "completed" and force_rms is not None and math.isfinite(force_rms)
            and force_rms <= max(5.0, 0.05 * force))


def run_sweep(system: HCTSystem, forces: list[float], base: SimConfig, jobs: int = 1,
              progress: Callable[[int], Any] | None = None) -> list[dict[str, Any]]:
    """One run per force and system (``base`` with the task force replaced)."""
    tasks: list[Task] = [
        (system.description, label,
         dataclasses.replace(base, contact=dataclasses.replace(base.contact, force=f)))
        for f in forces for label in ("hct", "cable_free")]
    rows = []
    for label, config, s in run_many(tasks, jobs, progress):
        force = config.contact.force
        rows.append({"force_N": force, "system": label,
                     "sustained": sustained(force, s["status"], s["force_rms_error_N"]),
                     "force_rms_error_N": s["force_rms_error_N"],
                     "alpha_M_predicted_N": s["alpha_max_min_along_path_N"],
                     "alpha_M_start_N": s["alpha_max_start_N"], "status": s["status"]})
    rows.sort(key=lambda r: (r["system"] != "hct", r["force_N"]))
    return rows


def largest_sustained(rows: list[dict[str, Any]]) -> dict[str, dict[str, float | None]]:
    """Per system: the largest sustained force (below the first failure) and the prediction.

    The prediction is the smallest ``alpha_M_predicted_N`` among the sustained runs.
    """
    out: dict[str, dict[str, float | None]] = {}
    for label in dict.fromkeys(r["system"] for r in rows):
        mine = sorted((r for r in rows if r["system"] == label), key=lambda r: r["force_N"])
        best = None
        preds = []
        for r in mine:
            if not r["sustained"]:
                break
            best = r["force_N"]
            if r["alpha_M_predicted_N"] is not None:
                preds.append(r["alpha_M_predicted_N"])
        out[label] = {"largest_sustained_N": best,
                      "alpha_M_predicted_N": min(preds) if preds else None}
    return out


def write_sweep_csv(path: Path, rows: list[dict[str, Any]]) -> Path:
    """``sweep.csv``: force_N, system, sustained, force_rms_error_N, alpha_M_predicted_N..."""
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return path


def sweep_figure(path: Path, rows: list[dict[str, Any]]) -> Path:
    """Force RMS error against the task force per system, with the predicted alpha_M."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    best = largest_sustained(rows)
    for label, color in (("hct", "C0"), ("cable_free", "C1")):
        mine = [r for r in rows if r["system"] == label]
        f = [r["force_N"] for r in mine]
        e = [r["force_rms_error_N"] if r["force_rms_error_N"] is not None else float("nan")
             for r in mine]
        ax.semilogy(f, e, "o-", color=color, label=f"{label} force RMS error")
        pred = best[label]["alpha_M_predicted_N"]
        if pred is not None:
            ax.axvline(pred, color=color, ls="--", label=f"{label} predicted alpha_M")
        top = best[label]["largest_sustained_N"]
        if top is not None:
            ax.axvline(top, color=color, ls=":", label=f"{label} largest sustained")
    ax.set_xlabel("task force [N]")
    ax.set_ylabel("force RMS error after settling [N]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
