"""The planar vehicle's sensors: pose, joint encoders, tip force sensor.

Rates and true noise levels come from :class:`SensorParams`; the indices of
``q`` and the force direction from :class:`hctctrl.sim.frames.TaskFrame`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hctctrl.sim.frames import TaskFrame
from hctctrl.sim.plants.base import PlantState
from hctctrl.sim.sensors.base import GaussianNoise, Sensor


@dataclass(frozen=True)
class SensorParams:
    """True noise standard deviations and rates of the sensors."""

    pose_position_std: float = 0.005  # [m] (e.g. from cable lengths / USBL + DVL fusion)
    pose_pitch_std: float = 0.002  # [rad]
    encoder_std: float = 1e-4  # [rad]
    force_std: float = 1.0  # [N]
    pose_rate: float = 50.0  # [Hz]
    fast_rate: float = 250.0  # [Hz] encoders and force sensor


class CoordinateSensor:
    """Some entries of ``q`` plus noise (the vehicle pose, the joint encoders).

    ``"pose"`` measures (x, z, theta) [m, m, rad], ``"encoders"`` the joint
    angles [rad].

    Parameters
    ----------
    name : str
        The sensor's name (the estimator's key).
    index : slice
        Which entries of ``q`` it measures.
    noise : GaussianNoise
        Its true noise.
    rate : float
        Sample rate [Hz].
    """

    def __init__(self, name: str, index: slice, noise: GaussianNoise, rate: float) -> None:
        self.name, self.index, self.noise, self.rate = name, index, noise, float(rate)

    def measure(self, state: PlantState, rng: np.random.Generator) -> np.ndarray:
        """The entries plus noise.

        Parameters
        ----------
        state : PlantState
            The plant's true state.
        rng : np.random.Generator
            Random generator of the run (seeded).
        """
        return state.q[self.index] + self.noise.sample(rng)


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


def planar_sensors(params: SensorParams, n_m: int, frame: TaskFrame) -> list[Sensor]:
    """Pose at ``pose_rate``; encoders and force at ``fast_rate`` (in that order).

    Parameters
    ----------
    params : SensorParams
        Noise levels and rates of the sensors.
    n_m : int
        Number of arm joints.
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    """
    pos, pitch = params.pose_position_std, params.pose_pitch_std
    n_pos = frame.position.stop - frame.position.start
    pose_std = [pos] * n_pos + [pitch] * (frame.n_pose - n_pos)
    return [
        CoordinateSensor("pose", frame.pose, GaussianNoise(pose_std), params.pose_rate),
        CoordinateSensor("encoders", frame.joints, GaussianNoise([params.encoder_std] * n_m),
                         params.fast_rate),
        ForceSensor(frame, GaussianNoise([params.force_std]), params.fast_rate),
    ]
