"""The sensor seam: a named measurement of the true state, at its own rate.

The loop calls :meth:`Sensor.measure` when the sensor is due (every
``round(1 / (rate dt))`` control ticks, from tick 0) and hands the sample to
the estimator under the sensor's ``name``; the samples of a sensor the
estimator has no model for are written to the log channel
``sensor_<name>`` (NaN between samples). Noise is drawn per sample from the
sensor's own generator (spawned from the run's seed, one per sensor in order,
so adding a sensor leaves the others' noise unchanged); a run is reproducible
from its seed. The estimator never reads a sensor's true noise: it has its own
noise model (:class:`hctctrl.sim.estimator.EstimatorParams`).

:class:`CoordinateSensor` (entries of ``q`` plus white noise) is the building
block of the ideal and the navigation sets (:mod:`hctctrl.sim.sensors.ideal`,
:mod:`hctctrl.sim.sensors.navigation`).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from hctctrl.sim.plants.base import PlantState


class Sensor(Protocol):
    """A measurement with its own rate and noise model."""

    name: str
    rate: float  # [Hz]

    def measure(self, state: PlantState, rng: np.random.Generator) -> np.ndarray:
        """One noisy sample of the true ``state`` (a new array).

        Parameters
        ----------
        state : PlantState
            The plant's true state.
        rng : np.random.Generator
            Random generator of the run (seeded).
        """
        ...


class GaussianNoise:
    """White Gaussian noise with per-component standard deviations.

    Parameters
    ----------
    std : array_like
        Standard deviation of each component (in the measurement's units).
    """

    def __init__(self, std: np.ndarray | list[float]) -> None:
        self.std = np.array(std, dtype=float)

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """One draw, shape of ``std``.

        Parameters
        ----------
        rng : np.random.Generator
            Random generator of the run (seeded).
        """
        return rng.standard_normal(self.std.shape) * self.std


def ticks_between_samples(rate: float, dt: float) -> int:
    """Control ticks between two samples of a sensor at ``rate`` [Hz] (at least 1).

    Parameters
    ----------
    rate : float
        Sampling rate [Hz].
    dt : float
        Control period [s].
    """
    return max(1, int(round(1.0 / (rate * dt))))


class CoordinateSensor:
    """Some entries of ``q`` plus noise (the vehicle pose, the joint encoders).

    ``"pose"`` measures the frame's pose, (x, z, theta) [m, m, rad] planar or
    (x, y, z, roll, pitch, yaw) [m, rad] spatial; ``"encoders"`` the joint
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
