"""The component sets of a run for a task frame (:class:`hctctrl.sim.loop.Components`).

A planar run takes the defaults of :class:`hctctrl.sim.loop.Components`. A
spatial run (``hctctrl simulate`` on a spatial system) takes
:func:`spatial_components`: the same task and posture search in the spatial
frame (:data:`hctctrl.sim.frames.SPATIAL`: a horizontal circle, the tip
pressing up on the surface above it), with the velocity sensors and the filter
with a lumped disturbance state. :func:`components_for` picks by the system.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from hctctrl.model.system import HCTSystem
from hctctrl.sim.config import SimConfig
from hctctrl.sim.frames import SPATIAL, TaskFrame
from hctctrl.sim.sensors.base import Sensor
from hctctrl.sim.sensors.ideal import ideal_sensors

if TYPE_CHECKING:
    from hctctrl.sim.loop import Components


def spatial_components(disturbance: bool = True, velocity: bool = True) -> Components:
    """:class:`hctctrl.sim.loop.Components` of a spatial run: frame, sensors, filter.

    The defaults (what ``hctctrl simulate`` runs on a spatial system) are the
    pose sensor with the DVL and the gyro, fused by the filter with the lumped
    disturbance state, whose estimate the controller feeds forward through its
    observer inertia (``ControllerParams.disturbance_inertia``, the model's M
    by default). Measured on both plants (docs/design, "The spatial example on
    MuJoCo", 50 s): MuJoCo, whose fluid loads are 2.5-4 times the model's
    and whose bodies have no added mass, 1.4 cm of path RMS with them against
    8.8 cm with the pose sensor and the plain filter; the lightweight plant as
    good as before. The task (:class:`hctctrl.sim.task.CircleTask`) and the
    posture search (:func:`hctctrl.sim.task.capable_posture`) are the planar
    run's, in the spatial frame.

    Parameters
    ----------
    disturbance : bool
        Run the filter with the lumped disturbance state
        (:func:`hctctrl.sim.loop.disturbance_estimator`; the controller feeds the
        estimated unmodelled load forward) instead of the plain one. Without
        a velocity sensor and with the model's M as observer inertia it makes
        MuJoCo run away (the model's inertia is up to 4.2 times MuJoCo's):
        there the rigid bodies' M_RB is the observer inertia that holds.
    velocity : bool
        Add the velocity sensors, a DVL and a gyro
        (:func:`hctctrl.sim.sensors.ideal.ideal_sensors`), to the pose, encoders
        and force sensor; the filter fuses them.
    """
    from hctctrl.sim.loop import (
        Components,
        default_estimator,
        default_sensors,
        disturbance_estimator,
    )

    return Components(frame=SPATIAL,
                      estimator=disturbance_estimator if disturbance else default_estimator,
                      sensors=velocity_sensors if velocity else default_sensors)


def components_for(system: HCTSystem) -> Components:
    """The components ``hctctrl simulate`` runs on ``system``: planar defaults or spatial.

    Parameters
    ----------
    system : HCTSystem
        The system; its ``planar`` flag decides.
    """
    from hctctrl.sim.loop import Components

    return Components() if system.planar else spatial_components()


def velocity_sensors(system: HCTSystem, config: SimConfig, frame: TaskFrame
                     ) -> list[Sensor]:
    """The sensor factory of ``spatial_components(velocity=True)``: with the DVL and gyro.

    Parameters
    ----------
    system : HCTSystem
        The system.
    config : SimConfig
        The run's configuration.
    frame : TaskFrame
        The frame of the task.
    """
    return ideal_sensors(config.sensors, system.n_m, frame, config.navigation)
