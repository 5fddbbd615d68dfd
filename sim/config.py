"""The configuration of one closed-loop run (everything besides the system)."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Any

from hctctrl.exceptions import ConfigurationError
from hctctrl.sim.actuators.joint_motor import JointMotorParams
from hctctrl.sim.actuators.lag import ActuatorParams
from hctctrl.sim.actuators.winch import WinchParams
from hctctrl.sim.controller import ControllerParams
from hctctrl.sim.disturbance_estimator import DisturbanceEstimatorParams
from hctctrl.sim.environment import ContactParams, CurrentParams
from hctctrl.sim.estimator import EstimatorParams
from hctctrl.sim.fault_detection import LoadCellParams
from hctctrl.sim.integrator import DEFAULT_INTEGRATOR, INTEGRATORS
from hctctrl.sim.plants.catenary import CABLE_MODELS
from hctctrl.sim.posture_replan import ReplanParams
from hctctrl.sim.sensors.ideal import SensorParams
from hctctrl.sim.sensors.navigation import NavigationParams
from hctctrl.sim.supervisor import SupervisorParams
from hctctrl.sim.task import TaskParams
from hctctrl.sim.truth import Dispersion, check_perturbations

#: ``SimConfig.truth``: the plant is the nominal model, or drawn from ``dispersion``.
TRUTHS = ("nominal", "perturbed")
#: ``SimConfig.actuator_model``: first-order lags, or thrusters/winches/joint motors.
ACTUATOR_MODELS = ("lag", "real")
#: ``SimConfig.sensor_model``: pose/encoders/force, or USBL/DVL/IMU/depth/encoders/force.
SENSOR_MODELS = ("ideal", "navigation")

#: The models ``hctctrl simulate`` runs a planar system with unless told otherwise (the
#: honest loop): ``SimConfig(**HONEST_MODELS)``; a spatial system runs the defaults.
HONEST_MODELS: dict[str, Any] = {"truth": "perturbed", "actuator_model": "real",
                                 "sensor_model": "navigation"}

#: Plants a run can use (``SimConfig.plant``): see :func:`hctctrl.sim.loop.configured_plant`.
PLANTS = ("lightweight", "mujoco")

#: ``SimConfig.loop``: ``"auto"`` runs the compiled ticks (:mod:`hctctrl.sim.fast_loop`)
#: when every component is a built-in one they reproduce, else the reference loop;
#: ``"reference"`` always runs the reference loop (:meth:`hctctrl.sim.loop.Loop.run`).
LOOPS = ("auto", "reference")

#: Most control ticks of one run (the log takes about 0.5 kB per tick: 0.5 GB).
MAX_TICKS = 1_000_000


@dataclass(frozen=True)
class SimConfig:
    """Everything a run needs besides the system (SI units).

    ``sensors`` are the true sensor noise levels and rates; ``estimator`` holds
    the noise the Kalman filter assumes (its own model, equal by default).
    Built with a bad value (a non-finite or non-positive duration or period,
    a negative seed, an unknown integrator, more than :data:`MAX_TICKS`
    ticks...) it raises :class:`hctctrl.exceptions.ConfigurationError` (a ValueError) naming
    the field, the value and the fix, before anything runs.

    The defaults are the idealised loop (nominal truth, lags, ideal sensors);
    ``hctctrl simulate`` runs the honest one by default: ``truth="perturbed"``
    (drawn from ``dispersion`` with the seed, :mod:`hctctrl.sim.truth`),
    ``actuator_model="real"`` (the description's thruster and winch dynamics,
    ``winch`` substeps, ``joint_motor``) and ``sensor_model="navigation"``
    (``navigation``, fused by the disturbance filter with its own noise model
    ``disturbance``).
    """

    duration: float | None = None  # [s]; default: hold + ramp + one lap + 2 s
    dt: float = 1e-3  # control period [s]
    substeps: int = 1  # plant steps per control tick
    integrator: str = DEFAULT_INTEGRATOR  # rk4: passes the energy test (sim/integrator.py)
    plant: str = "lightweight"  # one of PLANTS
    # the plant's cables: "straight" (the controller's eq. 6) or "catenary" (planar, with the
    # rope's weight: hctctrl.sim.plants.catenary)
    cable_model: str = "straight"
    seed: int = 0
    solver: str | None = None  # QP backend of the "qp" allocator
    allocator: str = "qp"  # allocation method: hctctrl.allocation.baselines.METHODS
    settle: float | None = None  # [s]; default hold + ramp + 1
    task: TaskParams = field(default_factory=TaskParams)
    contact: ContactParams = field(default_factory=ContactParams)
    actuators: ActuatorParams = field(default_factory=ActuatorParams)
    sensors: SensorParams = field(default_factory=SensorParams)
    estimator: EstimatorParams = field(default_factory=EstimatorParams)
    controller: ControllerParams = field(default_factory=ControllerParams)
    current: CurrentParams = field(default_factory=CurrentParams)
    truth: str = "nominal"
    dispersion: Dispersion = field(default_factory=Dispersion)
    # (name, factor) pairs scaling the plant's truth on top of ``truth`` (hctctrl.sim.truth)
    perturb: tuple[tuple[str, float], ...] = ()
    actuator_model: str = "lag"
    winch: WinchParams = field(default_factory=WinchParams)  # substeps; dynamics: the cables'
    joint_motor: JointMotorParams = field(default_factory=JointMotorParams)
    sensor_model: str = "ideal"
    navigation: NavigationParams = field(default_factory=NavigationParams)
    disturbance: DisturbanceEstimatorParams = field(
        default_factory=DisturbanceEstimatorParams)
    replan: ReplanParams = field(default_factory=ReplanParams)  # with the disturbance filter
    # the winches' load cells and the loop's cable-loss detection; None: no detection
    load_cells: LoadCellParams | None = field(default_factory=LoadCellParams)
    # the supervisor around the controller (hctctrl.sim.supervisor); None: none
    supervisor: SupervisorParams | None = None
    max_speed: float = 20.0  # [m/s or rad/s] above this the run is declared diverged
    max_excursion: float = 30.0  # [m] from the start
    loop: str = "auto"  # one of LOOPS: the compiled ticks when they apply, or the reference

    def __post_init__(self) -> None:
        def bad(name: str, value: object, fix: str) -> ConfigurationError:
            return ConfigurationError(f"SimConfig.{name} = {value!r}: {fix}")

        def finite(x: object) -> bool:
            return isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x)

        if self.duration is not None and not (finite(self.duration) and self.duration > 0):
            raise bad("duration", self.duration, "give a finite time > 0 [s] (or None)")
        if not (finite(self.dt) and self.dt > 0):
            raise bad("dt", self.dt, "give a finite control period > 0 [s]")
        if isinstance(self.substeps, bool) or not isinstance(self.substeps, numbers.Integral) \
                or self.substeps < 1:
            raise bad("substeps", self.substeps, "give an integer >= 1")
        if self.integrator not in INTEGRATORS:
            raise bad("integrator", self.integrator, f"use one of {sorted(INTEGRATORS)}")
        if self.plant not in PLANTS:
            raise bad("plant", self.plant, f"use one of {list(PLANTS)}")
        if self.cable_model not in CABLE_MODELS:
            raise bad("cable_model", self.cable_model, f"use one of {list(CABLE_MODELS)}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, numbers.Integral) \
                or self.seed < 0:
            raise bad("seed", self.seed, "give an integer >= 0")
        if self.settle is not None and not (finite(self.settle) and self.settle >= 0):
            raise bad("settle", self.settle, "give a finite time >= 0 [s] (or None)")
        for name, allowed in (("truth", TRUTHS), ("actuator_model", ACTUATOR_MODELS),
                              ("sensor_model", SENSOR_MODELS), ("loop", LOOPS)):
            value = getattr(self, name)
            if value not in allowed:
                raise ConfigurationError(f"SimConfig.{name} = {value!r} is unknown; use one of "
                                      f"{list(allowed)}")
        object.__setattr__(self, "perturb", check_perturbations(self.perturb))
        if not (finite(self.contact.force) and self.contact.force >= 0):
            raise bad("contact.force", self.contact.force, "give a finite force >= 0 [N]")
        if not finite(self.current.amplitude):
            raise bad("current.amplitude", self.current.amplitude, "give a finite speed [m/s]")
        if not (finite(self.current.period) and self.current.period > 0):
            raise bad("current.period", self.current.period, "give a finite period > 0 [s]")
        n = self.total_time() / self.dt
        if n > MAX_TICKS:
            raise ConfigurationError(
                f"a run of {self.total_time():g} s at dt = {self.dt:g} s is {n:.3g} ticks, more "
                f"than {MAX_TICKS:.0e} (its log would take about {n * 500 / 1e9:.3g} GB); "
                "shorten the duration or lower the control rate")
        if self.n_ticks() < 1:
            raise ConfigurationError(
                f"a run of {self.total_time():g} s is shorter than one control period "
                f"(dt = {self.dt:g} s); give a longer duration")

    def total_time(self) -> float:
        """Simulated duration [s]."""
        if self.duration is not None:
            return float(self.duration)
        t = self.task
        return t.t_hold + t.t_ramp + t.period + t.t_ramp * 0.5 + 2.0

    def settle_time(self) -> float:
        """Start of the metrics window [s]."""
        return self.settle if self.settle is not None else self.task.t_hold + self.task.t_ramp + 1

    def n_ticks(self) -> int:
        """Number of control ticks of the run."""
        return int(round(self.total_time() / self.dt))
