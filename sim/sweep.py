"""Force sweep: the largest task force each system sustains in closed loop, against alpha_M.

For every force of the sweep, both systems (with cables and cable-free) run
the honest loop (perturbed truth, real actuators, navigation sensors) with one
seed. Then, per system, the interval between the largest sustained force
(below the first failure) and the first failure is bisected ``refine`` times,
so the limit is known to ``step / 2**refine`` rather than to the grid step
(50 N is a third of the cable-free limit).

A force ``F`` is *sustained* (:func:`verdict`) when the run completes (no
divergence), its metrics window (after the settling time) covers at least one
lap of the circle, and three criteria hold over that window:

* ``force_band``: the true contact force stays within ``max(5 N, 5 % of F)``
  of ``F`` at every tick (the first version asked the force RMS error to be
  within that bound: a run that lost 12 % of its force for a third of the lap
  passed);
* ``verdict``: the run's verdict (:mod:`hctctrl.sim.verdict`) is ``task_met``
  (the path held, contact kept, the vehicle upright);
* ``infeasible_share``: the allocator found no feasible f_a on at most
  :data:`MAX_INFEASIBLE_SHARE` (5 %) of the ticks (a force held in the band
  while 76 % of the ticks were infeasible, leaning on the least-squares
  fallback, was called sustained before).

A row that is not sustained names every criterion that failed
(``criterion_failed``, e.g. ``infeasible_share`` or ``force_band+verdict``)
and why (``reason``); :func:`largest_sustained` repeats them for the first
unsustained force of each system. Each row also carries the run's largest
roll/pitch excursion ``max_pitch_rad`` (the verdict's ``max_tilt_rad``), its
depth excursion, smallest link-hull clearance and the supervisor's last mode
(:func:`hctctrl.sim.verdict.safety_columns`).

Each run's row carries the alpha_M predictions of
:mod:`hctctrl.sim.executed_capability` (smallest along its path after the settling
time): ``planned`` (nominal model, planned path), ``nominal_static``,
``truth_static`` and ``truth_dynamic`` (at the executed configurations).
:func:`largest_sustained` compares the largest sustained force with the
predictions along *that* run's executed path.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hctctrl.model.description import SystemDescription
from hctctrl.model.system import HCTSystem
from hctctrl.sim.batch import Task, run_many
from hctctrl.sim.config import SimConfig
from hctctrl.sim.executed_capability import PREDICTIONS, executed_capability
from hctctrl.sim.verdict import safety_columns

#: The force error bound of :func:`verdict`: ``max(ABSOLUTE_BOUND, RELATIVE_BOUND * F)`` [N, -].
ABSOLUTE_BOUND = 5.0
RELATIVE_BOUND = 0.05
#: Largest share of the ticks after settling on which the allocation may be infeasible [-].
MAX_INFEASIBLE_SHARE = 0.05
#: What the sweep calls sustained (written to sweep.json).
CRITERION = ("completed, the metrics window covers one lap, |F(t) - F_d| <= max(5 N, 5 % "
             "of F_d) at every tick after the settling time (true contact force), the run's "
             "verdict is task_met, and the allocation is infeasible on at most 5 % of the "
             "ticks after the settling time")
#: |largest sustained / predicted alpha_M - 1| the issue asks for.
MATCH_TOLERANCE = 0.15


def force_bound(force: float) -> float:
    """The largest force error [N] a sustained run of task force ``force`` [N] may show.

    Parameters
    ----------
    force : float
        Task force [N].
    """
    return max(ABSOLUTE_BOUND, RELATIVE_BOUND * force)


@dataclass(frozen=True)
class Verdict:
    """Whether a run sustained its force, and why (``reason``).

    ``criterion`` names the criteria that failed, joined by ``+`` (``force_band``,
    ``verdict``, ``infeasible_share``; ``status``, ``window`` or ``no_force``
    for a run that could not be judged), empty when sustained.
    """

    sustained: bool
    reason: str
    criterion: str = ""


def verdict(force: float, status: str, max_force_error: float | None, window: float,
            lap: float, infeasible_share: float | None = None, run_verdict: str | None = None,
            run_reason: str = "") -> Verdict:
    """The sweep's criterion (module notes).

    Parameters
    ----------
    force : float
        Task force [N].
    status : str
        The run's status (``"completed"`` or ``"diverged: ..."``).
    max_force_error : float or None
        Largest ``|F - F_d|`` after the settling time [N] (NaN or None: no tick there).
    window : float
        Length of the metrics window (simulated time after settling) [s].
    lap : float
        Duration of one lap of the circle [s].
    infeasible_share : float, optional
        Share of the ticks after settling with an infeasible allocation [-]
        (None: the criterion is not checked).
    run_verdict : str, optional
        The run's verdict (:data:`hctctrl.sim.verdict.VERDICTS`; None: not checked).
    run_reason : str
        The run's verdict reason (quoted when the verdict fails).
    """
    if status != "completed":
        return Verdict(False, status, "status")
    if window < lap:
        return Verdict(False, f"the window after settling ({max(window, 0.0):g} s) is shorter "
                              f"than a lap ({lap:g} s)", "window")
    if max_force_error is None or not math.isfinite(max_force_error):
        return Verdict(False, "no force error after settling", "no_force")
    bound = force_bound(force)
    failed: list[tuple[str, str]] = []
    if max_force_error > bound:
        failed.append(("force_band",
                       f"force lost: max error {max_force_error:.3g} N > {bound:.3g} N"))
    if run_verdict is not None and run_verdict != "task_met":
        failed.append(("verdict", f"verdict {run_verdict}: {run_reason}"))
    if infeasible_share is not None and not infeasible_share <= MAX_INFEASIBLE_SHARE:
        failed.append(("infeasible_share",
                       f"infeasible on {100 * infeasible_share:.3g} % of the ticks after "
                       f"settling > {100 * MAX_INFEASIBLE_SHARE:g} %"))
    if failed:
        return Verdict(False, "; ".join(r for _, r in failed), "+".join(c for c, _ in failed))
    extra = ("" if infeasible_share is None
             else f", infeasible on {100 * infeasible_share:.3g} % of the ticks")
    return Verdict(True, f"max error {max_force_error:.3g} N <= {bound:.3g} N{extra}")


def sweep_run(desc: SystemDescription, label: str, config: SimConfig) -> dict[str, Any]:
    """One run of the sweep: its summary and the smallest alpha_M of each prediction.

    ``label == "cable_free"`` runs ``desc`` without its cables. The summary
    gains ``predicted_min_N`` (prediction -> smallest alpha_M after settling,
    :mod:`hctctrl.sim.executed_capability`) and
    ``infeasible_share_after_settling`` (share of the ticks after settling
    with an infeasible allocation, NaN without such ticks).

    Parameters
    ----------
    desc : SystemDescription
        The system description.
    label : str
        ``hct``, or ``cable_free`` for the system without its cables.
    config : SimConfig
        The run's configuration.
    """
    from hctctrl.sim.loop import build  # in the worker process

    system = HCTSystem(desc)
    if label == "cable_free":
        system = system.without_cables()
    loop = build(system, config, None, label)
    result = loop.run()
    summary = dict(result.summary)
    after = result.log["t"] >= config.settle_time()
    summary["infeasible_share_after_settling"] = (
        float(np.mean(~result.log["feasible"][after])) if after.any() else math.nan)
    if result.log["t"].size and result.log["t"][-1] >= config.settle_time():
        cap = executed_capability(system, loop.truth, result.log, loop.q0, config.task.radius,
                                  config.settle_time(), config.current, loop.frame)
        summary["predicted_min_N"] = cap.smallest()
    else:
        summary["predicted_min_N"] = {name: math.nan for name in PREDICTIONS}
    return summary


def _row(label: str, config: SimConfig, s: dict[str, Any]) -> dict[str, Any]:
    force = config.contact.force
    window = s["simulated_time_s"] - s["settling_time_s"]
    v = verdict(force, s["status"], s["max_force_error_N"], window, config.task.period,
                s["infeasible_share_after_settling"], s["verdict"], s["verdict_reason"])
    row: dict[str, Any] = {
        "force_N": force, "system": label, "sustained": v.sustained,
        "supervisor": config.supervisor is not None,
        "verdict": s["verdict"],
        "infeasible_share": s["infeasible_share_after_settling"],
        **safety_columns(s),
        "force_rms_error_N": s["force_rms_error_N"],
        "max_force_error_N": s["max_force_error_N"], "force_bound_N": force_bound(force),
        # the issue's column: the capability tools' alpha_M (nominal model) at the executed
        # configurations, smallest after settling
        "alpha_M_predicted_N": s["predicted_min_N"]["nominal_static"],
    }
    for name in PREDICTIONS:
        row[f"alpha_M_{name}_N"] = s["predicted_min_N"][name]
    row.update({"alpha_M_start_N": s["alpha_max_start_N"],
                "infeasible_ticks": s["infeasible_ticks"], "status": s["status"],
                "criterion_failed": v.criterion, "reason": v.reason, "seed": config.seed})
    row.update({f"perturb.{k}": float(f) for k, f in sorted(config.perturb)})
    return row


def _config(base: SimConfig, force: float) -> SimConfig:
    return dataclasses.replace(base, contact=dataclasses.replace(base.contact, force=force))


def _bracket(rows: list[dict[str, Any]], label: str) -> tuple[float, float] | None:
    """(largest sustained below the first failure, first failure) of ``label``, or None."""
    mine = sorted((r for r in rows if r["system"] == label), key=lambda r: r["force_N"])
    best = None
    for r in mine:
        if not r["sustained"]:
            return (best, r["force_N"]) if best is not None else None
        best = r["force_N"]
    return None


def run_sweep(system: HCTSystem, forces: list[float], base: SimConfig, client: Any = None,
              progress: Callable[[int], Any] | None = None, refine: int = 3,
              done: list[dict[str, Any]] | None = None,
              on_row: Callable[[dict[str, Any]], Any] | None = None) -> list[dict[str, Any]]:
    """Rows of every run: the grid ``forces`` [N], then ``refine`` bisections per system.

    Parameters
    ----------
    system : HCTSystem
        The nominal planar system with cables (its cable-free version is the other system).
    forces : list of float
        The grid of task forces [N], increasing.
    base : SimConfig
        Configuration of every run (its task force is replaced).
    client : distributed.Client or None
        Where the runs are made (:func:`hctctrl.sim.batch.batch_client`); None:
        in this process.
    progress : callable, optional
        ``progress(1)`` after each run.
    refine : int
        Bisection steps between the largest sustained force and the first failure.
    done : list of dict, optional
        Rows of runs already made (of an interrupted sweep with the same
        settings): a run of the same system and force is not made again (the
        bisection, which follows from the rows, takes the same steps).
    on_row : callable, optional
        ``on_row(row)`` as each new run finishes.
    """
    labels = ("hct", "cable_free")
    rows: list[dict[str, Any]] = []
    # a run already made is taken when its step of the sweep comes (not all at the start:
    # each bisection step follows from the rows of the steps before it only)
    have = {(r["system"], r["force_N"]): r for r in done or []}

    def run_new(tasks: list[Task]) -> None:
        rows.extend(have[k] for k in ((t[1], t[2].contact.force) for t in tasks) if k in have)
        tasks = [t for t in tasks if (t[1], t[2].contact.force) not in have]
        rows.extend(_row(*r) for r in run_many(
            tasks, sweep_run, client, progress,
            on_done=None if on_row is None else (lambda *r: on_row(_row(*r)))))

    run_new([(system.description, label, _config(base, f)) for f in forces for label in labels])
    for _ in range(refine):
        tasks = []
        for label in labels:
            br = _bracket(rows, label)
            if br is not None:
                tasks.append((system.description, label, _config(base, 0.5 * (br[0] + br[1]))))
        if not tasks:
            break
        run_new(tasks)
    rows.sort(key=lambda r: (r["system"] != "hct", r["force_N"]))
    return rows


def _extreme(rows: list[dict[str, Any]], key: str, pick: Callable[..., float]) -> float | None:
    """``pick`` (min or max) of the finite ``key`` of ``rows``; None without any."""
    values = [r[key] for r in rows if r.get(key) is not None and math.isfinite(r[key])]
    return float(pick(values)) if values else None


def largest_sustained(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per system: the largest sustained force (below the first failure) against alpha_M.

    ``alpha_M_<prediction>_N`` is the smallest alpha_M along the executed
    path of the run at the largest sustained force; ``match_<prediction>``
    is ``largest / predicted - 1``; ``first_failure_N`` the smallest force
    that was not sustained (the limit lies between the two), with the
    criteria that failed there (``first_failure_criterion``) and why
    (``first_failure_reason``); ``max_pitch_rad`` is the largest roll/pitch
    excursion of any of the system's runs, at ``max_pitch_force_N``;
    ``max_depth_excursion_m`` and ``min_clearance_m`` the worst of its runs.

    Parameters
    ----------
    rows : list[dict[str, Any]]
        One dict per run.
    """
    out: dict[str, dict[str, Any]] = {}
    for label in dict.fromkeys(r["system"] for r in rows):
        mine = sorted((r for r in rows if r["system"] == label), key=lambda r: r["force_N"])
        best: dict[str, Any] | None = None
        fail: dict[str, Any] | None = None
        for r in mine:
            if not r["sustained"]:
                fail = r
                break
            best = r
        pitched = [r for r in mine if r.get("max_pitch_rad") is not None
                   and math.isfinite(r["max_pitch_rad"])]
        worst = max(pitched, key=lambda r: r["max_pitch_rad"]) if pitched else None
        entry: dict[str, Any] = {
            "largest_sustained_N": None if best is None else best["force_N"],
            "first_failure_N": None if fail is None else fail["force_N"],
            "first_failure_criterion": None if fail is None else fail.get("criterion_failed"),
            "first_failure_reason": None if fail is None else fail.get("reason"),
            "max_pitch_rad": None if worst is None else worst["max_pitch_rad"],
            "max_pitch_force_N": None if worst is None else worst["force_N"],
            "max_depth_excursion_m": _extreme(mine, "max_depth_excursion_m", max),
            "min_clearance_m": _extreme(mine, "min_clearance_m", min)}
        for name in PREDICTIONS:
            pred = None if best is None else best[f"alpha_M_{name}_N"]
            ok = pred is not None and math.isfinite(pred) and pred > 0
            entry[f"alpha_M_{name}_N"] = pred if ok else None
            entry[f"match_{name}"] = (best["force_N"] / pred - 1.0  # type: ignore[index]
                                      if ok else None)
        out[label] = entry
    return out


def write_sweep_csv(path: Path, rows: list[dict[str, Any]]) -> Path:
    """``sweep.csv``: force_N, system, sustained, force_rms_error_N, alpha_M_predicted_N...

    Parameters
    ----------
    path : Path
        CSV file to write.
    rows : list[dict[str, Any]]
        One dict per run.
    """
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return path


def sweep_figure(path: Path, rows: list[dict[str, Any]]) -> Path:
    """Per system: the largest force error against the task force, the bound, the predictions.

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

    best = largest_sustained(rows)
    labels = list(best)
    fig, axes = plt.subplots(1, len(labels), figsize=(6 * len(labels), 4.2), squeeze=False)
    styles = {"planned": ("C7", "-."), "nominal_static": ("C0", "--"),
              "truth_static": ("C2", "--"), "truth_dynamic": ("C3", ":")}
    for ax, label in zip(axes[0], labels):
        mine = sorted((r for r in rows if r["system"] == label), key=lambda r: r["force_N"])
        f = [r["force_N"] for r in mine]
        e = [r["max_force_error_N"] if r["max_force_error_N"] is not None
             and math.isfinite(r["max_force_error_N"]) else float("nan") for r in mine]
        ok = [r["sustained"] for r in mine]
        ax.semilogy(f, e, "-", color="0.6", lw=1)
        ax.semilogy([x for x, k in zip(f, ok) if k], [y for y, k in zip(e, ok) if k], "o",
                    color="C0", label="sustained")
        ax.semilogy([x for x, k in zip(f, ok) if not k], [y for y, k in zip(e, ok) if not k],
                    "x", color="C3", label="not sustained")
        ax.semilogy(f, [force_bound(x) for x in f], "k-", lw=0.8, label="bound max(5 N, 5 %)")
        b = best[label]
        top = b["largest_sustained_N"]
        if top is not None:
            ax.axvline(top, color="k", lw=2, label=f"largest sustained {top:.0f} N")
        for name, (color, ls) in styles.items():
            pred = b[f"alpha_M_{name}_N"]
            if pred is not None:
                ax.axvline(pred, color=color, ls=ls,
                           label=f"alpha_M {name.replace('_', ' ')} {pred:.0f} N")
        ax.set_title(label)
        ax.set_xlabel("task force F_d [N]")
        ax.set_ylabel("max |F - F_d| after settling [N]")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
