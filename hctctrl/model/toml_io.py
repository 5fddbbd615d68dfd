"""Read and write system descriptions as TOML.

The file layout mirrors :mod:`hctctrl.model.description`::

    name = "paper_planar"
    dimension = "planar"
    default_configuration = [25.0, 25.0, 0.0, 0.5, -1.0]

    [environment]           # water_density, gravity, current
    [vehicle]               # Body fields
    [[thrusters]]           # name, position, direction, f_min, f_max
                            #   or name, column, f_min, f_max (wrench per newton)
    [thrusters.dynamics]    # optional: reverse_ratio, dead_band, slew_rate, time_constant
    [[cables]]              # name, anchor, attachment, f_min, f_max
    [cables.winch]          # optional: axial_stiffness, drum_radius, inertia, friction,
                            #   kp, ki, kd, torque_factor
    [arm]                   # optional (none: no arm): mount_position, mount_orientation
    [[arm.links]]           # Body fields
    [arm.links.joint]       # name, torque_min, torque_max, axis, offset,
                            #   optional lower, upper [rad], velocity [rad/s]

A thruster is given by its line of action (``position``, ``direction``) or by
its body-frame wrench per newton of thrust, ``column = [F_x, F_z, M_y]``
(planar) or ``[F_x, F_y, F_z, M_x, M_y, M_z]`` (spatial). Without an ``[arm]``
table the system is a vehicle held by thrusters and cables (n_q = 3 or 6).
Joint limits ``lower``, ``upper`` and ``velocity`` are optional; a missing one
is no limit on that side (:class:`~hctctrl.model.description.Joint`).

Unknown keys are refused with the list of the known ones. The actuator
dynamics tables are optional (:mod:`hctctrl.model.actuator_dynamics`: typical
defaults); the writer leaves out a table equal to the defaults.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path
from typing import Any

from hctctrl._validation import a_type, short_repr
from hctctrl.exceptions import ModelError
from hctctrl.model.actuator_dynamics import ThrusterDynamics, WinchDynamics
from hctctrl.model.description import (
    REQUIRED,
    Arm,
    Cable,
    Environment,
    Joint,
    Link,
    SystemDescription,
    Thruster,
    Vehicle,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: Largest description file read [bytes]; a description is a few kB.
MAX_FILE_BYTES = 10_000_000


def _entry(where: str, table: Any) -> str:
    """``[[thrusters]] #2 ('thruster_2')`` (counted from 1): the table, the entry, its name."""
    name = table.get("name") if isinstance(table, Mapping) else None
    return f"{where} ({name!r})" if isinstance(name, str) else where


def _known(cls: type, where: str, table: Any, skip: tuple[str, ...] = ()) -> dict:
    """Check a table's keys against the fields of ``cls``: unknown or missing keys refused."""
    if not isinstance(table, Mapping):
        raise ModelError(
            f"{where} = {short_repr(table)} must be a TOML table, got {a_type(table)}"
        )
    names = [f.name for f in fields(cls) if f.name not in skip]
    unknown = sorted(set(table) - set(names) - set(skip))
    label = _entry(where, table)
    if unknown:
        raise ModelError(
            f"{label} has unknown key(s) {unknown}; known keys are {sorted(names + list(skip))}"
        )
    missing = [f.name for f in fields(cls) if f.default is REQUIRED and f.name not in table]
    if missing:
        raise ModelError(
            f"{label} is missing the required key(s) {missing}; known keys are "
            f"{sorted(names + list(skip))}"
        )
    return {k: v for k, v in table.items() if k not in skip}


def _array(where: str, value: Any) -> list[Any]:
    if not isinstance(value, list):
        raise ModelError(
            f"{where} = {short_repr(value)} must be an array of tables (write each entry as "
            f"[[{where}]] followed by its keys), got {a_type(value)}"
        )
    return value


def _build(cls: type, where: str, table: dict) -> Any:
    """``cls(**table)`` with the table's place prefixed to any error."""
    try:
        return cls(**table)
    except ModelError as exc:
        raise ModelError(f"{where}: {exc}") from None


def _actuator(cls: type, where: str, table: Any, sub: str, sub_cls: type, sub_label: str
              ) -> Any:
    """A thruster or cable entry, with its optional dynamics sub-table ``sub``."""
    entry = _known(cls, where, table, skip=(sub,))
    if sub in table:
        sw = f"{sub_label} of {_entry(where, table)}"
        entry[sub] = _build(sub_cls, sw, _known(sub_cls, sw, table[sub]))
    return _build(cls, where, entry)


def _arm(table: Any) -> Arm:
    """The ``[arm]`` table and its ``[[arm.links]]`` (each with an optional joint)."""
    arm_tab = _known(Arm, "[arm]", table, skip=("links",))
    links = []
    for i, lt in enumerate(_array("arm.links", table["links"])):
        where = f"[[arm.links]] #{i + 1}"
        lk = _known(Link, where, lt, skip=("joint",))
        if "joint" in lt:
            jw = f"[arm.links.joint] of {where}"
            lk["joint"] = _build(Joint, jw, _known(Joint, jw, lt["joint"]))
        links.append(_build(Link, where, lk))
    arm_tab["links"] = tuple(links)
    return _build(Arm, "[arm]", arm_tab)


def description_from_dict(data: Mapping[str, Any]) -> SystemDescription:
    """Build a :class:`SystemDescription` from a parsed TOML mapping.

    Parameters
    ----------
    data : Mapping[str, Any]
        The parsed TOML tables.

    Raises
    ------
    ModelError
        Naming the table, the entry and the key of the first problem: an unknown
        or missing key, a wrong type (``mass = "145"``), a physically impossible
        value (``gravity = -9.81``).
    """
    top = _known(SystemDescription, "top level", data)
    arm = _arm(top["arm"]) if "arm" in top else None
    thrusters = [
        _actuator(Thruster, f"[[thrusters]] #{i + 1}", t, "dynamics", ThrusterDynamics,
                  "[thrusters.dynamics]")
        for i, t in enumerate(_array("thrusters", top["thrusters"]))
    ]
    cables = [
        _actuator(Cable, f"[[cables]] #{i + 1}", c, "winch", WinchDynamics, "[cables.winch]")
        for i, c in enumerate(_array("cables", top.get("cables", [])))
    ]
    env = _build(Environment, "[environment]",
                 _known(Environment, "[environment]", top.get("environment", {})))
    return SystemDescription(
        name=top["name"],
        dimension=top["dimension"],
        vehicle=_build(Vehicle, "[vehicle]", _known(Vehicle, "[vehicle]", top["vehicle"])),
        thrusters=tuple(thrusters),
        cables=tuple(cables),
        arm=arm,
        environment=env,
        default_configuration=top.get("default_configuration"),
        notes=top.get("notes", ""),
    )


def read_description(path: str | Path, *, label: str | None = None) -> SystemDescription:
    """Parse a TOML file into a :class:`SystemDescription`.

    Parameters
    ----------
    path : str or pathlib.Path
        A UTF-8 TOML file of at most :data:`MAX_FILE_BYTES` bytes.
    label : str, optional
        How the messages about the file itself name it (default
        ``path = '<path>'``; the command line passes ``--file '<path>'``).

    Raises
    ------
    ModelError
        For every problem, one message that starts with the path: a missing
        file, a directory or device, an unreadable or oversized file, text that
        is not UTF-8 or not TOML (or nests too deeply), or a bad description.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ModelError(
            f"path = {short_repr(path)} is {a_type(path)}, not a file path; "
            "give a str or pathlib.Path"
        )
    p = Path(path)
    where = f"path = '{p}'" if label is None else label
    data = _read_bytes(p, where)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ModelError(
            f"{where} is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
            f"{exc.start}, line {line}); save it as UTF-8"
        ) from None
    try:
        parsed = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"{where} is not valid TOML: {exc}; fix the syntax there (a valid "
                         "example: hctctrl/data/paper_planar.toml)") from None
    except RecursionError:
        raise ModelError(
            f"{where} nests arrays or tables too deeply to parse; a system description "
            "has at most three levels"
        ) from None
    try:
        return description_from_dict(parsed)
    except ModelError as exc:
        raise ModelError(f"{p}: {exc}") from None


def _read_bytes(p: Path, where: str) -> bytes:
    try:
        if p.is_dir():
            raise ModelError(f"{where} is a directory; give the path of a .toml file")
        if not p.exists():
            raise ModelError(f"{where} does not exist; give the path of a .toml file")
        if not p.is_file():
            raise ModelError(f"{where} is not a regular file (a device or a pipe?); give the "
                             "path of a .toml file")
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ModelError(f"{where} has {size:,} bytes; a system description is a few kB "
                             f"(limit {MAX_FILE_BYTES:,})")
        return p.read_bytes()
    except OSError as exc:
        raise ModelError(f"{where} cannot be read: {exc.strerror or exc}") from None


def _fmt(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value))
    if isinstance(value, str):
        if "\n" in value:
            return '"""\n' + value.replace("\\", "\\\\").replace('"""', '\\"""') + '"""'
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    raise ModelError(f"cannot write {value!r} to TOML")


def _table(obj: Any, skip: tuple[str, ...] = ()) -> list[str]:
    return [
        f"{f.name} = {_fmt(getattr(obj, f.name))}"
        for f in fields(obj)
        if f.name not in skip and getattr(obj, f.name) is not None
    ]


def description_to_toml(desc: SystemDescription) -> str:
    """Return the TOML text of a description; :func:`read_description` reads it back.

    Parameters
    ----------
    desc : SystemDescription
        The system description.
    """
    out = [f"name = {_fmt(desc.name)}", f"dimension = {_fmt(desc.dimension)}"]
    if desc.default_configuration is not None:
        out.append(f"default_configuration = {_fmt(desc.default_configuration)}")
    if desc.notes:
        out.append(f"notes = {_fmt(desc.notes)}")
    out += ["", "[environment]", *_table(desc.environment)]
    out += ["", "[vehicle]", *_table(desc.vehicle)]
    for t in desc.thrusters:
        out += ["", "[[thrusters]]", *_table(t, skip=("dynamics",))]
        if t.dynamics != ThrusterDynamics():
            out += ["", "[thrusters.dynamics]", *_table(t.dynamics)]
    for c in desc.cables:
        out += ["", "[[cables]]", *_table(c, skip=("winch",))]
        if c.winch != WinchDynamics():
            out += ["", "[cables.winch]", *_table(c.winch)]
    if desc.arm is None:
        return "\n".join(out) + "\n"
    out += ["", "[arm]", *_table(desc.arm, skip=("links",))]
    for link in desc.arm.links:
        out += ["", "[[arm.links]]", *_table(link, skip=("joint",))]
        if link.joint is not None:
            out += ["", "[arm.links.joint]", *_table(link.joint)]
    return "\n".join(out) + "\n"


def write_description(desc: SystemDescription, path: str | Path) -> Path:
    """Write ``desc`` to ``path`` as TOML and return the path.

    Parameters
    ----------
    desc : SystemDescription
        The system description.
    path : str | Path
        File to write (``.toml``).
    """
    p = Path(path)
    p.write_text(description_to_toml(desc), encoding="utf-8")
    return p
