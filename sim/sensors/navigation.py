"""Realistic navigation and wrist sensors: USBL, DVL, IMU (and its gyro), depth, encoders, force.

Each sensor measures the *true* state (:class:`hctctrl.sim.plants.base.PlantState`) at
its own rate with its own noise; drifting biases are random walks advanced by
the time since the sensor's previous sample. The estimator never reads these
noise levels: it has its own model (:class:`hctctrl.sim.estimator.EstimatorParams`).

==========  =======  ==================================================  =====================
sensor      rate     true noise                                          basis (typical)
==========  =======  ==================================================  =====================
usbl        5 Hz     position (x, z), ``sqrt(2 cm^2 + (0.2 % range)^2)``  USBL 0.1-0.5 % of slant
                     per axis, range from the transceiver (platform,       range (e.g. Sonardyne
                     x = 25 m, z = 0)                                      Mini-Ranger 2, Evologics
                                                                           S2CR USBL), 1-10 Hz
dvl         8 Hz     velocity (x, z) in the world (a DVL with AHRS),      Nortek DVL1000: +-0.1 %
                     5 mm/s                                               +-0.1 cm/s long term,
                                                                          mm/s single ping
imu         100 Hz   pitch 3.5 mrad (0.2 deg) + bias random walk          Xsens MTi-630 AHRS: 0.2
                     1e-4 rad/s^0.5; pitch rate 1.2 mrad/s + bias          deg pitch, 0.007 deg/s
                     random walk 2e-5 rad/s/s^0.5                          /sqrt(Hz), 8 deg/h
depth       10 Hz    z, 5 mm                                              pressure sensor, 2 mm
                                                                          resolution (MS5837-30BA)
encoders    250 Hz   joint angles, 1.1e-4 rad                             14-bit absolute encoder
                                                                          (quantisation/sqrt 12)
force       250 Hz   force along s, 0.5 N + bias: N(0, 0.5 N) left after  sealed 6-axis wrist
                     the tare, random walk 0.02 N/s^0.5                   sensor (assumption)
==========  =======  ==================================================  =====================

The planar set is :func:`navigation_sensors`. The DVL and the gyro (the
IMU's rate channel alone, :class:`GyroSensor`) also serve the spatial frame:
:func:`hctctrl.sim.sensors.ideal.ideal_sensors` adds them to the ideal set (the spatial
runs' sensors), with these rates and noise figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hctctrl.sim.frames import TaskFrame
from hctctrl.sim.plants.base import PlantState
from hctctrl.sim.sensors.base import CoordinateSensor, GaussianNoise, Sensor


@dataclass(frozen=True)
class NavigationParams:
    """True rates [Hz] and noise levels [SI] of :func:`navigation_sensors` (module table)."""

    usbl_rate: float = 5.0
    usbl_floor: float = 0.02
    usbl_fraction: float = 0.002
    usbl_origin: tuple[float, float] = (25.0, 0.0)
    dvl_rate: float = 8.0
    dvl_std: float = 0.005
    imu_rate: float = 100.0
    pitch_std: float = 3.5e-3
    pitch_bias_walk: float = 1e-4
    rate_std: float = 1.2e-3
    rate_bias_walk: float = 2e-5
    depth_rate: float = 10.0
    depth_std: float = 0.005
    encoder_rate: float = 250.0
    encoder_std: float = 1.1e-4
    force_rate: float = 250.0
    force_std: float = 0.5
    force_bias: float = 0.5
    force_bias_walk: float = 0.02


class _Walk:
    """A random-walk bias ``b += sigma sqrt(dt) N(0, 1)`` advanced at each sample."""

    def __init__(self, sigma: np.ndarray, initial: np.ndarray | None = None) -> None:
        self.sigma = np.asarray(sigma, dtype=float)
        self.value = np.zeros(self.sigma.shape) if initial is None else np.array(initial)
        self.t = -math.inf

    def advance(self, t: float, rng: np.random.Generator) -> np.ndarray:
        if math.isfinite(self.t) and t > self.t:
            self.value = self.value + self.sigma * math.sqrt(t - self.t) * rng.standard_normal(
                self.sigma.shape)
        self.t = t
        return self.value


class UsblSensor:
    """Vehicle position (x, z) [m], noise growing with the slant range (``name = "usbl"``).

    Parameters
    ----------
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    params : NavigationParams
        Noise levels, rates and biases of the navigation sensors.
    """

    name = "usbl"

    def __init__(self, frame: TaskFrame, params: NavigationParams) -> None:
        self.frame, self.p, self.rate = frame, params, float(params.usbl_rate)
        self.origin = np.array(params.usbl_origin, dtype=float)

    def measure(self, state: PlantState, rng: np.random.Generator) -> np.ndarray:
        """Position plus range-dependent noise.

        Parameters
        ----------
        state : PlantState
            The plant's true state.
        rng : np.random.Generator
            Random generator of the run (seeded).
        """
        pos = state.q[self.frame.position]
        rng_m = float(np.linalg.norm(pos - self.origin))
        std = math.hypot(self.p.usbl_floor, self.p.usbl_fraction * rng_m)
        return pos + std * rng.standard_normal(2)


class DvlSensor:
    """Vehicle velocity in the world [m/s] (``name = "dvl"``).

    The rates of the frame's position entries: (x, z) for the planar frame,
    (x, y, z) for the spatial one; the DVL's body-frame velocity turned into
    the world by its AHRS, as the module table says, ``dvl_std`` per axis.

    Parameters
    ----------
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    params : NavigationParams
        Noise levels, rates and biases of the navigation sensors.
    """

    name = "dvl"

    def __init__(self, frame: TaskFrame, params: NavigationParams) -> None:
        self.frame, self.rate = frame, float(params.dvl_rate)
        n_pos = frame.position.stop - frame.position.start
        self.noise = GaussianNoise([params.dvl_std] * n_pos)

    def measure(self, state: PlantState, rng: np.random.Generator) -> np.ndarray:
        """Velocity plus noise.

        Parameters
        ----------
        state : PlantState
            The plant's true state.
        rng : np.random.Generator
            Random generator of the run (seeded).
        """
        return state.qd[self.frame.position] + self.noise.sample(rng)


class ImuSensor:
    """Pitch [rad] and pitch rate [rad/s] with drifting biases (``name = "imu"``).

    Parameters
    ----------
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    params : NavigationParams
        Noise levels, rates and biases of the navigation sensors.
    """

    name = "imu"

    def __init__(self, frame: TaskFrame, params: NavigationParams) -> None:
        self.frame, self.rate = frame, float(params.imu_rate)
        self.noise = GaussianNoise([params.pitch_std, params.rate_std])
        self.bias = _Walk(np.array([params.pitch_bias_walk, params.rate_bias_walk]))
        self.index = frame.pose.start + 2  # pitch within (x, z, theta)

    def measure(self, state: PlantState, rng: np.random.Generator) -> np.ndarray:
        """Pitch and rate plus bias plus noise.

        Parameters
        ----------
        state : PlantState
            The plant's true state.
        rng : np.random.Generator
            Random generator of the run (seeded).
        """
        b = self.bias.advance(state.t, rng)
        i = self.index
        return np.array([state.q[i], state.qd[i]]) + b + self.noise.sample(rng)


class GyroSensor:
    """Attitude rates [rad/s] with drifting biases (``name = "gyro"``): the IMU's rate channel.

    The rates of the frame's attitude entries (roll, pitch and yaw rates for
    the spatial frame, the AHRS's body rates turned into the attitude's
    rates), each with the IMU's rate noise ``rate_std`` and bias random walk
    ``rate_bias_walk`` at ``imu_rate`` (the module table). For a frame whose
    attitude is measured elsewhere (the spatial pose sensor) this is the
    IMU without its attitude channel.

    Parameters
    ----------
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    params : NavigationParams
        Noise levels, rates and biases of the navigation sensors.
    """

    name = "gyro"

    def __init__(self, frame: TaskFrame, params: NavigationParams) -> None:
        self.rate = float(params.imu_rate)
        self.index = frame.attitude
        n = frame.attitude.stop - frame.attitude.start
        self.noise = GaussianNoise([params.rate_std] * n)
        self.bias = _Walk(np.full(n, params.rate_bias_walk))

    def measure(self, state: PlantState, rng: np.random.Generator) -> np.ndarray:
        """Attitude rates plus bias plus noise.

        Parameters
        ----------
        state : PlantState
            The plant's true state.
        rng : np.random.Generator
            Random generator of the run (seeded).
        """
        b = self.bias.advance(state.t, rng)
        return state.qd[self.index] + b + self.noise.sample(rng)


class DepthSensor:
    """Vehicle depth z [m] (``name = "depth"``).

    Parameters
    ----------
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    params : NavigationParams
        Noise levels, rates and biases of the navigation sensors.
    """

    name = "depth"

    def __init__(self, frame: TaskFrame, params: NavigationParams) -> None:
        self.rate = float(params.depth_rate)
        self.index = frame.position.start + 1
        self.noise = GaussianNoise([params.depth_std])

    def measure(self, state: PlantState, rng: np.random.Generator) -> np.ndarray:
        """Depth plus noise, shape (1,).

        Parameters
        ----------
        state : PlantState
            The plant's true state.
        rng : np.random.Generator
            Random generator of the run (seeded).
        """
        return state.q[self.index : self.index + 1] + self.noise.sample(rng)


class BiasedForceSensor:
    """Contact force along s [N] with noise and a drifting bias (``name = "force"``).

    Parameters
    ----------
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    params : NavigationParams
        Noise levels, rates and biases of the navigation sensors.
    rng : np.random.Generator
        Random generator of the run (seeded).
    """

    name = "force"

    def __init__(self, frame: TaskFrame, params: NavigationParams,
                 rng: np.random.Generator) -> None:
        self.frame, self.rate = frame, float(params.force_rate)
        self.noise = GaussianNoise([params.force_std])
        self.bias = _Walk(np.array([params.force_bias_walk]),
                          np.array([params.force_bias * float(rng.standard_normal())]))

    def measure(self, state: PlantState, rng: np.random.Generator) -> np.ndarray:
        """Force along s plus bias plus noise, shape (1,).

        Parameters
        ----------
        state : PlantState
            The plant's true state.
        rng : np.random.Generator
            Random generator of the run (seeded).
        """
        b = self.bias.advance(state.t, rng)
        return self.frame.along_s(state.contact) + b + self.noise.sample(rng)


def navigation_sensors(params: NavigationParams, n_m: int, frame: TaskFrame,
                       rng: np.random.Generator) -> list[Sensor]:
    """USBL, DVL, IMU, depth, encoders and the biased force sensor (module table).

    ``rng`` draws the force sensor's initial bias (the run's seed).

    Parameters
    ----------
    params : NavigationParams
        Noise levels, rates and biases of the navigation sensors.
    n_m : int
        Number of arm joints.
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    rng : np.random.Generator
        Random generator of the run (seeded).
    """
    return [
        UsblSensor(frame, params),
        DvlSensor(frame, params),
        ImuSensor(frame, params),
        DepthSensor(frame, params),
        CoordinateSensor("encoders", frame.joints, GaussianNoise([params.encoder_std] * n_m),
                         params.encoder_rate),
        BiasedForceSensor(frame, params, rng),
    ]
