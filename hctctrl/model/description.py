"""System description: the plain data that defines an HCT-UVMS.

The description is a tree of frozen dataclasses (vehicle, thrusters, cables,
arm, environment) that validates itself at construction. It knows nothing of
kinematics; :class:`hctctrl.model.system.HCTSystem` turns it into matrices.

Conventions (see :mod:`hctctrl.model`): SI units, world frame with z pointing
down. A *planar* system lives in the vertical x-z plane: points are ``(x, z)``,
orientations a single pitch angle about y. A *spatial* system uses ``(x, y, z)``
points and roll-pitch-yaw angles.

Direction vectors (thruster lines of action, joint axes) are **normalised**
when they are not unit length; a zero-length direction is refused. Damping
coefficients follow Fossen's sign convention: quadratic drag coefficients such
as ``X_uu`` are ``<= 0`` (Table IV of the paper prints them negative).

Validation (the checks of :mod:`hctctrl._validation`): a missing field, a wrong
type (``mass = "145"`` or ``True`` is not 145 kg or 1 kg, ``position = "12"`` is
not (1, 2)), a non-finite number or a physically impossible value (mass,
link length or inertia <= 0, ``gravity < 0``, negative density or volume,
``lower > upper``, a cable's ``f_min < 0``) raises
:class:`~hctctrl.exceptions.ModelError` naming the body or actuator, the field,
the value and the reason, from the constructors as from the TOML loader.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, Literal

from hctctrl._validation import (
    a_type,
    as_float,
    as_name,
    as_tuple,
    as_unit_vector,
    check_bounds,
    is_real,
    short_repr,
)
from hctctrl.exceptions import ModelError
from hctctrl.model.actuator_dynamics import ThrusterDynamics, WinchDynamics

Dimension = Literal["planar", "spatial"]
Vec = tuple[float, ...]

#: Number of components of a point, a damping/added-mass diagonal, a current
#: vector and a mount orientation, per dimension.
SIZES: dict[str, dict[str, int]] = {
    "planar": {"point": 2, "wrench": 3, "orientation": 1, "axis": 0},
    "spatial": {"point": 3, "wrench": 6, "orientation": 3, "axis": 3},
}


class _Required:
    """Default of a required field: lets ``__post_init__`` say which field is missing."""

    def __repr__(self) -> str:
        return "REQUIRED"


#: Sentinel default of the required fields (a missing one raises ModelError, not TypeError).
REQUIRED: Any = _Required()


def _check_required(obj: Any, what: str) -> None:
    missing = [f.name for f in fields(obj) if getattr(obj, f.name) is REQUIRED]
    if missing:
        raise ModelError(
            f"{what} is missing the required field(s) {missing}; give "
            + ", ".join(f"{m}=..." for m in missing)
        )


def _label(kind: str, obj: Any) -> str:
    """``thruster 'name'`` for messages (the name may itself be missing or bad)."""
    name = getattr(obj, "name", REQUIRED)
    return f"{kind} {name!r}" if isinstance(name, str) else f"{kind} (name {short_repr(name)})"


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _check_size(where: str, value: Vec | None, size: int, dimension: str) -> None:
    if value is not None and len(value) != size:
        raise ModelError(
            f"{where} = {list(value)} has {len(value)} components; a {dimension} system "
            f"needs {size}"
        )


def _sequence(where: str, value: Any, cls: type, hint: str) -> tuple[Any, ...]:
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__iter__"):
        raise ModelError(f"{where} = {short_repr(value)} is not a sequence; {hint}")
    out = tuple(value)
    for i, item in enumerate(out):
        _instance(f"{where}[{i}]", item, cls, hint)
    return out


def _instance(where: str, value: Any, cls: type, hint: str) -> None:
    if not isinstance(value, cls):
        article = "an" if cls.__name__[0] in "AEIOU" else "a"
        raise ModelError(
            f"{where} = {short_repr(value)} is {a_type(value)}, not {article} "
            f"{cls.__name__}; {hint}"
        )


@dataclass(frozen=True)
class Thruster:
    """A thruster, a pure force generator fixed to the vehicle (paper eq. 5).

    A thruster is given in one of two forms:

    * by its line of action, ``position`` and ``direction``: its column of
      J_t^T is ``(d, r x d)`` (spatial) or ``(d_x, d_z, r_z d_x - r_x d_z)``
      (planar);
    * by its body-frame wrench ``column`` per newton of thrust, e.g. a row set
      of a thrust allocation matrix or an ArduSub factor table, when the
      position is not known (it is never invented: ``position`` and
      ``direction`` stay ``None``).

    Parameters
    ----------
    name : str
        Unique actuator name.
    position : sequence of float, optional
        A point of the line of action in the vehicle frame [m].
    direction : sequence of float, optional
        Direction of positive thrust in the vehicle frame (normalised) [-].
    f_min, f_max : float
        Thrust limits [N]; ``f_min <= f_max`` (thrusters may push both ways).
    dynamics : ThrusterDynamics, optional
        How the thrust follows the command (thrust map asymmetry, dead band,
        slew, lag); default: a typical ROV thruster
        (:mod:`hctctrl.model.actuator_dynamics`).
    column : sequence of float, optional
        The thruster's wrench on the vehicle per newton of thrust, vehicle
        frame at the vehicle origin: ``(F_x, F_z, M_y)`` planar or
        ``(F_x, F_y, F_z, M_x, M_y, M_z)`` spatial [N/N, N m/N]; not all zero.
        Give either ``column`` or both ``position`` and ``direction``.
    """

    name: str = REQUIRED
    position: Vec | None = None
    direction: Vec | None = None
    f_min: float = REQUIRED
    f_max: float = REQUIRED
    dynamics: ThrusterDynamics = field(default_factory=ThrusterDynamics)
    column: Vec | None = None

    def __post_init__(self) -> None:
        w = _label("thruster", self)
        _check_required(self, w)
        as_name(f"{w}.name", self.name)
        if self.column is not None:
            if self.position is not None or self.direction is not None:
                raise ModelError(
                    f"{w} gives both column and position/direction; give either its wrench "
                    "column or its line of action (position and direction), not both"
                )
            col = as_tuple(f"{w}.column", self.column)
            if not any(col):
                raise ModelError(
                    f"{w}.column = {list(col)} is all zero; a thruster must push on the vehicle "
                    "(give its wrench per newton, e.g. [1, 0, 0, 0, 0, 0])"
                )
            _set(self, "column", col)
        else:
            missing = [k for k in ("position", "direction") if getattr(self, k) is None]
            if missing:
                raise ModelError(
                    f"{w} is missing {' and '.join(missing)}; give position and direction "
                    "(its line of action) or column (its wrench per newton, vehicle frame)"
                )
            _set(self, "position", as_tuple(f"{w}.position", self.position))
            _set(self, "direction", as_unit_vector(f"{w}.direction", self.direction))
        _set(self, "f_min", as_float(f"{w}.f_min", self.f_min))
        _set(self, "f_max", as_float(f"{w}.f_max", self.f_max))
        check_bounds(f"{w}.f_min/f_max", self.f_min, self.f_max)
        _instance(f"{w}.dynamics", self.dynamics, ThrusterDynamics,
                  "give ThrusterDynamics(reverse_ratio, dead_band, slew_rate, time_constant)")
        self.dynamics.check(f"{w}.dynamics")

    @property
    def has_line(self) -> bool:
        """True when the thruster is given by position and direction (not by its column)."""
        return self.column is None


@dataclass(frozen=True)
class Cable:
    """A cable from a fixed winch to the vehicle: a unilateral force generator (eq. 6).

    Parameters
    ----------
    name : str
        Unique actuator name.
    anchor : sequence of float
        Fixed exit point A_j of the cable on the structure, world frame [m].
    attachment : sequence of float
        Attachment point B_j on the vehicle, vehicle frame [m].
    f_min, f_max : float
        Tension limits [N]; ``0 <= f_min <= f_max`` (a small positive minimum keeps
        the cable taut).
    winch : WinchDynamics, optional
        The winch, its tension loop and the rope's EA; default: a typical 1 kN
        electric winch (:mod:`hctctrl.model.actuator_dynamics`).
    """

    name: str = REQUIRED
    anchor: Vec = REQUIRED
    attachment: Vec = REQUIRED
    f_min: float = REQUIRED
    f_max: float = REQUIRED
    winch: WinchDynamics = field(default_factory=WinchDynamics)

    def __post_init__(self) -> None:
        w = _label("cable", self)
        _check_required(self, w)
        as_name(f"{w}.name", self.name)
        _set(self, "anchor", as_tuple(f"{w}.anchor", self.anchor))
        _set(self, "attachment", as_tuple(f"{w}.attachment", self.attachment))
        _set(self, "f_min", as_float(f"{w}.f_min", self.f_min))
        _set(self, "f_max", as_float(f"{w}.f_max", self.f_max))
        if self.f_min < 0.0:
            raise ModelError(
                f"{w}.f_min = {self.f_min} N is negative; a cable can only pull, use f_min >= 0 "
                "(a small positive value keeps it taut)"
            )
        check_bounds(f"{w}.f_min/f_max", self.f_min, self.f_max)
        _instance(f"{w}.winch", self.winch, WinchDynamics,
                  "give WinchDynamics(axial_stiffness, drum_radius, inertia, ...)")
        self.winch.check(f"{w}.winch")


@dataclass(frozen=True)
class Joint:
    """A revolute joint driven by a torque motor.

    Parameters
    ----------
    name : str
        Unique actuator name.
    torque_min, torque_max : float
        Torque limits [N m].
    axis : sequence of float, optional
        Spatial systems only: rotation axis in the parent link frame (normalised).
        Planar joints always turn about y.
    offset : float
        Angle added to the joint coordinate [rad]: the link angle relative to its
        parent is ``q_j + offset``.
    lower, upper : float, optional
        Position limits of the joint coordinate ``q_j`` (before ``offset``)
        [rad], ``lower < upper``. ``None`` (the default) leaves that side
        unlimited: a hand-written model may say so, an imported arm gets its
        file's limits and the built-in systems carry real ones.
    velocity : float, optional
        Largest joint speed ``|dq_j/dt|`` [rad/s], ``> 0``; ``None`` (the
        default) is unlimited.
    """

    name: str = REQUIRED
    torque_min: float = REQUIRED
    torque_max: float = REQUIRED
    axis: Vec | None = None
    offset: float = 0.0
    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None

    def __post_init__(self) -> None:
        w = _label("joint", self)
        _check_required(self, w)
        as_name(f"{w}.name", self.name)
        _set(self, "torque_min", as_float(f"{w}.torque_min", self.torque_min))
        _set(self, "torque_max", as_float(f"{w}.torque_max", self.torque_max))
        check_bounds(f"{w}.torque_min/torque_max", self.torque_min, self.torque_max)
        _set(self, "offset", as_float(f"{w}.offset", self.offset))
        if self.axis is not None:
            _set(self, "axis", as_unit_vector(f"{w}.axis", self.axis))
        for side in ("lower", "upper"):
            if getattr(self, side) is not None:
                _set(self, side, as_float(f"{w}.{side}", getattr(self, side), unit="rad"))
        if self.lower is not None and self.upper is not None and not self.lower < self.upper:
            raise ModelError(
                f"{w}.lower = {self.lower} rad is not below {w}.upper = {self.upper} rad; give "
                "lower < upper (leave a side out for no limit there)"
            )
        if self.velocity is not None:
            _set(self, "velocity", as_float(
                f"{w}.velocity", self.velocity, low=0.0, low_open=True, unit="rad/s",
                why="a joint speed limit is positive (leave it out for no limit)"))

    @property
    def limits(self) -> tuple[float, float]:
        """``(lower, upper)`` [rad] with ``-inf`` / ``inf`` for a side without a limit."""
        lo = -math.inf if self.lower is None else self.lower
        hi = math.inf if self.upper is None else self.upper
        return lo, hi

    @property
    def max_velocity(self) -> float:
        """The speed limit [rad/s], ``inf`` without one."""
        return math.inf if self.velocity is None else self.velocity


@dataclass(frozen=True, kw_only=True)
class Body:
    """Rigid-body and hydrodynamic data shared by the vehicle and the arm links.

    Parameters
    ----------
    name : str
        Body name.
    length, width : float
        Extent along the body x axis and across it [m], ``>= 0`` (a link's
        length ``> 0``); used for the default inertia (a box) and added mass
        (the equivalent ellipsoid of :mod:`hctctrl.model.added_mass`).
    mass : float
        Mass [kg], > 0.
    volume : float
        Displaced volume [m^3], >= 0.
    com, cob : sequence of float
        Centre of mass and of buoyancy in the body frame [m].
    damping : sequence of float
        Quadratic drag diagonal (X_uu, Z_ww, M_qq) planar or
        (X_uu, Y_vv, Z_ww, K_pp, M_qq, N_rr) spatial, all <= 0
        [N s^2/m^2, N m s^2].
    added_mass : sequence of float, optional
        Added-mass diagonal in the body frame at the COB [kg, kg m^2]; ``None``
        uses the estimate of :mod:`hctctrl.model.added_mass`.
    inertia : float or sequence of float, optional
        Rotational inertia about the COM [kg m^2], every entry ``> 0``: planar,
        one float (about y); spatial, the diagonal ``(I_xx, I_yy, I_zz)`` in the
        body frame. ``None`` uses a box of length ``length`` and square section
        ``width``: planar ``mass * (length**2 + width**2) / 12``; spatial the same
        for I_yy and I_zz and ``mass * width**2 / 6`` for I_xx (refused when it
        is zero).
    """

    name: str = REQUIRED
    length: float = REQUIRED
    width: float = REQUIRED
    mass: float = REQUIRED
    volume: float = REQUIRED
    com: Vec = REQUIRED
    cob: Vec = REQUIRED
    damping: Vec = REQUIRED
    added_mass: Vec | None = None
    inertia: float | Vec | None = None

    #: Word used in messages ("vehicle", "link").
    KIND: ClassVar[str] = "body"

    def __post_init__(self) -> None:
        w = _label(self.KIND, self)
        _check_required(self, w)
        as_name(f"{w}.name", self.name)
        link = self.KIND == "link"
        _set(self, "mass", as_float(f"{w}.mass", self.mass, low=0.0, low_open=True, unit="kg",
                                 why="a body needs mass; the mass matrix must be invertible"))
        _set(self, "length", as_float(
            f"{w}.length", self.length, low=0.0, low_open=link, unit="m",
            why="a link extends length along its x axis to the next joint or the end-effector"
            if link else "an extent"))
        _set(self, "width", as_float(f"{w}.width", self.width, low=0.0, unit="m",
                                  why="an extent"))
        _set(self, "volume", as_float(f"{w}.volume", self.volume, low=0.0, unit="m^3",
                                   why="the displaced volume"))
        _set(self, "com", as_tuple(f"{w}.com", self.com))
        _set(self, "cob", as_tuple(f"{w}.cob", self.cob))
        _set(self, "damping", as_tuple(f"{w}.damping", self.damping))
        if any(d > 0.0 for d in self.damping):
            raise ModelError(
                f"{w}.damping = {list(self.damping)} has a positive entry; quadratic drag "
                "coefficients follow Fossen's convention and are <= 0 (e.g. X_uu = -76.8)"
            )
        if self.added_mass is not None:
            _set(self, "added_mass", as_tuple(f"{w}.added_mass", self.added_mass))
            if any(a < 0.0 for a in self.added_mass):
                raise ModelError(f"{w}.added_mass = {list(self.added_mass)} must be >= 0")
        if self.inertia is not None:
            why = "the mass matrix must be invertible"
            if is_real(self.inertia):
                _set(self, "inertia", as_float(f"{w}.inertia", self.inertia, low=0.0,
                                               low_open=True, unit="kg m^2", why=why))
            else:
                diag = as_tuple(f"{w}.inertia", self.inertia)
                _set(self, "inertia", diag)
                if any(v <= 0.0 for v in diag):
                    raise ModelError(f"{w}.inertia = {list(diag)} kg m^2 must be positive (every "
                                     f"entry > 0: {why})")
        elif self.length == 0.0 and self.width == 0.0:
            raise ModelError(
                f"{w}: length = width = 0 gives a zero default inertia (a box, "
                "mass * (length^2 + width^2) / 12); give the body's extent or its inertia"
            )


@dataclass(frozen=True, kw_only=True)
class Vehicle(Body):
    """The vehicle body. Its frame origin is the reference point of ``q_v``."""

    KIND: ClassVar[str] = "vehicle"


@dataclass(frozen=True, kw_only=True)
class Link(Body):
    """An arm link: a body that extends ``length`` along its own x axis.

    ``joint`` is the revolute joint between this link and the previous body;
    ``None`` makes the link a rigid extension of it (e.g. the paper's Link 0,
    a fixed mount). ``radius`` [m] is the link's collision radius, ``>= 0``
    (the link a capsule: its centre line thickened by ``radius``,
    :mod:`hctctrl.model.collision`); ``None`` takes half its ``width``.
    """

    joint: Joint | None = None
    radius: float | None = None

    KIND: ClassVar[str] = "link"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.radius is not None:
            _set(self, "radius", as_float(
                f"{_label('link', self)}.radius", self.radius, low=0.0, unit="m",
                why="the link's collision radius (a capsule); leave it out for half the width"))
        if self.joint is not None:
            _instance(f"{_label('link', self)}.joint", self.joint, Joint,
                      "give Joint(name, torque_min, torque_max) or None (a rigid link)")


@dataclass(frozen=True)
class Arm:
    """A serial arm mounted on the vehicle.

    Parameters
    ----------
    mount_position : sequence of float
        Origin of the first link in the vehicle frame [m].
    mount_orientation : sequence of float
        Orientation of the first link frame relative to the vehicle frame: one
        pitch angle (planar) or roll, pitch, yaw (spatial) [rad].
    links : sequence of Link
        Links from the mount outwards; the end-effector is at the far end of the
        last link (``length`` along its x axis).
    """

    mount_position: Vec = REQUIRED
    mount_orientation: Vec = REQUIRED
    links: tuple[Link, ...] = REQUIRED

    def __post_init__(self) -> None:
        _check_required(self, "arm")
        _set(self, "mount_position", as_tuple("arm.mount_position", self.mount_position))
        _set(self, "mount_orientation", as_tuple("arm.mount_orientation", self.mount_orientation))
        _set(self, "links", _sequence("arm.links", self.links, Link,
                                      "give Link(name=..., length=..., ...) objects"))
        if not self.links:
            raise ModelError("arm.links is empty; give at least one link")

    @property
    def joints(self) -> tuple[Joint, ...]:
        """Joints in chain order (links without a joint are skipped)."""
        return tuple(link.joint for link in self.links if link.joint is not None)


@dataclass(frozen=True)
class Environment:
    """The water around the system.

    Parameters
    ----------
    water_density : float
        Density rho [kg/m^3], ``>= 0``.
    gravity : float
        Gravitational acceleration g [m/s^2], ``>= 0``, along +z (z points down);
        0 switches weight and buoyancy off (an idealisation tests use).
    current : sequence of float
        Sea current velocity zeta in the world frame [m/s].
    """

    water_density: float = 1025.0
    gravity: float = 9.81
    current: Vec = (0.0, 0.0)

    def __post_init__(self) -> None:
        _set(self, "water_density", as_float(
            "environment.water_density", self.water_density, low=0.0, unit="kg/m^3",
            why="sea water is about 1025"))
        _set(self, "gravity", as_float(
            "environment.gravity", self.gravity, low=0.0, unit="m/s^2",
            why="g acts along +z, and z points down: give the magnitude, e.g. 9.81 "
            "(0 switches weight and buoyancy off)"))
        _set(self, "current", as_tuple("environment.current", self.current))


@dataclass(frozen=True)
class SystemDescription:
    """Everything that defines an HCT-UVMS; validated as a whole at construction.

    Parameters
    ----------
    name : str
        System name.
    dimension : {"planar", "spatial"}
        Planar (vertical x-z plane, q_v = (x, z, pitch)) or spatial
        (q_v = (x, y, z, roll, pitch, yaw)).
    vehicle : Vehicle
    thrusters : sequence of Thruster
    cables : sequence of Cable
        May be empty (cable-free UVMS, eq. 9).
    arm : Arm, optional
        ``None`` (the default): a vehicle held by its thrusters and cables
        alone, ``n_q = 3`` planar or 6 spatial, no joints. Without an arm the
        *end-effector* is the vehicle frame origin: ``f_e`` is a world-frame
        force applied there (the force a tool fixed at the origin would push
        with) and J_e is the translational part of the vehicle's motion. For a
        tool point elsewhere on the vehicle, give an arm of one rigid link
        (``Link(joint=None)``) reaching it.
    environment : Environment
    default_configuration : sequence of float, optional
        ``q`` returned by ``HCTSystem.default_configuration()`` [m, rad]; zeros
        if omitted.
    notes : str
        Free text: modelling choices, sources.
    """

    name: str = REQUIRED
    dimension: Dimension = REQUIRED
    vehicle: Vehicle = REQUIRED
    thrusters: tuple[Thruster, ...] = REQUIRED
    cables: tuple[Cable, ...] = ()
    arm: Arm | None = None
    environment: Environment = field(default_factory=Environment)
    default_configuration: Vec | None = None
    notes: str = ""

    def __post_init__(self) -> None:
        _check_required(self, "the system description")
        as_name("name", self.name)
        if not isinstance(self.dimension, str) or self.dimension not in SIZES:
            raise ModelError(
                f"dimension = {short_repr(self.dimension)} is unknown; use 'planar' or 'spatial'"
            )
        if not isinstance(self.notes, str):
            raise ModelError(f"notes = {short_repr(self.notes)} must be a string (free text)")
        _instance("vehicle", self.vehicle, Vehicle, "give Vehicle(name=..., length=..., ...)")
        if self.arm is not None:
            _instance("arm", self.arm, Arm,
                      "give Arm(mount_position, mount_orientation, links) or None (no arm)")
        _instance("environment", self.environment, Environment,
                  "give Environment(water_density, gravity, current)")
        _set(self, "thrusters", _sequence("thrusters", self.thrusters, Thruster,
                                          "give Thruster(name, position, direction, f_min, "
                                          "f_max) objects"))
        _set(self, "cables", _sequence("cables", self.cables, Cable,
                                       "give Cable(name, anchor, attachment, f_min, f_max) "
                                       "objects"))
        size = SIZES[self.dimension]
        d = self.dimension
        pt, wr = size["point"], size["wrench"]
        bodies: list[Body] = [self.vehicle, *self.links]
        for body in bodies:
            w = f"body '{body.name}'"
            _check_size(f"{w}.com", body.com, pt, d)
            _check_size(f"{w}.cob", body.cob, pt, d)
            _check_size(f"{w}.damping", body.damping, wr, d)
            _check_size(f"{w}.added_mass", body.added_mass, wr, d)
            if body.inertia is not None:
                n_i = len(body.inertia) if isinstance(body.inertia, tuple) else 0
                if n_i != (0 if d == "planar" else 3):
                    raise ModelError(
                        f"{w}.inertia = {body.inertia}: a {d} body needs "
                        + ("one number (about y)" if d == "planar" else
                           "three numbers (I_xx, I_yy, I_zz about the COM, body frame)")
                    )
            elif d == "spatial" and body.width == 0.0:
                raise ModelError(
                    f"{w}: width = 0 gives a zero default I_xx (mass * width^2 / 6); give the "
                    "body's width or its inertia (I_xx, I_yy, I_zz)"
                )
        for t in self.thrusters:
            _check_size(f"thruster '{t.name}'.position", t.position, pt, d)
            _check_size(f"thruster '{t.name}'.direction", t.direction, pt, d)
            _check_size(f"thruster '{t.name}'.column", t.column, wr, d)
        for c in self.cables:
            _check_size(f"cable '{c.name}'.anchor", c.anchor, pt, d)
            _check_size(f"cable '{c.name}'.attachment", c.attachment, pt, d)
        if self.arm is not None:
            _check_size("arm.mount_position", self.arm.mount_position, pt, d)
            _check_size("arm.mount_orientation", self.arm.mount_orientation,
                        size["orientation"], d)
        _check_size("environment.current", self.environment.current, pt, d)
        for joint in self.joints:
            if d == "spatial":
                if joint.axis is None:
                    raise ModelError(
                        f"joint '{joint.name}'.axis is missing; a spatial joint needs its "
                        "rotation axis in the parent link frame, e.g. [0, 1, 0]"
                    )
                _check_size(f"joint '{joint.name}'.axis", joint.axis, 3, d)
            elif joint.axis is not None and tuple(joint.axis) != (0.0, 1.0, 0.0):
                raise ModelError(
                    f"joint '{joint.name}'.axis = {list(joint.axis)}: planar joints turn "
                    "about y; remove the axis (or use [0, 1, 0])"
                )
        names = [a.name for a in self.thrusters] + [c.name for c in self.cables]
        names += [j.name for j in self.joints]
        seen: set[str] = set()
        for n in names:
            if n in seen:
                raise ModelError(
                    f"actuator name {n!r} is used twice; give every thruster, cable and "
                    "joint a unique name"
                )
            seen.add(n)
        if not self.thrusters:
            raise ModelError("thrusters is empty; an HCT-UVMS needs at least one thruster")
        if self.default_configuration is not None:
            q0 = as_tuple("default_configuration", self.default_configuration)
            n_v = 3 if d == "planar" else 6
            n_q = n_v + len(self.joints)
            if len(q0) != n_q:
                raise ModelError(
                    f"default_configuration has {len(q0)} entries; this system has n_q = {n_q} "
                    "(vehicle pose then joint angles)"
                )
            for joint, angle in zip(self.joints, q0[n_v:]):
                lo, hi = joint.limits
                if not lo <= angle <= hi:
                    raise ModelError(
                        f"default_configuration puts joint '{joint.name}' at {angle} rad, outside "
                        f"its limits [{lo}, {hi}] rad; move the default inside them"
                    )
            _set(self, "default_configuration", q0)

    @property
    def has_arm(self) -> bool:
        """True when the system carries an arm (possibly of rigid links only)."""
        return self.arm is not None

    @property
    def links(self) -> tuple[Link, ...]:
        """The arm's links, mount first; empty without an arm."""
        return () if self.arm is None else self.arm.links

    @property
    def joints(self) -> tuple[Joint, ...]:
        """The arm's joints in chain order; empty without an arm."""
        return () if self.arm is None else self.arm.joints

    def joint_limits(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Lower and upper limits of the joint coordinates (n_m,) each [rad], +-inf if none."""
        pairs = [j.limits for j in self.joints]
        return tuple(p[0] for p in pairs), tuple(p[1] for p in pairs)

    def without_cables(self) -> SystemDescription:
        """Return the same system with every cable removed (the paper's eq. 9 case)."""
        return SystemDescription(
            name=f"{self.name} (cable-free)",
            dimension=self.dimension,
            vehicle=self.vehicle,
            thrusters=self.thrusters,
            cables=(),
            arm=self.arm,
            environment=self.environment,
            default_configuration=self.default_configuration,
            notes=self.notes,
        )
