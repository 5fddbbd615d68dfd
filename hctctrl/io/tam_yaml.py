"""Thruster allocation matrices as YAML: ``auv_controllers`` and ``thruster_manager`` layouts.

Written (:func:`to_yaml`) from an :class:`~hctctrl.model.system.HCTSystem`:
the wrench column of every thruster (per newton: force, then moment about the
vehicle frame origin) and, when the system has cables, each cable's column at
the given configuration (``J_c^T(q)`` changes with ``q``; the file says at
which ``q``).

* ``auv_controllers`` (Robotic-Decision-Making-Lab's
  ``thruster_allocation_matrix_controller``): ``tam: {x, y, z, rx, ry, rz}``,
  one list per wrench component over the actuators, ``thrusters: [names]``,
  and a ``NAME_controller`` section with ``min_thrust`` / ``max_thrust`` per
  actuator; body frame x forward, y right, z down (the controller's
  ``base_link_fsd``).
* ``thruster_manager`` (uuv_simulator's ``TAM.yaml``): ``tam:`` the 6 rows
  (Fx, Fy, Fz, Mx, My, Mz) of the matrix in the REP 103 body frame (x forward,
  y left, z up: :mod:`hctctrl.io.frames`), ``thrusters``, ``min_thrust`` and
  ``max_thrust`` lists.

Both files carry an ``hctctrl:`` section naming the frame (``frd`` or
``flu``), the configuration of the cable columns and the source.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.exceptions import ModelError
from hctctrl.io import frames

if TYPE_CHECKING:
    from pathlib import Path

    from hctctrl.io.found import Found, ImportOptions
    from hctctrl.model.system import HCTSystem

#: The formats :func:`to_yaml` writes.
FORMATS = ("auv_controllers", "thruster_manager")


def _list(values: Any) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def actuator_columns(system: HCTSystem, q: FloatArray) -> tuple[list[str], FloatArray, FloatArray,
                                                          FloatArray]:
    """Names, wrench columns (6, n) in the vehicle frame (z down), lower and upper limits.

    Parameters
    ----------
    system : HCTSystem
        The system.
    q : FloatArray
        Configuration the cable columns are taken at (n_q,) [m, rad].
    """
    if system.planar:
        raise ModelError(f"{system.name} is planar; the allocation-matrix formats are for "
                         "spatial vehicles (6 wrench components)")
    cols = [np.asarray(system.thruster_matrix(), dtype=float)]
    if system.n_c:
        cols.append(np.asarray(system.cable_matrix(q), dtype=float))
    lo, hi = system.actuator_bounds()
    n = system.n_t + system.n_c
    names = list(system.actuator_names[:n])
    return names, np.hstack(cols), np.asarray(lo[:n]), np.asarray(hi[:n])


def to_yaml(system: HCTSystem, fmt: str, q: FloatArray) -> str:
    """The YAML text of ``system``'s thrusters (and cables at ``q``) in format ``fmt``.

    Parameters
    ----------
    system : HCTSystem
        The system.
    fmt : str
        Output format.
    q : FloatArray
        Configuration the cable columns are taken at (n_q,) [m, rad].
    """
    if fmt not in FORMATS:
        raise ModelError(f"format {fmt!r} is unknown; use one of {FORMATS}")
    names, w, lo, hi = actuator_columns(system, q)
    frame = "frd" if fmt == "auv_controllers" else "flu"
    if frame == "flu":
        w = frames.wrench_rows(w)
    head = [f"# {system.name}: allocation matrix written by hctctrl export-tam; columns per "
            "newton of each actuator (force, moment about the vehicle origin)",
            "hctctrl:", f"  frame: {frame}", f"  system: {system.name}",
            f"  configuration: {_list(q)}",
            f"  cables: {'[' + ', '.join(names[system.n_t:]) + ']'}"]
    if fmt == "auv_controllers":
        out = [*head, "thruster_allocation_matrix_controller:", "  ros__parameters:",
               "    thrusters: [" + ", ".join(names) + "]", "    tam:"]
        out += [f"      {k}: {_list(w[i])}" for i, k in enumerate(("x", "y", "z", "rx", "ry",
                                                                       "rz"))]
        for n, a, b in zip(names, lo, hi):
            out += [f"{n}_controller:", "  ros__parameters:", f"    thruster: {n}",
                    f"    min_thrust: {float(a)!r}", f"    max_thrust: {float(b)!r}"]
    else:
        out = [*head, "thrusters: [" + ", ".join(names) + "]", "tam:"]
        out += [f"  - {_list(row)}" for row in w]
        out += [f"min_thrust: {_list(lo)}", f"max_thrust: {_list(hi)}"]
    return "\n".join(out) + "\n"


def _find_tam(node: Any) -> tuple[dict[str, Any], Any] | None:
    """The mapping that holds ``tam: {x, y, z, rx, ry, rz}`` (auv_controllers), searched deeply."""
    if isinstance(node, dict):
        tam = node.get("tam")
        if isinstance(tam, dict) and all(k in tam for k in ("x", "y", "z", "rx", "ry", "rz")):
            return node, tam
        for v in node.values():
            hit = _find_tam(v)
            if hit is not None:
                return hit
    return None


def _limits(doc: Any, name: str) -> tuple[Any, Any] | None:
    """``(min_thrust, max_thrust)`` of the auv_controllers section of thruster ``name``."""
    if isinstance(doc, dict):
        if doc.get("thruster") == name and "min_thrust" in doc and "max_thrust" in doc:
            return doc["min_thrust"], doc["max_thrust"]
        for v in doc.values():
            hit = _limits(v, name)
            if hit is not None:
                return hit
    return None


def _matrix(path: Any, where: str, rows: Any, n: int | None) -> FloatArray:
    from hctctrl.io.source import fail

    try:
        m = np.array(rows, dtype=float)
    except (TypeError, ValueError):
        raise fail(path, where, "is not a table of numbers", "write six lists of numbers, "
                   "one per wrench component") from None
    if m.ndim != 2 or m.shape[0] != 6 or (n is not None and m.shape[1] != n):
        raise fail(path, where, f"has shape {m.shape}", "give 6 rows (Fx, Fy, Fz, Mx, My, Mz)"
                   + (f" of {n} columns, one per thruster" if n is not None else ""))
    if not np.all(np.isfinite(m)):
        raise fail(path, where, "has a value that is not finite", "write finite numbers")
    return m


def found_from_yaml(path: str | Path, opts: ImportOptions) -> Found:
    """The thrusters of an ``auv_controllers`` or ``thruster_manager`` TAM, by wrench column.

    Positions are not recoverable from a matrix and are not invented: every
    thruster is given by its column (``Thruster(column=...)``). The frame is
    the file's ``hctctrl: frame`` (files this module writes) or
    ``import.frame``; columns named in ``hctctrl: cables`` (cables at a
    configuration) are not thrusters and are skipped: give the cables in the
    overlay.

    Parameters
    ----------
    path : str or pathlib.Path
        The YAML file.
    opts : ImportOptions
        The import options.
    """
    from pathlib import Path

    from hctctrl.io.found import Found, missing_body, standard_environment
    from hctctrl.io.source import fail, read_text

    try:
        import yaml
    except ImportError:
        raise ModelError("reading a TAM in YAML needs PyYAML; install the extra: pip install "
                         "'hctctrl[import]'") from None
    p = Path(path)
    try:
        doc = yaml.safe_load(read_text(p))
    except yaml.YAMLError as exc:
        raise fail(p, "the file", f"is not valid YAML ({exc})", "fix the syntax there") from None
    info = doc.get("hctctrl", {}) if isinstance(doc, dict) else {}
    frame = opts.frame or (info.get("frame") if isinstance(info, dict) else None)
    cables = set(info.get("cables") or []) if isinstance(info, dict) else set()
    hit = _find_tam(doc)
    if hit is not None:
        section, tam = hit
        names = section.get("thrusters")
        m = _matrix(p, "tam", [tam[k] for k in ("x", "y", "z", "rx", "ry", "rz")], None)
        fmt = "auv_controllers TAM"
        lims = [_limits(doc, n) for n in (names or [])]
    elif isinstance(doc, dict) and "tam" in doc:
        names = doc.get("thrusters")
        m = _matrix(p, "tam", doc["tam"], None)
        fmt = "thruster_manager TAM"
        lo, hi = doc.get("min_thrust"), doc.get("max_thrust")
        n_cols = m.shape[1]
        lims = [((lo[i] if isinstance(lo, list) else lo), (hi[i] if isinstance(hi, list) else hi))
                if lo is not None and hi is not None else None for i in range(n_cols)]
    else:
        raise fail(p, "the file", "has no allocation matrix (no 'tam: {x, y, z, rx, ry, rz}' "
                   "of auv_controllers, no 'tam:' rows of thruster_manager)",
                   "give a TAM file (hctctrl export-tam writes both)")
    n = m.shape[1]
    if names is None:
        names = [f"thruster{i}" for i in range(n)]
    if not isinstance(names, list) or len(names) != n or not all(isinstance(x, str)
                                                                  for x in names):
        raise fail(p, "thrusters", f"= {names!r} does not name the {n} columns",
                   "give one name per column")
    if frame == "flu":
        m = frames.wrench_rows(m)
    thrusters = []
    for i, name in enumerate(names):
        if name in cables:
            continue
        t: dict[str, Any] = {"name": name, "column": m[:, i].tolist()}
        lim = lims[i] if i < len(lims) else None
        if lim is not None:
            t["f_min"], t["f_max"] = float(lim[0]), float(lim[1])
        thrusters.append(t)
    name0 = info.get("system") if isinstance(info, dict) else None
    found = Found(p, fmt, {"name": name0 if isinstance(name0, str) else p.stem,
                           "dimension": "spatial", "thrusters": thrusters,
                           "vehicle": {"name": "vehicle"}})
    found.notes.append(f"imported from {p.name} ({fmt}): thrusters by wrench column "
                       f"(positions are not in a matrix), frame {frame or '?'}")
    if cables & set(names):
        found.notes.append(f"columns {sorted(cables & set(names))} are cables at a "
                           "configuration, not imported: the overlay gives the cables")
    if frame is None:
        found.missing["import.frame"] = ("the matrix's body frame: 'frd' (x forward, y right, "
                                         "z down) or 'flu' (REP 103, z up)")
    unlimited = [t["name"] for t in thrusters if "f_min" not in t]
    if unlimited:
        found.missing["thruster_limits.f_min, thruster_limits.f_max"] = (
            f"thrust limits [N] of {unlimited}; the file gives none")
    standard_environment(found)
    missing_body(found, "allocation matrices")
    return found
