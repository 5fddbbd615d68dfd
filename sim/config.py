"""The configuration of one closed-loop run (everything besides the system)."""

from __future__ import annotations

from dataclasses import dataclass, field

from sim.actuators.lag import ActuatorParams
from sim.controller import ControllerParams
from sim.environment import ContactParams, CurrentParams
from sim.estimator import EstimatorParams
from sim.sensors.planar import SensorParams
from sim.task import TaskParams


@dataclass(frozen=True)
class SimConfig:
    """Everything a run needs besides the system (SI units).

    ``sensors`` are the true sensor noise levels and rates; ``estimator`` holds
    the noise the Kalman filter assumes (its own model, equal by default).
    """

    duration: float | None = None  # [s]; default: hold + ramp + one lap + 2 s
    dt: float = 1e-3  # control period [s]
    substeps: int = 1  # plant steps per control tick
    integrator: str = "semi_implicit_euler"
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
    max_speed: float = 20.0  # [m/s or rad/s] above this the run is declared diverged
    max_excursion: float = 30.0  # [m] from the start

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
