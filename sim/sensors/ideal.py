"""The ideal sensor set of any frame: pose, joint encoders, tip force, and a velocity pair.

One set for the planar frame (the paper's system: pose (x, z, theta)) and the
spatial one (pose (x, y, z, roll, pitch, yaw)); the frame is data
(:class:`hctctrl.sim.frames.TaskFrame`: the indices of ``q``, the dimension,
the force direction). Rates and true noise levels come from
:class:`SensorParams`: pose at 50 Hz, encoders and force at 250 Hz, white noise.

With ``navigation`` given, :func:`ideal_sensors` adds the navigation set's
velocity sensors in the frame's dimension (:mod:`hctctrl.sim.sensors.navigation`,
its rates and noise figures, nothing new), what the spatial runs use:

* ``"dvl"``: the position rates in the world at 8 Hz, 5 mm/s per axis (a DVL
  with its AHRS, as the planar navigation set has);
* ``"gyro"``: the attitude rates at 100 Hz, 1.2 mrad/s per axis plus a bias
  random walk of 2e-5 rad/s/s^0.5 (the planar IMU's rate channel).

Work-class ROVs carry both (a DVL and an AHRS with rate gyros); a pose-only
filter has to infer the velocity from the pose and the predicted
acceleration, and is misled when the predicted acceleration is wrong (a
plant whose inertia or drag is not the model's, docs/design "The spatial example
on MuJoCo").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hctctrl.sim.frames import TaskFrame
from hctctrl.sim.plants.base import PlantState
from hctctrl.sim.sensors.base import CoordinateSensor, GaussianNoise, Sensor
from hctctrl.sim.sensors.navigation import DvlSensor, GyroSensor, NavigationParams


@dataclass(frozen=True)
class SensorParams:
    """True noise standard deviations and rates of the sensors."""

    pose_position_std: float = 0.005  # [m] (e.g. from cable lengths / USBL + DVL fusion)
    pose_pitch_std: float = 0.002  # [rad]
    encoder_std: float = 1e-4  # [rad]
    force_std: float = 1.0  # [N]
    pose_rate: float = 50.0  # [Hz]
    fast_rate: float = 250.0  # [Hz] encoders and force sensor


class ForceSensor:
    """Contact force along ``s`` [N], shape (1,) (``name = "force"``).

    Parameters
    ----------
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    noise : GaussianNoise
        Its noise model.
    rate : float
        Sampling rate [Hz].
    """

    name = "force"

    def __init__(self, frame: TaskFrame, noise: GaussianNoise, rate: float) -> None:
        self.frame, self.noise, self.rate = frame, noise, float(rate)

    def measure(self, state: PlantState, rng: np.random.Generator) -> np.ndarray:
        """Force along ``s`` plus noise.

        Parameters
        ----------
        state : PlantState
            The plant's true state.
        rng : np.random.Generator
            Random generator of the run (seeded).
        """
        return self.frame.along_s(state.contact) + self.noise.sample(rng)


def ideal_sensors(params: SensorParams, n_m: int, frame: TaskFrame,
                  navigation: NavigationParams | None = None) -> list[Sensor]:
    """Pose at ``pose_rate``, encoders and force at ``fast_rate``, then the velocity pair.

    With ``navigation``, the DVL and the gyro of the frame's dimension come
    after the others, so the run's seed gives the pose, encoders and force
    sensor the same noise with or without them (one generator per sensor, in
    order: :mod:`hctctrl.sim.sensors.base`). ``planar_sensors`` is its former
    name; ``spatial_sensors(params, navigation, n_m, frame)`` is now
    ``ideal_sensors(params, n_m, frame, navigation)``.

    Parameters
    ----------
    params : SensorParams
        Noise levels and rates of the sensors.
    n_m : int
        Number of arm joints.
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    navigation : NavigationParams, optional
        Rates and noise of the velocity sensors (a DVL and a gyro) to add;
        None: none added.
    """
    pos, pitch = params.pose_position_std, params.pose_pitch_std
    n_pos = frame.position.stop - frame.position.start
    pose_std = [pos] * n_pos + [pitch] * (frame.n_pose - n_pos)
    sensors: list[Sensor] = [
        CoordinateSensor("pose", frame.pose, GaussianNoise(pose_std), params.pose_rate),
        CoordinateSensor("encoders", frame.joints, GaussianNoise([params.encoder_std] * n_m),
                         params.fast_rate),
        ForceSensor(frame, GaussianNoise([params.force_std]), params.fast_rate),
    ]
    if navigation is not None:
        sensors += [DvlSensor(frame, navigation), GyroSensor(frame, navigation)]
    return sensors


#: The former name of :func:`ideal_sensors` (the set serves any frame).
planar_sensors = ideal_sensors
