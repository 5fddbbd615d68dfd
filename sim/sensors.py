"""Noisy sensors, seeded: vehicle pose, joint encoders, end-effector force sensor.

Noise is white and Gaussian; all samples are drawn up front from one
``numpy.random.Generator`` so a run is reproducible from its seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SensorParams:
    """Noise standard deviations and rates."""

    pose_position_std: float = 0.005  # [m] (e.g. from cable lengths / USBL + DVL fusion)
    pose_pitch_std: float = 0.002  # [rad]
    encoder_std: float = 1e-4  # [rad]
    force_std: float = 1.0  # [N]
    pose_rate: float = 50.0  # [Hz]
    fast_rate: float = 250.0  # [Hz] encoders and force sensor


class Sensors:
    """Pre-drawn noise for ``n_ticks`` control ticks."""

    def __init__(self, params: SensorParams, n_ticks: int, n_m: int,
                 rng: np.random.Generator) -> None:
        self.p = params
        std_pose = np.array([params.pose_position_std, params.pose_position_std,
                             params.pose_pitch_std])
        self.pose_noise = rng.standard_normal((n_ticks, 3)) * std_pose
        self.enc_noise = rng.standard_normal((n_ticks, n_m)) * params.encoder_std
        self.force_noise = rng.standard_normal(n_ticks) * params.force_std

    def pose(self, k: int, q: np.ndarray) -> np.ndarray:
        """Measured (x, z, pitch) at tick ``k`` [m, m, rad]."""
        return q[:3] + self.pose_noise[k]

    def encoders(self, k: int, q: np.ndarray) -> np.ndarray:
        """Measured joint angles [rad]."""
        return q[3:] + self.enc_noise[k]

    def force(self, k: int, f_s: float) -> float:
        """Measured force along s [N]."""
        return f_s + float(self.force_noise[k])
