"""Planar sections of an H-polytope (to draw a spatial F_e), and their figure.

A 3-D force set ``F_e = {f : C^T f <= d}`` is drawn as polygons: its
intersection with the plane ``f = origin + a u + b v`` is the 2-D polytope
``{(a, b) : (C^T u) a + (C^T v) b <= d - C^T origin}``, whose vertices are the
feasible pairwise intersections of its edge lines (exact; sorted by angle).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import FloatArray
from hctctrl.capability.polytope import HPolytope


def section_polygon(poly: HPolytope, origin: ArrayLike, u: ArrayLike, v: ArrayLike,
                    tol: float = 1e-9) -> FloatArray:
    """Vertices (k, 2) in plane coordinates ``(a, b)`` of ``poly`` cut by a plane [N].

    Parameters
    ----------
    poly : HPolytope
        A bounded polytope in ``R^n`` (``normals @ f <= offsets``).
    origin, u, v : array_like
        A point of the plane and two orthonormal directions in it (n,).
    tol : float
        Feasibility tolerance, relative to the offsets' scale.

    Returns
    -------
    numpy.ndarray
        Counter-clockwise vertices; empty (0, 2) if the plane misses the set.
    """
    c = np.asarray(poly.normals, dtype=float)
    o = np.asarray(origin, dtype=float)
    a2 = np.stack([c @ np.asarray(u, dtype=float), c @ np.asarray(v, dtype=float)], axis=1)
    b2 = np.asarray(poly.offsets, dtype=float) - c @ o
    scale = max(1.0, float(np.max(np.abs(b2)))) if b2.size else 1.0
    i, j = np.triu_indices(len(b2), 1)
    det = a2[i, 0] * a2[j, 1] - a2[i, 1] * a2[j, 0]
    ok = np.abs(det) > 1e-12 * np.linalg.norm(a2[i], axis=1) * np.linalg.norm(a2[j], axis=1)
    i, j, det = i[ok], j[ok], det[ok]
    x = (b2[i] * a2[j, 1] - b2[j] * a2[i, 1]) / det
    y = (a2[i, 0] * b2[j] - a2[j, 0] * b2[i]) / det
    pts = np.stack([x, y], axis=1)
    if pts.size:
        pts = pts[np.all(pts @ a2.T <= b2 + tol * scale, axis=1)]
    if not len(pts):
        return np.zeros((0, 2))
    pts = np.unique(np.round(pts, 9), axis=0)
    centre = pts.mean(axis=0)
    order = np.argsort(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))
    return pts[order]


def sets_to_draw(systems: dict[str, tuple[Any, Any]]) -> tuple[dict[str, HPolytope], str]:
    """F_e of each ``label -> (system, q)``, leaving out those whose F_q is flat at ``q``.

    A flat F_q (zero-width, parallel or too few actuators, e.g. the cable-free
    variant of a vehicle whose thrusters are all parallel) has no F_e section to
    draw; it is said in the returned note instead of stopping the caller (whose
    runs are done by then).

    Parameters
    ----------
    systems : dict
        Label -> (HCTSystem, configuration (n_q,) [m, rad]).

    Returns
    -------
    sets : dict
        Label -> F_e of the systems that have one.
    note : str
        ``""``, or e.g. ``"cable-free: F_q is flat (rank 5 < n_q = 9), no section"``.
    """
    import re

    from hctctrl.capability.force_sets import end_effector_force_set
    from hctctrl.exceptions import FlatForceSet

    sets: dict[str, HPolytope] = {}
    flat = []
    for label, (system, q) in systems.items():
        try:
            sets[label] = end_effector_force_set(system, q)
        except FlatForceSet as exc:
            rank = re.search(r"rank \d+ < n_q = \d+", str(exc))
            flat.append(f"{label}: F_q is flat" + (f" ({rank.group(0)})" if rank else ""))
    return sets, (", ".join(flat) + ", no section") if flat else ""


def force_set_sections_figure(path: str | Path, sets: dict[str, HPolytope], force: float,
                              title: str = "") -> Path:
    """Two sections of spatial F_e sets, overlaid per set, written as a PNG.

    The vertical x-z plane (``f_y = 0``) and the horizontal plane of the task
    force (``f_z = -force``, z down) [N].

    Parameters
    ----------
    path : str or pathlib.Path
        PNG file to write.
    sets : dict
        Label -> F_e (n_e = 3), e.g. ``{"HCT (with cables)": ..., "thrusters only": ...}``.
    force : float
        Task force along ``s = (0, 0, -1)`` (up) [N].
    title : str
        Figure title.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise ImportError("the figure needs matplotlib: pip install 'hctctrl[plot]'") from exc
    ex, ey, ez = np.eye(3)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6))
    planes = [
        (axes[0], np.zeros(3), ex, -ez, "f_x [N]", "-f_z [N] (up)",
         "vertical section f_y = 0"),
        (axes[1], -force * ez, ex, ey, "f_x [N]", "f_y [N]",
         f"horizontal section at the task force, -f_z = {force:g} N"),
    ]
    colors = ["tab:blue", "tab:red", "tab:green", "tab:purple"]
    for ax, origin, u, v, xl, yl, name in planes:
        for (label, poly), col in zip(sets.items(), colors):
            pts = section_polygon(poly, origin, u, v)
            if len(pts):
                closed = np.vstack([pts, pts[:1]])
                ax.fill(closed[:, 0], closed[:, 1], color=col, alpha=0.15)
                ax.plot(closed[:, 0], closed[:, 1], color=col, label=label)
            else:
                ax.plot([], [], color=col, label=f"{label} (plane misses F_e)")
        if name.startswith("vertical"):
            ax.axhline(force, color="k", ls="--", lw=1, label=f"task {force:g} N up")
        ax.plot([0.0], [0.0], "k+", ms=10)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(name, fontsize=10)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
