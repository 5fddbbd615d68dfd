"""Monte-Carlo campaigns: many perturbed runs of a system and its cable-free version.

Each run draws its own true system from the dispersions (:mod:`hctctrl.sim.truth`)
with its seed, and runs the honest loop (real actuators, navigation sensors,
the disturbance filter) on the nominal model. :func:`run_campaign` returns
one row per run and system; :func:`summarize_campaign` the median and 95th
percentile of each metric per system and the divergence count.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from hctctrl.model.description import SystemDescription
from hctctrl.model.system import HCTSystem
from hctctrl.sim.batch import Task, run_many
from hctctrl.sim.config import SimConfig
from hctctrl.sim.verdict import VERDICTS, VerdictThresholds, safety_columns

#: A run whose roll or pitch left its start by this much turned the vehicle over [rad]
#: (the verdict's ``max_tilt``, :class:`hctctrl.sim.verdict.VerdictThresholds`).
TURNED_OVER = VerdictThresholds().max_tilt

#: Metrics of a campaign row (from the run's summary).
METRICS = ("force_rms_error_N", "position_rms_error_m", "max_force_error_N", "infeasible_ticks")


def run_summary(desc: SystemDescription, label: str, config: SimConfig) -> dict[str, Any]:
    """The summary of one run of ``desc`` (``label == "cable_free"``: without its cables).

    Parameters
    ----------
    desc : SystemDescription
        The system description.
    label : str
        ``hct``, or ``cable_free`` for the system without its cables.
    config : SimConfig
        The run's configuration.
    """
    from hctctrl.sim.runner import run  # in the worker process

    system = HCTSystem(desc)
    if label == "cable_free":
        system = system.without_cables()
    return run(system, config, label).summary


def _row(label: str, config: SimConfig, s: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"seed": config.seed, "system": label,
                           "force_N": config.contact.force, "duration_s": config.total_time()}
    for m in METRICS:
        row[m] = s[m]
    row["diverged"] = s["status"] != "completed"
    row["status"] = s["status"]
    row["verdict"] = s["verdict"]
    row["verdict_reason"] = s.get("verdict_reason", "")
    row["supervisor"] = config.supervisor is not None
    row.update(safety_columns(s))
    row["real_time_factor"] = s["real_time_factor"]
    row.update({f"perturb.{k}": float(v) for k, v in sorted(config.perturb)})
    row.update({f"truth.{k}": v for k, v in s["truth"]["parameters"].items()})
    return row


def run_campaign(system: HCTSystem, runs: int, seed: int, base: SimConfig, client: Any = None,
                 progress: Callable[[int], Any] | None = None,
                 done: list[dict[str, Any]] | None = None,
                 on_row: Callable[[dict[str, Any]], Any] | None = None) -> list[dict[str, Any]]:
    """``runs`` perturbed runs (seeds from ``seed`` on) of ``system`` and its cable-free one.

    Each row holds the seed, the system, the task force, the run's length,
    the error metrics, the status and verdict, the real-time factor, the
    ``--perturb`` factors (``perturb.*``) and the truth's drawn parameters
    (``truth.*``). The rows depend on the seeds only, not on where or in which
    order the runs are made.

    Parameters
    ----------
    system : HCTSystem
        The nominal planar system (with cables).
    runs : int
        Number of seeds.
    seed : int
        First seed.
    base : SimConfig
        Configuration of every run (its ``seed`` is replaced).
    client : distributed.Client or None
        Where the runs are made (:func:`hctctrl.sim.batch.batch_client`); None:
        in this process.
    progress : callable, optional
        ``progress(1)`` after each run.
    done : list of dict, optional
        Rows of runs already made (of an interrupted campaign with the same
        settings): those runs are not made again, their rows are returned.
    on_row : callable, optional
        ``on_row(row)`` as each new run finishes.

    Returns
    -------
    list of dict
        One row per seed and system, by seed, HCT first.
    """
    have = {(r["seed"], r["system"]) for r in done or []}
    tasks: list[Task] = [(system.description, label, dataclasses.replace(base, seed=seed + i))
                         for i in range(runs) for label in ("hct", "cable_free")
                         if (seed + i, label) not in have]
    rows = list(done or [])
    rows += [_row(*r) for r in run_many(
        tasks, run_summary, client, progress,
        on_done=None if on_row is None else (lambda *r: on_row(_row(*r))))]
    rows.sort(key=lambda r: (r["seed"], r["system"] != "hct"))
    return rows


def _stats(values: list[float]) -> dict[str, float | None]:
    x = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if not x.size:
        return {"median": None, "p95": None}
    return {"median": float(np.median(x)), "p95": float(np.percentile(x, 95))}


def _finite(rows: list[dict[str, Any]], key: str) -> list[float]:
    return [float(r[key]) for r in rows if r.get(key) is not None and math.isfinite(r[key])]


def _safety(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The worst pitch, depth excursion and clearance of ``rows``; runs turned over, in the hull."""
    pitch, sink = _finite(rows, "max_pitch_rad"), _finite(rows, "max_depth_excursion_m")
    gap = _finite(rows, "min_clearance_m")
    return {"max_pitch_rad": max(pitch) if pitch else None,
            "turned_over": sum(p >= TURNED_OVER for p in pitch),
            "max_depth_excursion_m": max(sink) if sink else None,
            "min_clearance_m": min(gap) if gap else None,
            "arm_in_hull": sum(g < 0.0 for g in gap)}


def summarize_campaign(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per system: median and p95 of each metric, runs, divergences, verdict counts, safety.

    The safety entries: ``max_pitch_rad`` (the largest roll/pitch excursion
    of any run [rad]), ``turned_over`` (runs with one of at least
    :data:`TURNED_OVER`), ``max_depth_excursion_m`` [m], ``min_clearance_m``
    (the smallest link-hull clearance of any run [m]) and ``arm_in_hull``
    (runs with a negative one).

    Parameters
    ----------
    rows : list[dict[str, Any]]
        One dict per run.
    """
    out: dict[str, Any] = {}
    for label in dict.fromkeys(r["system"] for r in rows):
        mine = [r for r in rows if r["system"] == label]
        out[label] = {m: _stats([r[m] for r in mine]) for m in METRICS}
        out[label]["runs"] = len(mine)
        out[label]["diverged"] = int(sum(bool(r["diverged"]) for r in mine))
        out[label]["verdicts"] = {v: sum(r.get("verdict") == v for r in mine) for v in VERDICTS}
        out[label].update(_safety(mine))
    return out


def system_rows(stats: dict[str, Any]) -> list[dict[str, Any]]:
    """:func:`summarize_campaign` as one flat row per system (the Parquet summary).

    Columns: ``system``, ``runs``, ``diverged``, ``verdict.<verdict>`` (counts)
    and ``<metric>.median``, ``<metric>.p95``.

    Parameters
    ----------
    stats : dict[str, Any]
        What :func:`summarize_campaign` returns.
    """
    out = []
    for label, st in stats.items():
        row: dict[str, Any] = {"system": label, "runs": st["runs"], "diverged": st["diverged"]}
        row.update({k: st.get(k) for k in ("max_pitch_rad", "turned_over",
                                            "max_depth_excursion_m", "min_clearance_m",
                                            "arm_in_hull")})
        row.update({f"verdict.{v}": n for v, n in st["verdicts"].items()})
        for m in METRICS:
            row.update({f"{m}.{q}": st[m][q] for q in ("median", "p95")})
        out.append(row)
    return out


def write_campaign_csv(path: Path, rows: list[dict[str, Any]]) -> Path:
    """One row per run and system; the truth's drawn parameters as ``truth.*`` columns.

    Parameters
    ----------
    path : Path
        CSV file to write.
    rows : list[dict[str, Any]]
        One dict per run.
    """
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    return path


def campaign_figure(path: Path, rows: list[dict[str, Any]]) -> Path:
    """Distributions of the force and path RMS errors per system (matplotlib, [demo] extra).

    Parameters
    ----------
    path : Path
        Figure file to write.
    rows : list[dict[str, Any]]
        One dict per run.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = list(dict.fromkeys(r["system"] for r in rows))
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, key, unit in ((axes[0], "force_rms_error_N", "N"),
                          (axes[1], "position_rms_error_m", "m")):
        # a log axis takes only finite positive values: a run shorter than the settling
        # time has NaN metrics, and an axis without any value is labelled, not log-scaled
        data = [[float(r[key]) for r in rows if r["system"] == lb and r[key] is not None
                 and np.isfinite(r[key]) and r[key] > 0] for lb in labels]
        ax.boxplot(data, showfliers=True)
        ax.set_xticks(range(1, len(labels) + 1), labels)
        for i, d in enumerate(data):
            ax.plot(np.full(len(d), i + 1.0), d, ".", alpha=0.5)
        if any(data):
            ax.set_yscale("log")
        else:
            ax.text(0.5, 0.5, "no values (runs shorter than the settling time?)",
                    ha="center", va="center", transform=ax.transAxes)
        ax.set_ylabel(f"{key} [{unit}]")
    fig.suptitle(f"campaign: {len(rows) // max(1, len(labels))} perturbed runs per system")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
