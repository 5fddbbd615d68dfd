"""Truth versus nominal: the plant's own system, drawn from documented dispersions.

The controller, the allocator and the filter keep the *nominal* system (the
description they are given). The plant simulates a *true* system: the nominal
one with its parameters drawn once per run from :class:`Dispersion`, thruster
gains the allocator does not know, and a water current that differs from the
nominal one and varies slowly in magnitude and direction.

Every draw is Gaussian with the standard deviation below, clipped to +-3
sigma (so that masses, volumes and coefficients keep their sign), from a
generator seeded by the run's seed. The values are typical uncertainties of
an ROV model that has not been identified in a tank; they are not tuned to the
closed loop's results:

=========================  ============  ==========================================
parameter                  1 sigma       basis
=========================  ============  ==========================================
displaced volume           2 % (rel.)    foam, payload and trim changes; the audit's
                                         1-2 % case
mass                       1 % (rel.)    weighed, but tools and wet cables vary
COM offset                 1 cm / axis   the audit's +1 cm case; payload placement
COB offset                 0.5 cm / axis computed from CAD, better known than the COM
added mass                 20 % (rel.)   analytical estimates (ellipsoid, strip
                                         theory) against tank tests: 10-30 %
drag coefficients          20 % (rel.)   empirical quadratic drag: 10-30 %
cable anchor positions     5 cm / axis   surveyed winch exit and sheave geometry
thruster gains             5 % (rel.)    unit-to-unit spread and inflow losses
current offset, x          0.1 m/s       what a current meter or a model misses
current offset, z          0.02 m/s      vertical currents are an order of magnitude
                                         below horizontal ones away from structures
current magnitude swing    20 % (rel.)   tidal / turbulent variation, period
                                         U(60, 180) s
current heading swing      10 deg        period U(120, 300) s; the x-z plane sees
                                         the projection of the horizontal current
=========================  ============  ==========================================

:func:`nominal_truth` gives the truth equal to the nominal model (``--truth
nominal``).

A specific plant error (``SimConfig.perturb``, ``--perturb NAME=FACTOR``):
:func:`scaled_truth` multiplies the named parameters of a truth (nominal or
drawn) by their factors, in the plant only; the controller, the filter and
the allocator keep the nominal system. The names are :data:`PERTURBATIONS`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from hctctrl.exceptions import ConfigurationError
from hctctrl.model.description import Body, SystemDescription
from hctctrl.model.dynamics import default_added_mass
from hctctrl.model.system import HCTSystem


@dataclass(frozen=True)
class Dispersion:
    """Standard deviations of the truth draw (module table) [relative, m, m/s, deg, s]."""

    volume: float = 0.02
    mass: float = 0.01
    com: float = 0.01
    cob: float = 0.005
    added_mass: float = 0.20
    drag: float = 0.20
    anchor: float = 0.05
    thruster_gain: float = 0.05
    current_offset: float = 0.1
    current_offset_vertical: float = 0.02
    current_swing: float = 0.20
    current_turn_deg: float = 10.0
    swing_period: tuple[float, float] = (60.0, 180.0)
    turn_period: tuple[float, float] = (120.0, 300.0)
    clip: float = 3.0  # draws are clipped to +- clip sigma

    #: The standard deviations :meth:`scaled` multiplies (not the periods, not the clip).
    SIGMAS = ("volume", "mass", "com", "cob", "added_mass", "drag", "anchor", "thruster_gain",
              "current_offset", "current_offset_vertical", "current_swing",
              "current_turn_deg")

    def scaled(self, factor: float) -> Dispersion:
        """These dispersions, every standard deviation times ``factor`` (``--dispersion-scale``).

        The periods of the current's variation and the clip (in sigmas) stay.

        Parameters
        ----------
        factor : float
            The multiplier, finite and >= 0 (0: the nominal system) [-].

        Raises
        ------
        ConfigurationError
            For a negative or non-finite factor.
        """
        if not (isinstance(factor, (int, float)) and math.isfinite(factor) and factor >= 0):
            raise ConfigurationError(f"dispersion scale {factor!r}: give a finite factor >= 0 "
                                     "(1: the documented dispersions, 2: twice them)")
        return dataclasses.replace(self, **{k: getattr(self, k) * factor for k in self.SIGMAS})


@dataclass(frozen=True)
class SlowCurrent:
    """A current varying slowly in magnitude and heading around ``mean`` (world, planar).

    The horizontal current's speed swings and its heading turns out of the
    x-z plane, which sees its projection; the vertical part stays:
    ``zeta_x(t) = mean_x (1 + swing sin(2 pi t / T_s + p_s)) cos(turn sin(2 pi t / T_t + p_t))``,
    ``zeta_z(t) = mean_z``.
    """

    mean: tuple[float, float]
    swing: float = 0.0
    swing_period: float = math.inf
    swing_phase: float = 0.0
    turn: float = 0.0  # [rad]
    turn_period: float = math.inf
    turn_phase: float = 0.0

    @property
    def varies(self) -> bool:
        """Whether the current changes with time."""
        return bool(self.swing or self.turn)

    def at(self, t: float) -> tuple[float, float]:
        """Current (x, z) at time ``t`` [m/s].

        Parameters
        ----------
        t : float
            Simulated time [s].
        """
        if not self.varies:
            return self.mean
        gain = 1.0 + self.swing * math.sin(2 * math.pi * t / self.swing_period + self.swing_phase)
        ang = self.turn * math.sin(2 * math.pi * t / self.turn_period + self.turn_phase)
        x, z = self.mean
        return x * gain * math.cos(ang), z


@dataclass(frozen=True)
class Truth:
    """The plant's true system and what was drawn.

    Attributes
    ----------
    system : HCTSystem
        The true system (its environment current is ``current.mean``).
    thruster_gain : numpy.ndarray
        Applied thrust = gain * thrust the actuator model produces (n_t,) [-].
    current : SlowCurrent
        The true current over time.
    kind : str
        ``"nominal"`` or ``"perturbed"``.
    parameters : dict
        Flat record of the drawn values (for summary.json and campaign.csv).
    dispersion : Dispersion or None
        The dispersion used (None for the nominal truth).
    """

    system: HCTSystem
    thruster_gain: np.ndarray
    current: SlowCurrent
    kind: str
    parameters: dict[str, float] = field(default_factory=dict)
    dispersion: Dispersion | None = None
    perturb: dict[str, float] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """JSON-ready record: kind, dispersion, drawn parameters and the factors applied."""
        return {"kind": self.kind,
                "dispersion": None if self.dispersion is None
                else dataclasses.asdict(self.dispersion),
                "parameters": dict(self.parameters),
                "perturb": dict(self.perturb)}


def truth_rng(seed: int) -> np.random.Generator:
    """The generator of a run's truth draw (independent of the sensors' generators).

    Parameters
    ----------
    seed : int
        Seed of the run.
    """
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(7,)))


def nominal_truth(system: HCTSystem) -> Truth:
    """The truth equal to the nominal model: unit gains, the nominal constant current.

    Parameters
    ----------
    system : HCTSystem
        The system.
    """
    cur = system.description.environment.current
    return Truth(system, np.ones(system.n_t), SlowCurrent((float(cur[0]), float(cur[1]))),
                 "nominal", {})


class _Draw:
    def __init__(self, rng: np.random.Generator, clip: float) -> None:
        self.rng, self.clip = rng, clip
        self.record: dict[str, float] = {}

    def normal(self, sigma: float, size: int | None = None) -> Any:
        x = np.clip(self.rng.standard_normal(size), -self.clip, self.clip)
        return sigma * x

    def relative(self, name: str, value: float, sigma: float) -> float:
        out = float(value * (1.0 + self.normal(sigma)))
        self.record[name] = out
        return out

    def offsets(self, name: str, value: tuple[float, ...], sigma: float) -> tuple[float, ...]:
        out = tuple(float(v) for v in np.asarray(value) + self.normal(sigma, len(value)))
        for i, v in enumerate(out):
            self.record[f"{name}[{i}]"] = v
        return out

    def scaled(self, name: str, value: tuple[float, ...], sigma: float) -> tuple[float, ...]:
        out = tuple(float(v) for v in np.asarray(value) * (1.0 + self.normal(sigma, len(value))))
        for i, v in enumerate(out):
            self.record[f"{name}[{i}]"] = v
        return out


B = TypeVar("B", bound=Body)


def _body(d: _Draw, body: B, rho: float, planar: bool, disp: Dispersion) -> B:
    w = body.name
    added = default_added_mass(body, rho, planar)  # of the nominal geometry
    return dataclasses.replace(
        body,
        volume=d.relative(f"{w}.volume", body.volume, disp.volume),
        mass=d.relative(f"{w}.mass", body.mass, disp.mass),
        com=d.offsets(f"{w}.com", body.com, disp.com),
        cob=d.offsets(f"{w}.cob", body.cob, disp.cob),
        damping=d.scaled(f"{w}.damping", body.damping, disp.drag),
        added_mass=d.scaled(f"{w}.added_mass", added, disp.added_mass),
    )


def perturbed_truth(system: HCTSystem, dispersion: Dispersion,
                    rng: np.random.Generator) -> Truth:
    """Draw a true system around the nominal ``system`` (planar; module table).

    Parameters
    ----------
    system : HCTSystem
        The nominal system (the controller's model).
    dispersion : Dispersion
        Standard deviations.
    rng : numpy.random.Generator
        Seeded generator (the run's).
    """
    desc: SystemDescription = system.description
    disp = dispersion
    d = _Draw(rng, disp.clip)
    rho = desc.environment.water_density
    planar = desc.dimension == "planar"
    vehicle = _body(d, desc.vehicle, rho, planar, disp)
    links = tuple(_body(d, lk, rho, planar, disp) for lk in desc.links)
    gains = np.array([d.relative(f"{t.name}.gain", 1.0, disp.thruster_gain)
                      for t in desc.thrusters])
    nominal_cur = desc.environment.current
    off = d.normal(1.0, len(nominal_cur)) * disp.current_offset
    off[-1] *= disp.current_offset_vertical / disp.current_offset if disp.current_offset else 0.0
    mean = tuple(float(v) for v in np.asarray(nominal_cur) + off)
    for i, v in enumerate(mean):
        d.record[f"current.mean[{i}]"] = v
    swing = abs(float(d.normal(disp.current_swing)))
    turn = math.radians(float(d.normal(disp.current_turn_deg)))
    current = SlowCurrent(
        mean=(mean[0], mean[1]),
        swing=swing,
        swing_period=float(rng.uniform(*disp.swing_period)),
        swing_phase=float(rng.uniform(0.0, 2 * math.pi)),
        turn=turn,
        turn_period=float(rng.uniform(*disp.turn_period)),
        turn_phase=float(rng.uniform(0.0, 2 * math.pi)),
    )
    d.record.update({"current.swing": swing, "current.turn_rad": turn,
                     "current.swing_period_s": current.swing_period,
                     "current.turn_period_s": current.turn_period})
    # cables last: a system and its cable-free version drawn with the same seed share
    # every other parameter
    cables = tuple(
        dataclasses.replace(c, anchor=d.offsets(f"{c.name}.anchor", c.anchor, disp.anchor))
        for c in desc.cables
    )
    env = dataclasses.replace(desc.environment, current=mean)
    true_desc = dataclasses.replace(
        desc, name=f"{desc.name} (truth)", vehicle=vehicle,
        arm=None if desc.arm is None else dataclasses.replace(desc.arm, links=links),
        cables=cables, environment=env)
    return Truth(HCTSystem(true_desc), gains, current, "perturbed", d.record, disp)


#: The truth parameters a factor can scale (``SimConfig.perturb``, ``--perturb NAME=FACTOR``):
#: name -> what it multiplies.
PERTURBATIONS: dict[str, str] = {
    "vehicle.volume": "the vehicle's displaced volume (its buoyancy)",
    "vehicle.mass": "the vehicle's mass",
    "vehicle.added_mass": "the vehicle's added-mass coefficients",
    "vehicle.damping": "the vehicle's drag coefficients",
    "links.volume": "every arm link's displaced volume",
    "links.mass": "every arm link's mass",
    "thruster_gain": "every thruster's gain (applied thrust / produced thrust)",
    "cable.stiffness": "every cable's axial stiffness EA (the winch model's rope)",
}


def check_perturbations(items: Iterable[tuple[str, float]], label: str = "SimConfig.perturb"
                        ) -> tuple[tuple[str, float], ...]:
    """``(name, factor)`` pairs checked: known names, each once, finite factors > 0.

    Parameters
    ----------
    items : iterable of (str, float)
        The factors [-] by parameter name (:data:`PERTURBATIONS`).
    label : str
        How a message names the value (``SimConfig.perturb``, ``--perturb``).

    Raises
    ------
    ConfigurationError
        An unknown or repeated name, a factor that is not a finite number > 0.
    """
    out: list[tuple[str, float]] = []

    def shown(x: object) -> str:
        return f"{x:g}" if isinstance(x, float) else repr(x)

    for item in items:
        try:
            name, factor = item
        except (TypeError, ValueError):
            raise ConfigurationError(f"{label} {item!r}: give (NAME, FACTOR) pairs, e.g. "
                                     "('vehicle.volume', 0.96)") from None
        if name not in PERTURBATIONS:
            raise ConfigurationError(f"{label} {name}={shown(factor)}: no parameter {name!r}; use "
                                     f"one of {', '.join(PERTURBATIONS)}")
        if any(name == n for n, _ in out):
            raise ConfigurationError(f"{label} {name}: given twice; give each parameter once")
        if isinstance(factor, bool) or not isinstance(factor, (int, float)) \
                or not math.isfinite(factor) or factor <= 0:
            raise ConfigurationError(f"{label} {name}={shown(factor)}: the factor must be a finite "
                                     "number > 0 (1 is the nominal value), e.g. 0.96")
        out.append((name, float(factor)))
    return tuple(out)


def parse_perturbations(texts: Sequence[str], label: str = "--perturb"
                        ) -> tuple[tuple[str, float], ...]:
    """``NAME=FACTOR`` texts (e.g. ``vehicle.volume=0.96``), parsed and checked.

    Parameters
    ----------
    texts : sequence of str
        One ``NAME=FACTOR`` per parameter.
    label : str
        How a message names the value (the option typed).

    Raises
    ------
    ConfigurationError
        Not ``NAME=FACTOR``, a factor that is not a number, and the checks
        of :func:`check_perturbations`.
    """
    pairs: list[tuple[str, float]] = []
    for text in texts:
        name, sep, value = text.partition("=")
        if not sep or not name.strip():
            raise ConfigurationError(f"{label} {text!r}: write NAME=FACTOR, e.g. "
                                     f"vehicle.volume=0.96 (NAME one of "
                                     f"{', '.join(PERTURBATIONS)})")
        try:
            factor = float(value)
        except ValueError:
            raise ConfigurationError(f"{label} {text!r}: FACTOR must be a number, e.g. "
                                     f"{name.strip()}=0.96") from None
        pairs.append((name.strip(), factor))
    return check_perturbations(pairs, label)


def _scaled_body(body: B, factors: dict[str, float], prefix: str, rho: float,
                 planar: bool) -> B:
    """``body`` with its volume, mass, added mass and drag scaled by ``prefix.*`` factors."""
    f = {k[len(prefix) + 1:]: v for k, v in factors.items() if k.startswith(prefix + ".")}
    if not f:
        return body
    # the added mass is kept at the unscaled body's (its geometry is unchanged)
    added = body.added_mass if body.added_mass is not None else default_added_mass(
        body, rho, planar)
    return dataclasses.replace(
        body,
        volume=body.volume * f.get("volume", 1.0),
        mass=body.mass * f.get("mass", 1.0),
        added_mass=tuple(float(a) * f.get("added_mass", 1.0) for a in added),
        damping=tuple(float(d) * f.get("damping", 1.0) for d in body.damping),
    )


def scaled_truth(truth: Truth, perturb: Iterable[tuple[str, float]]) -> Truth:
    """``truth`` with the named parameters multiplied by their factors (module notes).

    Parameters
    ----------
    truth : Truth
        The nominal or drawn truth.
    perturb : iterable of (str, float)
        ``(name, factor)`` pairs (:data:`PERTURBATIONS`), checked by
        :func:`check_perturbations`.
    """
    factors = dict(check_perturbations(perturb))
    if not factors:
        return truth
    desc = truth.system.description
    rho = desc.environment.water_density
    planar = desc.dimension == "planar"
    vehicle = _scaled_body(desc.vehicle, factors, "vehicle", rho, planar)
    links = tuple(_scaled_body(lk, factors, "links", rho, planar) for lk in desc.links)
    k = factors.get("cable.stiffness", 1.0)
    cables = tuple(dataclasses.replace(c, winch=dataclasses.replace(
        c.winch, axial_stiffness=c.winch.axial_stiffness * k)) for c in desc.cables) \
        if k != 1.0 else desc.cables
    true_desc = dataclasses.replace(
        desc, vehicle=vehicle,
        arm=None if desc.arm is None else dataclasses.replace(desc.arm, links=links),
        cables=cables)
    gains = truth.thruster_gain * factors.get("thruster_gain", 1.0)
    return dataclasses.replace(truth, system=HCTSystem(true_desc), thruster_gain=gains,
                               perturb=factors)
