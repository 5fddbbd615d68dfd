"""The spatial sensor set: pose, encoders, force, and a velocity sensor pair (DVL, gyro).

The spatial loop's sensors are the ideal set of :mod:`hctctrl.sim.sensors.planar`
in the spatial frame (pose (x, y, z, roll, pitch, yaw) at 50 Hz, encoders
and force at 250 Hz, white noise of :class:`hctctrl.sim.sensors.planar.SensorParams`)
and, with ``velocity=True``, the navigation set's velocity sensors in 3-D
(:mod:`hctctrl.sim.sensors.navigation`, its rates and noise figures, nothing new):

* ``"dvl"``: (xd, yd, zd) in the world at 8 Hz, 5 mm/s per axis (a DVL with
  its AHRS, as the planar honest set has);
* ``"gyro"``: the roll, pitch and yaw rates at 100 Hz, 1.2 mrad/s per axis
  plus a bias random walk of 2e-5 rad/s/s^0.5 (the planar IMU's rate channel).

Work-class ROVs carry both (a DVL and an AHRS with rate gyros); a pose-only
filter has to infer the velocity from the pose and the predicted
acceleration, and is misled when the predicted acceleration is wrong (a
plant whose inertia or drag is not the model's, docs/design "The spatial example
on MuJoCo").
"""

from __future__ import annotations

from hctctrl.sim.frames import TaskFrame
from hctctrl.sim.sensors.base import Sensor
from hctctrl.sim.sensors.navigation import DvlSensor, GyroSensor, NavigationParams
from hctctrl.sim.sensors.planar import SensorParams, planar_sensors


def spatial_sensors(params: SensorParams, navigation: NavigationParams, n_m: int,
                    frame: TaskFrame, velocity: bool = True) -> list[Sensor]:
    """Pose, encoders, force (in that order), then the DVL and the gyro when ``velocity``.

    The velocity sensors come after the others, so the run's seed gives the
    pose, encoders and force sensor the same noise with or without them
    (one generator per sensor, in order: :mod:`hctctrl.sim.sensors.base`).

    Parameters
    ----------
    params : SensorParams
        Noise levels and rates of the sensors.
    navigation : NavigationParams
        Navigation sensor parameters.
    n_m : int
        Number of arm joints.
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    velocity : bool, optional
        Add the velocity sensors (a DVL and a gyro).
    """
    sensors = planar_sensors(params, n_m, frame)
    if velocity:
        sensors += [DvlSensor(frame, navigation), GyroSensor(frame, navigation)]
    return sensors
