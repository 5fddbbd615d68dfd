"""PX4 control-allocation parameters in and out (``CA_ROTOR*``), FRD body frame like hctctrl.

Read: a QGroundControl ``.params`` file (``vehicle component NAME VALUE type``
lines) or an airframe script (``param set-default NAME VALUE`` / ``param set``).
``CA_ROTOR_COUNT`` rotors, each with position ``CA_ROTORn_PX/PY/PZ`` [m] and
thrust axis ``CA_ROTORn_AX/AY/AZ`` (normalised) in PX4's body frame, which is
hctctrl's (x forward, y right, z down): no conversion. A rotor is *listed*
when the file sets any ``CA_ROTORn_*`` parameter; the ones it does not set
take PX4's parameter defaults (position 0, axis (0, 0, -1), ``KM`` 0.05, ``CT``
6.5), named in the notes.

PX4's effectiveness column of rotor n (``ActuatorEffectivenessRotors``) is
``CT (p x a - KM a)`` for the moments and ``CT a`` for the forces; hctctrl's
thrust is in newtons, so its column per newton is ``(a, p x a - KM a)``:
a rotor with ``KM = 0`` becomes a thruster with position ``p`` and direction
``a``, one with ``KM != 0`` a thruster given by that column. Limits:
PX4 commands are normalised, so thrust limits come from the overlay;
``CA_R_REV`` (bit n set: rotor n reversible) sets ``f_min = 0`` for the rotors
that cannot reverse.

Write: :func:`to_params` gives the ``param set-default`` lines of a
description's thrusters: ``KM = 0`` for a thruster given by position and
direction; a thruster given by its column ``(a, m)`` (unit ``a``) becomes
``KM = -m . a`` and ``p = a x (m + KM a)``, the point of its line nearest the
origin, which PX4's formula maps back to the same column.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hctctrl.exceptions import ModelError
from hctctrl.io.found import Found, missing_body, standard_environment
from hctctrl.io.source import fail, read_text

if TYPE_CHECKING:
    from hctctrl.model.description import SystemDescription

#: PX4's defaults of the per-rotor parameters (PX4 module control_allocator).
DEFAULTS = {"PX": 0.0, "PY": 0.0, "PZ": 0.0, "AX": 0.0, "AY": 0.0, "AZ": -1.0, "KM": 0.05,
            "CT": 6.5}

_SET = re.compile(r"^\s*param\s+set(?:-default)?\s+(\S+)\s+(\S+)")
_ROTOR = re.compile(r"^CA_ROTOR(\d+)_(PX|PY|PZ|AX|AY|AZ|KM|CT|TILT)$")


def read_params(path: Path | str) -> dict[str, tuple[str, int]]:
    """``NAME -> (value text, line)`` of a ``.params`` file or an airframe script.

    Parameters
    ----------
    path : Path | str
        File path.
    """
    p = Path(path)
    out: dict[str, tuple[str, int]] = {}
    script = None
    for i, raw in enumerate(read_text(p).splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        for part in (s.strip() for s in line.split(";")):
            m = _SET.match(part)
            if m:
                script = True
                out[m.group(1)] = (m.group(2), i)
                continue
            cols = part.split()
            if script is None and len(cols) >= 4 and re.fullmatch(r"[A-Z][A-Z0-9_]+", cols[2]):
                out[cols[2]] = (cols[3], i)
    return out


def _number(p: Path, name: str, entry: tuple[str, int]) -> float:
    text, line = entry
    try:
        v = float(text)
    except ValueError:
        raise fail(p, f"line {line}: {name}", f"value {text!r} is not a number",
                   f"write a number (e.g. {name} 0.25); shell variables are not expanded") \
            from None
    if not np.isfinite(v):
        raise fail(p, f"line {line}: {name}", f"value {text!r} is not finite", "write a number")
    return v


def found_from_params(path: Path | str) -> Found:
    """The thrusters of a PX4 parameter file or airframe script (hctctrl's frame: FRD).

    Parameters
    ----------
    path : Path | str
        File path.
    """
    p = Path(path)
    params = read_params(p)
    if "CA_ROTOR_COUNT" not in params:
        raise fail(p, "CA_ROTOR_COUNT", "is not set", "a PX4 control-allocation file sets "
                   "CA_ROTOR_COUNT and CA_ROTORn_PX ... (QGroundControl: Parameters > Save to "
                   "file)")
    count_f = _number(p, "CA_ROTOR_COUNT", params["CA_ROTOR_COUNT"])
    count = int(count_f)
    if count != count_f or count < 1:
        raise fail(p, f"line {params['CA_ROTOR_COUNT'][1]}: CA_ROTOR_COUNT", f"is {count_f:g}",
                   "give the number of rotors, a positive integer")
    listed = {int(m.group(1)) for n in params if (m := _ROTOR.match(n))}
    absent = [i for i in range(count) if i not in listed]
    if absent:
        raise fail(p, f"line {params['CA_ROTOR_COUNT'][1]}: CA_ROTOR_COUNT", f"is {count} but "
                   f"the file lists no parameter of rotor(s) {absent} (it lists "
                   f"{sorted(listed) or 'none'})", "set CA_ROTOR_COUNT to the rotors the file "
                   "describes, or add their CA_ROTORn_PX/PY/PZ and AX/AY/AZ")
    rev_bits = int(_number(p, "CA_R_REV", params["CA_R_REV"])) if "CA_R_REV" in params else 0
    thrusters, defaulted, km_rotors = [], [], {}
    for i in range(count):
        v: dict[str, float] = {}
        for k, d in DEFAULTS.items():
            name = f"CA_ROTOR{i}_{k}"
            if name in params:
                v[k] = _number(p, name, params[name])
            else:
                v[k] = d
                defaulted.append(f"{name}={d:g}")
        a = np.array([v["AX"], v["AY"], v["AZ"]])
        norm = float(np.linalg.norm(a))
        if norm < 1e-12:
            raise fail(p, f"CA_ROTOR{i}_AX/AY/AZ", "is the zero vector, so rotor "
                       f"{i} has no thrust direction (PX4 ignores it)",
                       "give the thrust axis, e.g. CA_ROTOR{i}_AX 1")
        a = a / norm
        p_i = np.array([v["PX"], v["PY"], v["PZ"]])
        t: dict[str, Any] = {"name": f"rotor{i}"}
        if v["KM"] != 0.0:  # a reaction torque: the column form carries it
            km_rotors[f"rotor{i}"] = v["KM"]
            t["column"] = np.concatenate([a, np.cross(p_i, a) - v["KM"] * a]).tolist()
        else:
            t["position"], t["direction"] = p_i.tolist(), a.tolist()
        if not rev_bits >> i & 1:
            t["f_min"] = 0.0
        thrusters.append(t)
    found = Found(p, "PX4 parameters", {"name": re.sub(r"\W", "_", p.stem) or "px4_vehicle",
                                        "dimension": "spatial", "thrusters": thrusters,
                                        "vehicle": {"name": "vehicle"}})
    found.notes.append(f"imported from {p.name} (PX4 parameters): {count} rotors, PX4's body "
                       "frame (FRD) is hctctrl's")
    if defaulted:
        found.notes.append("PX4 parameter defaults used for what the file does not set: "
                           + ", ".join(defaulted))
    if km_rotors:
        found.notes.append(f"rotors with a reaction torque (KM {km_rotors}) are given by their "
                           "wrench column (a, p x a - KM a); the others by position and axis")
    reversible = [t["name"] for t in thrusters if "f_min" not in t]
    found.missing["thruster_limits.f_max"] = "each rotor's largest thrust [N] (PX4 commands are " \
        "normalised)"
    if reversible:
        found.missing["thruster_limits.f_min"] = (f"the reverse thrust limit [N] (< 0) of the "
                                                  f"reversible rotors {reversible} (CA_R_REV)")
    standard_environment(found)
    missing_body(found, "PX4's allocation parameters")
    return found


def _rotor(t: Any) -> tuple[Any, Any, float]:
    """Position, axis and KM of a thruster (one given by its column: ``p = a x (m + KM a)``)."""
    if getattr(t, "column", None) is None:
        return t.position, t.direction, 0.0
    col = np.asarray(t.column, dtype=float)
    a, m = col[:3], col[3:]
    if abs(float(np.linalg.norm(a)) - 1.0) > 1e-9:
        raise ModelError(f"thruster {t.name!r}: its column's force part {a.tolist()} is not a "
                         "unit vector, so it is no rotor PX4 can describe (thrust along an axis "
                         "per newton); scale the column or export another format")
    km = -float(m @ a)
    return np.cross(a, m + km * a).tolist(), a.tolist(), km + 0.0


def to_params(desc: SystemDescription) -> str:
    """``param set-default`` lines (a PX4 airframe-script fragment) of a description's thrusters.

    ``CA_R_REV`` marks the thrusters with ``f_min < 0`` reversible; the limits
    themselves are not PX4 parameters (commands are normalised) and are
    written as a comment.

    Parameters
    ----------
    desc : SystemDescription
        The description whose thrusters are written.

    Raises
    ------
    ModelError
        For a planar description (no 3-D rotor positions and axes), or a
        thruster given by a column whose force part is not a unit vector (no
        rotor of PX4's form).
    """
    if desc.dimension != "spatial":
        raise ModelError(f"{desc.name} is {desc.dimension}; PX4's rotor parameters "
                         "(CA_ROTORi_PX..AZ) are for spatial vehicles (3-D positions and axes)")
    lines = [f"# {desc.name}: {len(desc.thrusters)} thrusters written by hctctrl export-tam "
             "(PX4 body frame FRD = hctctrl's)", f"param set-default CA_ROTOR_COUNT "
             f"{len(desc.thrusters)}"]
    rev = 0
    for i, t in enumerate(desc.thrusters):
        if t.f_min < 0.0:
            rev |= 1 << i
        lines.append(f"# rotor {i} = {t.name}: thrust limits [{t.f_min!r}, {t.f_max!r}] N")
        position, axis, km = _rotor(t)
        for k, val in zip(("PX", "PY", "PZ", "AX", "AY", "AZ"), (*position, *axis)):
            lines.append(f"param set-default CA_ROTOR{i}_{k} {float(val)!r}")
        lines.append(f"param set-default CA_ROTOR{i}_KM {km!r}")
    lines.insert(2, f"param set-default CA_R_REV {rev}")
    return "\n".join(lines) + "\n"
