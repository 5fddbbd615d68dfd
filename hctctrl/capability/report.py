"""CSV and figure of the force range along a path (the paper's Fig. 9)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from hctctrl.capability.paths import CirclePath

Results = dict[str, tuple[np.ndarray, np.ndarray, list[str], list[str]]]


def write_capability_csv(path: str | Path, circle: CirclePath, results: Results) -> Path:
    """Write one row per path point: angle, q, x_e and alpha/binding per system."""
    p = Path(path)
    labels = list(results)
    n_q = circle.q.shape[1]
    with p.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        head = ["angle_deg"] + [f"q{i}" for i in range(n_q)] + ["x_e", "z_e"]
        for lab in labels:
            head += [f"{lab}_alpha_min_N", f"{lab}_alpha_max_N", f"{lab}_binding_min",
                     f"{lab}_binding_max"]
        w.writerow(head)
        for i in range(circle.q.shape[0]):
            row: list[object] = [f"{np.degrees(circle.angle[i]):.4f}"]
            row += [f"{v:.9f}" for v in circle.q[i]] + [f"{v:.9f}" for v in circle.x_e[i]]
            for lab in labels:
                amin, amax, bmin, bmax = results[lab]
                row += [f"{amin[i]:.6f}", f"{amax[i]:.6f}", bmin[i], bmax[i]]
            w.writerow(row)
    return p


def capability_figure(
    path: str | Path, circle: CirclePath, results: Results, task: float = 150.0
) -> Path:
    """Two panels in the manner of Fig. 9: (a) cable-free, (b) HCT; task level marked.

    Needs matplotlib (``pip install hctctrl[plot]``).
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise ImportError("the figure needs matplotlib: pip install 'hctctrl[plot]'") from exc
    deg = np.degrees(circle.angle)
    order: list[str] = [k for k in ("cable_free", "hct") if k in results] or list(results)
    titles = {"cable_free": "(a) cable-free UVMS", "hct": "(b) HCT-actuated UVMS"}
    fig, axes = plt.subplots(1, len(order), figsize=(5.5 * len(order), 4.0), squeeze=False)
    for ax, lab in zip(axes[0], order):
        amin, amax, _, _ = results[lab]
        ax.plot(deg, amax, label=r"$\alpha_M$", color="tab:blue")
        ax.plot(deg, amin, label=r"$\alpha_m$", color="tab:orange")
        ax.axhline(task, color="k", ls="--", lw=1, label=f"task {task:g} N")
        ax.axhline(0.0, color="0.6", lw=0.8)
        bad = ~(amax >= task) | ~(amin <= task)
        if bad.any():
            ax.fill_between(deg, 0, 1, where=bad, transform=ax.get_xaxis_transform(),
                            color="tab:red", alpha=0.12, label="task infeasible")
        ax.set_title(titles.get(lab, lab))
        ax.set_xlabel("position on the circle [deg]")
        ax.set_ylabel(r"force along $s$ [N]")
        ax.set_xlim(deg[0], deg[-1])
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    p = Path(path)
    fig.savefig(p, dpi=110)
    plt.close(fig)
    return p
