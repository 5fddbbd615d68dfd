"""A design study file: the base model, the design variables, the task path, the posture grid.

A study is a TOML file (``hctctrl/data/studies/paper_anchors.toml`` is the
shipped example)::

    [study]
    name = "paper_anchors"
    model = "paper_planar"          # a built-in model, or
    # file = "my_system.toml"       # a description file, relative to the study file

    [task]                          # the simulator's circle, traced by the vehicle alone
    radius = 1.0                    # [m]
    points = 24                     # configurations along the circle
    direction = [0.0, -1.0]         # s (z down: -1 is up)
    force = 150.0                   # task force along s [N]
    start = [25.0, 10.0]            # vehicle x, depth at the start [m] (default: the model's)

    [posture]                       # the grid each design's posture is chosen from
    pitch = [-0.35, 0.35, 7]        # LO, HI, N [rad]
    joints = [-2.0, 2.0, 5]         # every joint on this axis [rad]

    [search]
    refine = 2                      # grid rounds after the first, around the best so far
    shrink = 0.4                    # each round's box half-width, relative to the last one

    [[variables]]
    name = "anchor_inset"
    lower = 0.0
    upper = 20.0
    steps = 5
    targets = ["cables.cable_1.anchor.x", "cables.cable_2.anchor.x"]
    scale = [1.0, -1.0]             # target = offset + scale * value
    offset = [0.0, 50.0]

A target is ``cables.NAME.FIELD[.AXIS]`` with FIELD ``anchor`` or
``attachment`` (vectors, AXIS ``x``/``z`` planar, ``x``/``y``/``z`` spatial)
or ``f_min``/``f_max``, or ``thrusters.NAME.FIELD[.AXIS]`` with FIELD
``position`` (vector), ``f_min``, ``f_max`` or ``angle`` (planar: the
direction ``(cos a, sin a)`` in the vehicle frame [rad]). Every problem with
the file raises :class:`StudyError` naming the entry, the value and the fix.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import MAX_TASK_FORCE, MAX_TASK_RADIUS, FloatArray
from hctctrl.exceptions import HCTError, ModelError
from hctctrl.model.description import SystemDescription

#: Fields a target may set, per element kind; vector fields take an axis.
_FIELDS = {"cables": ("anchor", "attachment", "f_min", "f_max"),
           "thrusters": ("position", "f_min", "f_max", "angle")}
_VECTORS = ("anchor", "attachment", "position")
_SECTIONS = ("study", "task", "posture", "search", "variables")


class StudyError(HCTError, ValueError):
    """A bad design study file."""


@dataclass(frozen=True)
class Target:
    """One model parameter a variable sets: ``offset + scale * value``.

    Attributes
    ----------
    kind : {"cables", "thrusters"}
    name : str
        The cable's or thruster's name.
    field : str
        ``anchor``, ``attachment``, ``position``, ``f_min``, ``f_max`` or ``angle``.
    axis : int
        Component of a vector field (-1 for a scalar field).
    scale, offset : float
        [-], [m, N or rad].
    text : str
        The target as written in the study file.
    """

    kind: str
    name: str
    field: str
    axis: int
    scale: float
    offset: float
    text: str


@dataclass(frozen=True)
class Variable:
    """A design variable: a range gridded with ``steps`` values, and what it sets."""

    name: str
    lower: float
    upper: float
    steps: int
    targets: tuple[Target, ...]


@dataclass(frozen=True)
class DesignStudy:
    """A validated study.

    Attributes
    ----------
    name : str
    base : SystemDescription
        The model the variables modify.
    variables : tuple of Variable
    radius : float
        Circle radius [m].
    points : int
        Configurations along the circle.
    direction : numpy.ndarray
        Unit direction s of the task force.
    force : float
        Task force along s [N].
    start : tuple of float or None
        Vehicle (x, depth) at the path start [m]; None: the model's default.
    pitch : numpy.ndarray
        Pitch values of the posture grid [rad].
    joints : numpy.ndarray
        Values of every joint on the posture grid [rad].
    refine : int
        Grid rounds after the first.
    shrink : float
        Box half-width of a round relative to the last one (0 < shrink < 1).
    source : str
        Where the study came from (its path).
    """

    name: str
    base: SystemDescription
    variables: tuple[Variable, ...]
    radius: float
    points: int
    direction: FloatArray
    force: float
    start: tuple[float, float] | None
    pitch: FloatArray
    joints: FloatArray
    refine: int
    shrink: float
    source: str

    def apply(self, values: ArrayLike) -> SystemDescription:
        """The base description with the variables at ``values`` (one per variable).

        Parameters
        ----------
        values : array_like
            One value per variable, in the study's order.

        Raises
        ------
        ModelError
            When the result is not a valid description (e.g. f_min > f_max).
        """
        v = np.asarray(values, dtype=float).ravel()
        cables = {c.name: c for c in self.base.cables}
        thrusters = {t.name: t for t in self.base.thrusters}
        for var, x in zip(self.variables, v):
            for t in var.targets:
                table: dict[str, Any] = cables if t.kind == "cables" else thrusters
                el = table[t.name]
                value = t.offset + t.scale * float(x)
                if t.field == "angle":
                    table[t.name] = dataclasses.replace(el, direction=(math.cos(value),
                                                                       math.sin(value)))
                elif t.axis >= 0:
                    vec = list(getattr(el, t.field))
                    vec[t.axis] = value
                    table[t.name] = dataclasses.replace(el, **{t.field: tuple(vec)})
                else:
                    table[t.name] = dataclasses.replace(el, **{t.field: value})
        return dataclasses.replace(
            self.base, cables=tuple(cables[c.name] for c in self.base.cables),
            thrusters=tuple(thrusters[t.name] for t in self.base.thrusters))

    def base_values(self) -> FloatArray | None:
        """The variables' values that give the base model, or None if no value does.

        Each variable's value is read from its first target; None when another
        target of the same variable disagrees (the base is not on the study's
        parametrisation).
        """
        out = []
        for var in self.variables:
            vals = [(_current(self.base, t) - t.offset) / t.scale for t in var.targets]
            if any(abs(v - vals[0]) > 1e-9 * max(1.0, abs(vals[0])) for v in vals[1:]):
                return None
            out.append(vals[0])
        return np.array(out)


def _current(desc: SystemDescription, t: Target) -> float:
    """The base value of a target (an angle: ``atan2`` of the direction [rad])."""
    if t.field == "angle":
        th = {e.name: e for e in desc.thrusters}[t.name]
        u = th.direction if th.direction is not None else (math.nan, math.nan)  # refused above
        return math.atan2(u[1], u[0])
    el = {e.name: e for e in (desc.cables if t.kind == "cables" else desc.thrusters)}[t.name]
    value = getattr(el, t.field)
    return float(value[t.axis]) if t.axis >= 0 else float(value)


def _table(data: dict, key: str, where: str) -> dict:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise StudyError(f"{where}: [{key}] = {value!r} must be a table")
    return value


#: The keys of each table of a study file (any other is a slip, e.g. ``radious``).
_KEYS = {"study": ("name", "model", "file"),
         "task": ("radius", "points", "direction", "force", "start"),
         "posture": ("pitch", "joints"),
         "search": ("refine", "shrink")}
#: Most values of one posture axis, and most postures (pitches x joint grid) per design.
MAX_AXIS_VALUES, MAX_POSTURES = 10_000, 100_000
#: Most refinement rounds: each shrinks the ranges by ``shrink``; 20 rounds of 0.4 is 1e-8.
MAX_REFINE = 20


def _known(table: dict, section: str, where: str) -> None:
    """Refuse a key ``section`` does not have, naming it and the keys it has."""
    extra = sorted(set(table) - set(_KEYS[section]))
    if extra:
        raise StudyError(f"{where}: unknown key {extra[0]!r} in [{section}]; it has "
                         f"{', '.join(_KEYS[section])}")


def _number(table: dict, key: str, where: str, default: Any = None, low: float | None = None,
            integer: bool = False, high: float | None = None, unit: str = "") -> Any:
    value = table.get(key, default)
    if value is None:
        raise StudyError(f"{where}: {key} is missing; give a number")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (
            integer and not isinstance(value, int)) or not math.isfinite(value):
        kind = "an integer" if integer else "a finite number"
        raise StudyError(f"{where}: {key} = {value!r} must be {kind}")
    if (low is not None and value < low) or (high is not None and value > high):
        span = (f"between {low:g} and {high:g}" if low is not None and high is not None
                else f">= {low:g}" if low is not None else f"<= {high:g}")
        raise StudyError(f"{where}: {key} = {value!r} must be {span}{unit}")
    return value


def _axis_values(table: dict, key: str, where: str, default: list) -> FloatArray:
    value = table.get(key, default)
    if (not isinstance(value, list) or len(value) != 3
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
            or not isinstance(value[2], int) or not all(math.isfinite(v) for v in value)
            or not 1 <= value[2] <= MAX_AXIS_VALUES or value[0] > value[1]):
        raise StudyError(f"{where}: {key} = {value!r} must be [LO, HI, N] with LO <= HI and N "
                         f"an integer between 1 and {MAX_AXIS_VALUES}, e.g. [-0.35, 0.35, 7]")
    return np.linspace(float(value[0]), float(value[1]), int(value[2]))


def _targets(desc: SystemDescription, var: dict, where: str) -> tuple[Target, ...]:
    texts = var.get("targets")
    if not isinstance(texts, list) or not texts or not all(isinstance(t, str) for t in texts):
        raise StudyError(f"{where}: targets = {texts!r} must be a non-empty list of strings "
                         "like \"cables.cable_1.anchor.x\"")
    n = len(texts)
    scale = var.get("scale", [1.0] * n)
    offset = var.get("offset", [0.0] * n)
    for key, arr in (("scale", scale), ("offset", offset)):
        if (not isinstance(arr, list) or len(arr) != n or not all(
                isinstance(a, (int, float)) and not isinstance(a, bool) and math.isfinite(a)
                for a in arr)):
            raise StudyError(f"{where}: {key} = {arr!r} must be {n} finite numbers, one per "
                             "target")
    axes = ("x", "z") if desc.dimension == "planar" else ("x", "y", "z")
    out = []
    for text, sc, off in zip(texts, scale, offset):
        parts = text.split(".")
        if len(parts) not in (3, 4) or parts[0] not in _FIELDS:
            raise StudyError(f"{where}: target {text!r} is not KIND.NAME.FIELD[.AXIS] with KIND "
                             "cables or thrusters, e.g. cables.cable_1.anchor.x")
        kind, name, fld = parts[:3]
        names = [e.name for e in (desc.cables if kind == "cables" else desc.thrusters)]
        if name not in names:
            raise StudyError(f"{where}: target {text!r}: model {desc.name!r} has no {kind[:-1]} "
                             f"{name!r}; its {kind}: {', '.join(names) or 'none'}")
        if fld not in _FIELDS[kind]:
            raise StudyError(f"{where}: target {text!r}: field {fld!r} is not one of "
                             f"{', '.join(_FIELDS[kind])}")
        if kind == "thrusters" and fld in ("position", "angle") and \
                {t.name: t for t in desc.thrusters}[name].column is not None:
            raise StudyError(f"{where}: target {text!r}: thruster {name!r} is given by its "
                             "wrench column, without a position or direction to vary; give it "
                             "by position and direction, or vary f_min/f_max")
        if fld == "angle" and desc.dimension != "planar":
            raise StudyError(f"{where}: target {text!r}: a thruster angle is planar only; give "
                             "its direction on a planar model")
        if sc == 0.0:
            raise StudyError(f"{where}: target {text!r} has scale 0; give a non-zero scale")
        vector = fld in _VECTORS
        if vector != (len(parts) == 4) or (vector and parts[3] not in axes):
            raise StudyError(f"{where}: target {text!r}: "
                             + (f"{fld} is a vector: end with one axis of {', '.join(axes)}"
                                if vector else f"{fld} is a number: give no axis"))
        out.append(Target(kind, name, fld, axes.index(parts[3]) if vector else -1, float(sc),
                          float(off), text))
    return tuple(out)


def _study_model(st: dict, w: str, root: Path | None) -> SystemDescription:
    """The model of ``[study] model = NAME`` or ``file = PATH``."""
    from hctctrl import models
    from hctctrl.model.toml_io import read_description

    if ("model" in st) == ("file" in st):
        raise StudyError(f"{w}: [study] needs exactly one of model = NAME (built-in: "
                         f"{', '.join(sorted(models.BUILTIN))}) or file = PATH "
                         "(or give hctctrl design --model NAME / --file FILE)")
    if "model" in st:
        if st["model"] not in models.BUILTIN:
            raise StudyError(f"{w}: [study] model = {st['model']!r} is not a built-in model; "
                             f"use one of {', '.join(sorted(models.BUILTIN))} or file = PATH")
        return models.BUILTIN[st["model"]]().description
    f = Path(str(st["file"]))
    try:
        return read_description(f if f.is_absolute() or root is None else root / f)
    except ModelError as exc:
        raise StudyError(f"{w}: [study] file: {exc}") from None


def study_from_dict(data: dict, source: str = "<study>", root: Path | None = None,
                    base: SystemDescription | None = None) -> DesignStudy:
    """A :class:`DesignStudy` from parsed TOML (``root``: where ``file`` is relative to).

    Parameters
    ----------
    data : dict
        The parsed TOML tables.
    source : str, optional
        Where the data came from (its path), for messages.
    root : Path | None, optional
        Folder a relative ``file`` is read from; None: the current one.
    base : SystemDescription, optional
        The model the variables modify, in place of the study's ``[study]
        model``/``file`` (which may then be left out): ``hctctrl design
        --model/--file``.

    Raises
    ------
    StudyError
        For every problem, naming ``source`` and the entry.
    """
    w = str(source)
    unknown = sorted(set(data) - set(_SECTIONS))
    if unknown:
        raise StudyError(f"{w}: unknown section(s) {', '.join(unknown)}; a study has "
                         f"{', '.join(_SECTIONS)}")
    st = _table(data, "study", w)
    _known(st, "study", w)
    name = st.get("name", "study")
    if not isinstance(name, str) or not name:
        raise StudyError(f"{w}: [study] name = {name!r} must be a non-empty string")
    if base is None:  # else given by the caller (--model/--file): the study's is not read
        base = _study_model(st, w, root)
    if not base.cables:
        raise StudyError(f"{w}: model {base.name!r} has no cables; a design study needs one "
                         "with cables")
    task = _table(data, "task", w + " [task]")
    wt = w + " [task]"
    _known(task, "task", w)
    radius = float(_number(task, "radius", wt, 1.0, low=1e-6, high=MAX_TASK_RADIUS, unit=" m"))
    points = int(_number(task, "points", wt, 24, low=2, integer=True))
    n_e = 2 if base.dimension == "planar" else 3
    direction = task.get("direction", [0.0] * (n_e - 1) + [-1.0])
    if (not isinstance(direction, list) or len(direction) != n_e or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in direction) or not any(direction)):
        raise StudyError(f"{wt}: direction = {direction!r} must be {n_e} finite numbers, not "
                         "all 0 (e.g. " + ", ".join(["0"] * (n_e - 1) + ["-1"]) + ": up)")
    s = np.array(direction, dtype=float)
    # along s: a push against s is the same task with s reversed, so the force is >= 0
    force = float(_number(task, "force", wt, 150.0, low=0.0, high=MAX_TASK_FORCE, unit=" N"))
    start = task.get("start")
    if start is not None and (not isinstance(start, list) or len(start) != 2 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in start)):
        raise StudyError(f"{wt}: start = {start!r} must be [x, depth] [m]")
    if start is not None and start[1] < 0:
        raise StudyError(f"{wt}: start = {start!r} has depth {start[1]:g} m, above the surface "
                         "(depth is positive down and the models assume a submerged vehicle); "
                         "give a depth >= 0")
    post = _table(data, "posture", w)
    _known(post, "posture", w)
    wp = w + " [posture]"
    pitch = _axis_values(post, "pitch", wp, [-0.35, 0.35, 7])
    joints = _axis_values(post, "joints", wp, [-2.0, 2.0, 5])
    postures = pitch.size * joints.size ** len(base.joints)
    if postures > MAX_POSTURES:
        raise StudyError(f"{wp}: pitch x joints is {postures:,} postures per design "
                         f"({pitch.size} pitches x {joints.size}^{len(base.joints)} joint "
                         f"values); keep it <= {MAX_POSTURES:,} with fewer values")
    search = _table(data, "search", w)
    _known(search, "search", w)
    ws = w + " [search]"
    refine = int(_number(search, "refine", ws, 0, low=0, high=MAX_REFINE, integer=True))
    shrink = float(_number(search, "shrink", ws, 0.4))
    if not 0.0 < shrink < 1.0:
        raise StudyError(f"{ws}: shrink = {shrink!r} must be between 0 and 1 (exclusive)")
    raw = data.get("variables")
    if not isinstance(raw, list) or not raw:
        raise StudyError(f"{w}: no [[variables]]; give at least one design variable")
    variables = []
    seen: set[str] = set()
    for i, var in enumerate(raw):
        wv = f"{w} [[variables]] #{i + 1}"
        if not isinstance(var, dict):
            raise StudyError(f"{wv}: must be a table")
        vname = var.get("name", f"v{i + 1}")
        if not isinstance(vname, str) or not vname or vname in seen:
            raise StudyError(f"{wv}: name = {vname!r} must be a new non-empty string")
        seen.add(vname)
        wv += f" ({vname})"
        lower = float(_number(var, "lower", wv))
        upper = float(_number(var, "upper", wv))
        if not lower < upper:
            raise StudyError(f"{wv}: lower = {lower:g} must be below upper = {upper:g}; "
                             "swap them, or give a range of positive width")
        steps = int(_number(var, "steps", wv, 5, low=2, integer=True))
        extra = sorted(set(var) - {"name", "lower", "upper", "steps", "targets", "scale",
                                   "offset"})
        if extra:
            raise StudyError(f"{wv}: unknown key(s) {', '.join(extra)}")
        variables.append(Variable(vname, lower, upper, steps, _targets(base, var, wv)))
    size = math.prod(v.steps for v in variables)
    if size > 100_000:
        raise StudyError(f"{w}: the grid has {size:,} designs per round (the product of the "
                         "steps); keep it <= 100,000 with fewer steps or variables")
    study = DesignStudy(name, base, tuple(variables), radius, points, s / np.linalg.norm(s),
                        force, None if start is None else (float(start[0]), float(start[1])),
                        pitch, joints, refine, shrink, w)
    for corner in (0.0, 1.0):  # both ends of every range give a valid model
        values = [v.lower + corner * (v.upper - v.lower) for v in variables]
        try:
            study.apply(values)
        except ModelError as exc:
            raise StudyError(f"{w}: the design at the {'upper' if corner else 'lower'} ends of "
                             f"the ranges ({', '.join(f'{x:g}' for x in values)}) is not a "
                             f"valid model: {exc}") from None
    return study


def read_study(path: str | Path, base: SystemDescription | None = None) -> DesignStudy:
    """Read and validate a study TOML file (:class:`StudyError` on any problem).

    Parameters
    ----------
    path : str | Path
        The study file (``.toml``).
    base : SystemDescription, optional
        The model the variables modify, in place of the file's ``[study]
        model``/``file`` (:func:`study_from_dict`).
    """
    from hctctrl.model.toml_io import tomllib

    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise StudyError(f"study file '{p}' cannot be read ({exc}); give a UTF-8 TOML file"
                         ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"study file '{p}' is not valid TOML: {exc}") from None
    return study_from_dict(data, str(p), p.parent, base)


def builtin_study(name: str) -> Path:
    """Path of a study shipped in ``hctctrl/data/studies`` (e.g. ``paper_anchors``).

    Parameters
    ----------
    name : str
        Name of a shipped study (``paper_anchors``).
    """
    from importlib import resources

    return Path(str(resources.files("hctctrl") / "data" / "studies" / f"{name}.toml"))
