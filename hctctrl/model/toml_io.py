"""Read and write system descriptions as TOML.

The file layout mirrors :mod:`hctctrl.model.description`::

    name = "paper_planar"
    dimension = "planar"
    default_configuration = [25.0, 25.0, 0.0, 0.5, -1.0]

    [environment]           # water_density, gravity, current
    [vehicle]               # Body fields
    [[thrusters]]           # name, position, direction, f_min, f_max
    [[cables]]              # name, anchor, attachment, f_min, f_max
    [arm]                   # mount_position, mount_orientation
    [[arm.links]]           # Body fields
    [arm.links.joint]       # name, torque_min, torque_max, axis, offset

Unknown keys are refused with the list of the known ones.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path
from typing import Any

from hctctrl.exceptions import ModelError
from hctctrl.model.description import (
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


def _known(cls: type, where: str, table: Mapping[str, Any], skip: tuple[str, ...] = ()) -> dict:
    if not isinstance(table, Mapping):
        raise ModelError(f"{where} must be a TOML table, got {type(table).__name__}")
    names = [f.name for f in fields(cls) if f.name not in skip]
    unknown = sorted(set(table) - set(names) - set(skip))
    if unknown:
        raise ModelError(
            f"{where} has unknown key(s) {unknown}; known keys are {sorted(names + list(skip))}"
        )
    return {k: v for k, v in table.items() if k not in skip}


def description_from_dict(data: Mapping[str, Any]) -> SystemDescription:
    """Build a :class:`SystemDescription` from a parsed TOML mapping."""
    top = _known(SystemDescription, "top level", data)
    for key in ("name", "dimension", "vehicle", "thrusters", "arm"):
        if key not in top:
            raise ModelError(f"top level is missing the required key {key!r}")
    arm_tab = _known(Arm, "[arm]", top["arm"])
    links = []
    for i, lt in enumerate(arm_tab.get("links", [])):
        lk = _known(Link, f"[[arm.links]] #{i}", lt)
        joint = lk.pop("joint", None)
        if joint is not None:
            jt = _known(Joint, f"[arm.links.joint] of link #{i}", joint)
            lk["joint"] = Joint(**jt)
        links.append(Link(**lk))
    arm_tab["links"] = tuple(links)
    for key in ("mount_position", "mount_orientation"):
        if key not in arm_tab:
            raise ModelError(f"[arm] is missing the required key {key!r}")
    thrusters = [
        Thruster(**_known(Thruster, f"[[thrusters]] #{i}", t))
        for i, t in enumerate(top["thrusters"])
    ]
    cables = [
        Cable(**_known(Cable, f"[[cables]] #{i}", c)) for i, c in enumerate(top.get("cables", []))
    ]
    env = Environment(**_known(Environment, "[environment]", top.get("environment", {})))
    try:
        return SystemDescription(
            name=str(top["name"]),
            dimension=top["dimension"],
            vehicle=Vehicle(**_known(Vehicle, "[vehicle]", top["vehicle"])),
            thrusters=tuple(thrusters),
            cables=tuple(cables),
            arm=Arm(**arm_tab),
            environment=env,
            default_configuration=top.get("default_configuration"),
            notes=str(top.get("notes", "")),
        )
    except TypeError as exc:  # a required field is missing
        raise ModelError(f"incomplete description: {exc}") from exc


def read_description(path: str | Path) -> SystemDescription:
    """Parse a TOML file into a :class:`SystemDescription`."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError as exc:
        raise ModelError(f"path = '{p}' does not exist; give the path of a .toml file") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"path = '{p}' is not valid TOML: {exc}") from exc
    return description_from_dict(data)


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
    """Return the TOML text of a description; :func:`read_description` reads it back."""
    out = [f"name = {_fmt(desc.name)}", f"dimension = {_fmt(desc.dimension)}"]
    if desc.default_configuration is not None:
        out.append(f"default_configuration = {_fmt(desc.default_configuration)}")
    if desc.notes:
        out.append(f"notes = {_fmt(desc.notes)}")
    out += ["", "[environment]", *_table(desc.environment)]
    out += ["", "[vehicle]", *_table(desc.vehicle)]
    for t in desc.thrusters:
        out += ["", "[[thrusters]]", *_table(t)]
    for c in desc.cables:
        out += ["", "[[cables]]", *_table(c)]
    out += ["", "[arm]", *_table(desc.arm, skip=("links",))]
    for link in desc.arm.links:
        out += ["", "[[arm.links]]", *_table(link, skip=("joint",))]
        if link.joint is not None:
            out += ["", "[arm.links.joint]", *_table(link.joint)]
    return "\n".join(out) + "\n"


def write_description(desc: SystemDescription, path: str | Path) -> Path:
    """Write ``desc`` to ``path`` as TOML and return the path."""
    p = Path(path)
    p.write_text(description_to_toml(desc), encoding="utf-8")
    return p
