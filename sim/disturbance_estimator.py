"""Kalman filter with a lumped disturbance and the force-sensor bias as states.

State ``x = (q, qd, F, a_d, b)``: configuration, velocity, contact force
along s [N], a lumped disturbance acceleration ``a_d`` (n_q,) [m/s^2,
rad/s^2] (the part of the true acceleration that the nominal model does not
predict: current it does not know, wrong volumes, masses, added mass, drag,
thruster gains, cable anchors, actuator dynamics) and the wrist force
sensor's bias ``b`` [N]. Process model at the control period ``dt``, with the
controller's predicted acceleration ``u`` (the nominal model's response to
the *achieved* f_q) as known input::

    qdd = u + a_d + g (F - F_d)          g = -M^-1 J_e^T s (the contact's share)
    q  <- q + dt qd + dt^2/2 qdd         qd <- qd + dt qdd
    F  <- F (random walk)   a_d <- a_d (random walk, sigma_dist)   b <- b (sigma_bias)

``g`` is refreshed with the model terms (:meth:`set_contact_gain`), so a
force error is not mistaken for a disturbance. The controller feeds
``-M a_d`` forward (:mod:`hctctrl.sim.controller`). Measurements are linear in ``x``
(``z = H x + v``) with the filter's own noise model
(:class:`DisturbanceEstimatorParams`, never the sensors' truth): ``usbl``
(x, z), ``dvl`` (xd, zd), ``imu`` (theta, theta_d), ``depth`` (z),
``encoders`` (joints), ``force`` (``F + b``) and ``no_contact`` (``F = 0``,
a pseudo-measurement for whoever knows the tip is free, see below).

Observability of the bias. The force sensor reads ``F + b``; the dynamics
see ``a_d + g F``. In contact, the direction ``(dF, da_d, db) = (-d, g d,
d)`` changes neither, for any constant ``d``: with a free lumped disturbance
the contact force's share of the motion cannot be told from the
disturbance, so ``b`` and ``F`` are not separately observable (the
observability matrix of ``(F, H)`` has rank ``nx - 1``, a test checks it).
In contact the bias is therefore a *consider* state (Schmidt-Kalman,
:meth:`DisturbanceEstimator.update`): its uncertainty is carried but its
estimate is not updated. A plain update would move it along that direction
as soon as the modelled contact gain ``g`` is wrong and varies (the posture
and the vehicle move): model error would pass for a bias (on campaign seed 18
it drifted to -2.7 N against a true -0.25 N, and the contact force was held
2.4 N low). The force innovations go to ``F``.

The bias becomes observable when ``F`` is known from elsewhere: out of
contact (before the tip touches the pad, or after it leaves it) the
``no_contact`` pseudo-measurement ``F = 0`` makes the rank full and ``b``
converges to the sensor's offset within a second; the estimate is then held
when contact resumes (its variance grows at ``sigma_bias``), and the
contact force estimate is the reading minus that bias. A contact model
the filter trusted (the pad's stiffness and position) would also do,
and so would a disturbance restricted to fewer directions than n_q; this
filter has neither. The default circle task starts in contact and never
leaves it, so there the bias keeps its prior (mean 0, ``bias_std``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hctctrl.sim.estimator import DIST_PRIOR_VAR, StateEstimator
from hctctrl.sim.frames import PLANAR, TaskFrame


@dataclass(frozen=True)
class DisturbanceEstimatorParams:
    """Process noise and the measurement noise the filter assumes [SI].

    The assumed measurement noise is a round engineer's figure per sensor
    class (not the simulated sensors' exact values): USBL 3 cm, DVL 5 mm/s,
    IMU 4 mrad and 2 mrad/s (bias drift included), depth 5 mm, encoders
    1.2e-4 rad, force 1 N. The force sensor's bias: prior 0.5 N (what a
    tare at the surface leaves), drift 0.02 N/s^0.5 (the sensors' table in
    :mod:`hctctrl.sim.sensors.navigation`); ``no_contact_std`` is the noise of the
    ``F = 0`` pseudo-measurement out of contact [N].
    """

    sigma_acc: float = 0.5
    sigma_force: float = 200.0
    sigma_dist: float = 0.05
    usbl_std: float = 0.03
    dvl_std: float = 0.005
    pitch_std: float = 0.004
    rate_std: float = 0.002
    depth_std: float = 0.005
    encoder_std: float = 1.2e-4
    force_std: float = 1.0
    bias_std: float = 0.5
    sigma_bias: float = 0.02
    no_contact_std: float = 0.05


class DisturbanceEstimator(StateEstimator):
    """``filterpy`` Kalman filter on ``(q, qd, F, a_d, b)`` (dim_x = 3 n_q + 2).

    A :class:`hctctrl.sim.estimator.StateEstimator` with its disturbance state (the
    filter's layout, register, knows, initialise, set_contact_gain, predict,
    q, qd, force, disturbance are its) and the bias state, its own sensors
    and the consider :meth:`update`.

    Parameters
    ----------
    n_q, dt, q0, f0, frame
        As :class:`hctctrl.sim.estimator.StateEstimator`; ``f0`` is also the task
        force F_d of the contact term.
    params : DisturbanceEstimatorParams
        Process noise, priors and the noise the filter assumes.
    """

    initial_names: tuple[str, ...] = ("usbl", "imu")

    def __init__(self, n_q: int, dt: float, q0: np.ndarray, f0: float,  # noqa: D107
                 params: DisturbanceEstimatorParams, frame: TaskFrame = PLANAR) -> None:
        # the parent's layout extended with a_d and b, its own sensors: its __init__ is not called
        n = n_q
        p = params
        self._build_filter(n, dt, q0, f0, p.sigma_acc, p.sigma_force, (1e-3, 1e-4, 25.0),
                           disturbance=(p.sigma_dist, DIST_PRIOR_VAR),
                           bias=(p.sigma_bias, p.bias_std**2))
        idx = np.arange(n)
        pos = idx[frame.position]
        pitch = frame.pose.start + 2
        self.register("usbl", pos, [p.usbl_std] * 2)
        self.register("dvl", pos + n, [p.dvl_std] * 2)
        self.register("imu", [pitch, pitch + n], [p.pitch_std, p.rate_std])
        self.register("depth", [pos[1]], [p.depth_std])
        joints = idx[frame.joints]
        self.register("encoders", joints, [p.encoder_std] * len(joints))
        self.register("force", [(self.i_f, self.i_b)], [p.force_std])  # z = F + b
        self.register("no_contact", [self.i_f], [p.no_contact_std])  # z = 0 when free
        self.use_compiled_steps()

    def update(self, names: tuple[str, ...], z: np.ndarray) -> None:
        """Measurement update; in contact the bias is a *consider* state (Schmidt-Kalman).

        With ``no_contact`` among ``names`` the bias is observable and the
        update is the filter's own. Without it the bias is not observable
        (module notes), and a plain update would still move it along the
        unobservable direction whenever the modelled contact gain ``g`` is
        wrong and changes (model errors would then pass for a bias): its gain
        row is zeroed, ``x += K y`` with ``K_b = 0``, and the covariance is
        propagated in Joseph form, ``P = (I - K H) P (I - K H)' + K R K'``,
        exact for any gain, so the bias's uncertainty is still accounted for.

        Parameters
        ----------
        names : tuple[str, ...]
            Names of the items, in order.
        z : np.ndarray
            Stacked measurements, in the order of ``names``.
        """
        h, r = self._matrices(names)
        self._measurement_update(z, h, r, -1 if "no_contact" in names else self.i_b)

    def observe_no_contact(self) -> None:
        """Fuse ``F = 0`` (the caller knows the tip is free): the bias becomes observable."""
        self.update(("no_contact",), np.zeros(1))

    @property
    def force_bias(self) -> float:
        """Estimated force-sensor bias [N]."""
        return float(self.kf.x[self.i_b])
