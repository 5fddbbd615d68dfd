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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from hctctrl.exceptions import ModelError

Dimension = Literal["planar", "spatial"]
Vec = tuple[float, ...]

#: Number of components of a point, a damping/added-mass diagonal, a current
#: vector and a mount orientation, per dimension.
SIZES: dict[str, dict[str, int]] = {
    "planar": {"point": 2, "wrench": 3, "orientation": 1, "axis": 0},
    "spatial": {"point": 3, "wrench": 6, "orientation": 3, "axis": 3},
}


def _vec(where: str, value: Any) -> Vec:
    try:
        out = tuple(float(v) for v in value)
    except TypeError as exc:
        raise ModelError(f"{where} = {value!r} must be a sequence of numbers") from exc
    except ValueError as exc:
        raise ModelError(f"{where} = {value!r} contains a non-number") from exc
    for v in out:
        if not math.isfinite(v):
            raise ModelError(f"{where} = {list(out)} contains NaN or inf; pass finite numbers")
    return out


def _num(where: str, value: Any) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{where} = {value!r} must be a number") from exc
    if not math.isfinite(out):
        raise ModelError(f"{where} = {out} is not finite; pass a finite number")
    return out


def _unit(where: str, value: Any) -> Vec:
    vec = _vec(where, value)
    norm = math.sqrt(sum(v * v for v in vec))
    if norm < 1e-12:
        raise ModelError(f"{where} = {list(vec)} has zero length; give a non-zero direction")
    return tuple(v / norm for v in vec)


def _bounds(where: str, lower: float, upper: float) -> None:
    if lower > upper:
        raise ModelError(
            f"{where}: lower bound {lower} is above upper bound {upper}; "
            "swap them or fix the limits"
        )


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _check_size(where: str, value: Vec | None, size: int, dimension: str) -> None:
    if value is not None and len(value) != size:
        raise ModelError(
            f"{where} = {list(value)} has {len(value)} components; a {dimension} system "
            f"needs {size}"
        )


@dataclass(frozen=True)
class Thruster:
    """A thruster, a pure force generator fixed to the vehicle (paper eq. 5).

    Parameters
    ----------
    name : str
        Unique actuator name.
    position : sequence of float
        A point of the line of action in the vehicle frame [m].
    direction : sequence of float
        Direction of positive thrust in the vehicle frame (normalised) [-].
    f_min, f_max : float
        Thrust limits [N]; ``f_min <= f_max`` (thrusters may push both ways).
    """

    name: str
    position: Vec
    direction: Vec
    f_min: float
    f_max: float

    def __post_init__(self) -> None:
        w = f"thruster '{self.name}'"
        _set(self, "position", _vec(f"{w}.position", self.position))
        _set(self, "direction", _unit(f"{w}.direction", self.direction))
        _set(self, "f_min", _num(f"{w}.f_min", self.f_min))
        _set(self, "f_max", _num(f"{w}.f_max", self.f_max))
        _bounds(f"{w}.f_min/f_max", self.f_min, self.f_max)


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
    """

    name: str
    anchor: Vec
    attachment: Vec
    f_min: float
    f_max: float

    def __post_init__(self) -> None:
        w = f"cable '{self.name}'"
        _set(self, "anchor", _vec(f"{w}.anchor", self.anchor))
        _set(self, "attachment", _vec(f"{w}.attachment", self.attachment))
        _set(self, "f_min", _num(f"{w}.f_min", self.f_min))
        _set(self, "f_max", _num(f"{w}.f_max", self.f_max))
        if self.f_min < 0.0:
            raise ModelError(
                f"{w}.f_min = {self.f_min} N is negative; a cable can only pull, use f_min >= 0 "
                "(a small positive value keeps it taut)"
            )
        _bounds(f"{w}.f_min/f_max", self.f_min, self.f_max)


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
    """

    name: str
    torque_min: float
    torque_max: float
    axis: Vec | None = None
    offset: float = 0.0

    def __post_init__(self) -> None:
        w = f"joint '{self.name}'"
        _set(self, "torque_min", _num(f"{w}.torque_min", self.torque_min))
        _set(self, "torque_max", _num(f"{w}.torque_max", self.torque_max))
        _bounds(f"{w}.torque_min/torque_max", self.torque_min, self.torque_max)
        _set(self, "offset", _num(f"{w}.offset", self.offset))
        if self.axis is not None:
            _set(self, "axis", _unit(f"{w}.axis", self.axis))


@dataclass(frozen=True, kw_only=True)
class Body:
    """Rigid-body and hydrodynamic data shared by the vehicle and the arm links.

    Parameters
    ----------
    name : str
        Body name.
    length, width : float
        Extent along the body x axis and across it [m]; used for the default
        inertia (a box) and added mass (a cylinder, strip theory).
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
        uses the strip-theory estimate of :mod:`hctctrl.model.dynamics`.
    inertia : float or sequence of float, optional
        Rotational inertia about the COM [kg m^2]: planar, one float (about y);
        spatial, the diagonal ``(I_xx, I_yy, I_zz)`` in the body frame. ``None``
        uses a box of length ``length`` and square section ``width``: planar
        ``mass * (length**2 + width**2) / 12``; spatial the same for I_yy and
        I_zz and ``mass * width**2 / 6`` for I_xx.
    """

    name: str
    length: float
    width: float
    mass: float
    volume: float
    com: Vec
    cob: Vec
    damping: Vec
    added_mass: Vec | None = None
    inertia: float | Vec | None = None

    def __post_init__(self) -> None:
        w = f"body '{self.name}'"
        for attr in ("length", "width", "mass", "volume"):
            _set(self, attr, _num(f"{w}.{attr}", getattr(self, attr)))
        if self.mass <= 0.0:
            raise ModelError(f"{w}.mass = {self.mass} kg must be positive")
        for attr in ("length", "width", "volume"):
            if getattr(self, attr) < 0.0:
                raise ModelError(f"{w}.{attr} = {getattr(self, attr)} must be >= 0")
        _set(self, "com", _vec(f"{w}.com", self.com))
        _set(self, "cob", _vec(f"{w}.cob", self.cob))
        _set(self, "damping", _vec(f"{w}.damping", self.damping))
        if any(d > 0.0 for d in self.damping):
            raise ModelError(
                f"{w}.damping = {list(self.damping)} has a positive entry; quadratic drag "
                "coefficients follow Fossen's convention and are <= 0 (e.g. X_uu = -76.8)"
            )
        if self.added_mass is not None:
            _set(self, "added_mass", _vec(f"{w}.added_mass", self.added_mass))
            if any(a < 0.0 for a in self.added_mass):
                raise ModelError(f"{w}.added_mass = {list(self.added_mass)} must be >= 0")
        if self.inertia is not None:
            if isinstance(self.inertia, (int, float)):
                _set(self, "inertia", _num(f"{w}.inertia", self.inertia))
            else:
                _set(self, "inertia", _vec(f"{w}.inertia", self.inertia))
            values = self.inertia if isinstance(self.inertia, tuple) else (self.inertia,)
            if any(v <= 0.0 for v in values):
                raise ModelError(f"{w}.inertia = {self.inertia} kg m^2 must be positive")


@dataclass(frozen=True, kw_only=True)
class Vehicle(Body):
    """The vehicle body. Its frame origin is the reference point of ``q_v``."""


@dataclass(frozen=True, kw_only=True)
class Link(Body):
    """An arm link: a body that extends ``length`` along its own x axis.

    ``joint`` is the revolute joint between this link and the previous body;
    ``None`` makes the link a rigid extension of it (e.g. the paper's Link 0,
    a fixed mount).
    """

    joint: Joint | None = None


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

    mount_position: Vec
    mount_orientation: Vec
    links: tuple[Link, ...]

    def __post_init__(self) -> None:
        _set(self, "mount_position", _vec("arm.mount_position", self.mount_position))
        _set(self, "mount_orientation", _vec("arm.mount_orientation", self.mount_orientation))
        _set(self, "links", tuple(self.links))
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
        Density rho [kg/m^3].
    gravity : float
        Gravitational acceleration g [m/s^2], along +z (z points down).
    current : sequence of float
        Sea current velocity zeta in the world frame [m/s].
    """

    water_density: float = 1025.0
    gravity: float = 9.81
    current: Vec = (0.0, 0.0)

    def __post_init__(self) -> None:
        _set(self, "water_density", _num("environment.water_density", self.water_density))
        _set(self, "gravity", _num("environment.gravity", self.gravity))
        _set(self, "current", _vec("environment.current", self.current))
        if self.water_density < 0.0:
            raise ModelError(f"environment.water_density = {self.water_density} must be >= 0")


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
    arm : Arm
    environment : Environment
    default_configuration : sequence of float, optional
        ``q`` returned by ``HCTSystem.default_configuration()`` [m, rad]; zeros
        if omitted.
    notes : str
        Free text: modelling choices, sources.
    """

    name: str
    dimension: Dimension
    vehicle: Vehicle
    thrusters: tuple[Thruster, ...]
    cables: tuple[Cable, ...]
    arm: Arm
    environment: Environment = field(default_factory=Environment)
    default_configuration: Vec | None = None
    notes: str = ""

    def __post_init__(self) -> None:
        if self.dimension not in SIZES:
            raise ModelError(
                f"dimension = {self.dimension!r} is unknown; use 'planar' or 'spatial'"
            )
        _set(self, "thrusters", tuple(self.thrusters))
        _set(self, "cables", tuple(self.cables))
        size = SIZES[self.dimension]
        d = self.dimension
        pt, wr = size["point"], size["wrench"]
        bodies: list[Body] = [self.vehicle, *self.arm.links]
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
        for t in self.thrusters:
            _check_size(f"thruster '{t.name}'.position", t.position, pt, d)
            _check_size(f"thruster '{t.name}'.direction", t.direction, pt, d)
        for c in self.cables:
            _check_size(f"cable '{c.name}'.anchor", c.anchor, pt, d)
            _check_size(f"cable '{c.name}'.attachment", c.attachment, pt, d)
        _check_size("arm.mount_position", self.arm.mount_position, pt, d)
        _check_size("arm.mount_orientation", self.arm.mount_orientation, size["orientation"], d)
        _check_size("environment.current", self.environment.current, pt, d)
        for joint in self.arm.joints:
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
        names += [j.name for j in self.arm.joints]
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
            q0 = _vec("default_configuration", self.default_configuration)
            n_q = (3 if d == "planar" else 6) + len(self.arm.joints)
            if len(q0) != n_q:
                raise ModelError(
                    f"default_configuration has {len(q0)} entries; this system has n_q = {n_q} "
                    "(vehicle pose then joint angles)"
                )
            _set(self, "default_configuration", q0)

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
