"""State estimation with a ``filterpy`` Kalman filter.

State ``x = (q, qd, F)``: configuration [m, rad], velocity, and the contact
force along s [N]. Process model at the control period ``dt``, with the
controller's predicted acceleration ``u`` as known input::

    q  <- q + dt qd + dt^2/2 u      qd <- qd + dt u      F <- F (random walk)

with white acceleration noise ``sigma_acc`` and force random-walk noise
``sigma_force``. Two measurement models: the vehicle pose (x, z, pitch) at the
pose rate, and the joint encoders plus force sensor at the fast rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from filterpy.kalman import KalmanFilter

from sim.sensors import SensorParams


@dataclass(frozen=True)
class EstimatorParams:
    """Process noise: acceleration [m/s^2, rad/s^2] and force rate [N/s^0.5]."""

    sigma_acc: float = 0.5
    sigma_force: float = 200.0


class StateEstimator:
    """Wraps :class:`filterpy.kalman.KalmanFilter` (dim_x = 2 n_q + 1)."""

    def __init__(self, n_q: int, dt: float, q0: np.ndarray, f0: float,
                 params: EstimatorParams, sensors: SensorParams) -> None:
        n = n_q
        self.n = n
        kf = KalmanFilter(dim_x=2 * n + 1, dim_z=3)
        f = np.eye(2 * n + 1)
        f[:n, n : 2 * n] = dt * np.eye(n)
        kf.F = f
        b = np.zeros((2 * n + 1, n))
        b[:n] = 0.5 * dt * dt * np.eye(n)
        b[n : 2 * n] = dt * np.eye(n)
        kf.B = b
        g = np.vstack([0.5 * dt * dt * np.eye(n), dt * np.eye(n)])
        qn = np.zeros((2 * n + 1, 2 * n + 1))
        qn[: 2 * n, : 2 * n] = g @ g.T * params.sigma_acc**2  # Q = G G' sigma^2
        qn[-1, -1] = params.sigma_force**2 * dt
        kf.Q = qn
        kf.x = np.concatenate([q0, np.zeros(n), [f0]])
        p0 = np.diag(np.r_[np.full(n, 1e-4), np.full(n, 1e-4), 25.0])
        kf.P = p0
        self.h_pose = np.zeros((3, 2 * n + 1))
        self.h_pose[:, :3] = np.eye(3)
        self.r_pose = np.diag([sensors.pose_position_std**2, sensors.pose_position_std**2,
                               sensors.pose_pitch_std**2])
        m = n - 3
        self.h_fast = np.zeros((m + 1, 2 * n + 1))
        self.h_fast[:m, 3:n] = np.eye(m)
        self.h_fast[m, -1] = 1.0
        self.r_fast = np.diag(np.r_[np.full(m, sensors.encoder_std**2), sensors.force_std**2])
        self.kf = kf

    def predict(self, acc: np.ndarray) -> None:
        """Time update with the predicted acceleration ``acc`` (n_q,)."""
        self.kf.predict(u=acc)  # x = F x + B u;  P = F P F' + Q

    def update_pose(self, z: np.ndarray) -> None:
        """Measurement update with (x, z, pitch)."""
        self.kf.update(z, R=self.r_pose, H=self.h_pose)

    def update_fast(self, joints: np.ndarray, force: float) -> None:
        """Measurement update with the joint encoders and the force sensor."""
        self.kf.update(np.r_[joints, force], R=self.r_fast, H=self.h_fast)

    @property
    def q(self) -> np.ndarray:
        """Estimated configuration."""
        return self.kf.x[: self.n]

    @property
    def qd(self) -> np.ndarray:
        """Estimated velocity."""
        return self.kf.x[self.n : 2 * self.n]

    @property
    def force(self) -> float:
        """Estimated contact force along s [N]."""
        return float(self.kf.x[-1])
