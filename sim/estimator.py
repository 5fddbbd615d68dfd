"""State estimation with a ``filterpy`` Kalman filter.

State ``x = (q, qd, F)``: configuration [m, rad], velocity, and the contact
force along s [N]. Process model at the control period ``dt``, with the
controller's predicted acceleration ``u`` as known input::

    q  <- q + dt qd + dt^2/2 u      qd <- qd + dt u      F <- F (random walk)

with white acceleration noise ``sigma_acc`` and force random-walk noise
``sigma_force``. Each sensor name has a linear measurement model ``z = H x +
v``, ``v ~ N(0, R)``, with ``R`` from the estimator's own noise model
(:class:`EstimatorParams`, not the sensors' truth); the samples that arrive in
one tick are fused in one update. Built in: ``"pose"`` (x, z, theta),
``"encoders"`` (joint angles), ``"force"`` (force along s), and the velocity
sensors ``"dvl"`` (the rates of the position entries) and ``"gyro"`` (the
rates of the attitude entries) of the spatial set
(:func:`hctctrl.sim.sensors.ideal.ideal_sensors`), fused when such a sensor is in the run;
:meth:`StateEstimator.register` adds others.

With ``disturbance=True`` the state is ``x = (q, qd, F, a_d)``: a lumped
disturbance acceleration ``a_d`` (n_q,) [m/s^2, rad/s^2], a random walk at
``sigma_dist``, the part of the true acceleration the nominal model does not
predict (a plant whose hydrodynamics are not the model's, an unmodelled
load), and the contact's share of the motion is modelled as in
:mod:`hctctrl.sim.disturbance_estimator` (the same layout, :meth:`set_contact_gain`
and :meth:`predict` are this class's)::

    qdd = u + a_d + g (F - F_d)          g = -M^-1 J_e^T s

so that a force error is not taken for a disturbance. The controller feeds
``-M_o a_d`` forward, ``M_o`` its observer inertia (:mod:`hctctrl.sim.controller`).
A spatial loop runs this filter by default (:func:`hctctrl.sim.components.spatial_components`,
with the DVL and the gyro); the planar honest loop runs
:class:`hctctrl.sim.disturbance_estimator.DisturbanceEstimator` (with the force
sensor's bias as well). The estimate's rise time to a step of true
acceleration applied after 10 s (the filter settled), noise-free samples of
the pose, encoders and force sensor: 2.9 s (63 %), 8.2 s (95 %) here with
``sigma_dist = 0.006`` (:class:`EstimatorParams`); with the DVL and the gyro
as well 2.75 s and 8.0 s; against 0.5 s and 1.0 s for the planar honest
filter (0.05, with a DVL).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hctctrl.sim.frames import PLANAR, TaskFrame

#: Initial variance of each entry of the disturbance estimate [(m/s^2)^2, (rad/s^2)^2]
#: (both filters with a disturbance state).
DIST_PRIOR_VAR = 0.05


@dataclass(frozen=True)
class EstimatorParams:
    """Process noise and the measurement noise the filter assumes.

    Process: acceleration [m/s^2, rad/s^2] and force rate [N/s^0.5]. Assumed
    measurement standard deviations: pose position [m] and pitch [rad],
    encoders [rad], force [N] (by default equal to the true ones of
    :class:`hctctrl.sim.sensors.ideal.SensorParams`, a well-tuned filter).

    ``sigma_dist`` [m/s^2/s^0.5] is the rate noise of the disturbance state,
    used when the filter has one. It follows the rule of the planar honest
    filter (:class:`hctctrl.sim.disturbance_estimator.DisturbanceEstimatorParams`,
    0.05): the estimate is slower than the actuators, and the noise it feeds
    forward, seen at the tip through the feedback's low-frequency gain
    ``1 / kp``, is the same fraction of the position sensor's noise. On the
    sensors' noise alone (the filter run on noise-only samples, 30 s) the
    planar filter's ``a_d`` fluctuates by 0.0095 m/s^2 in x and z, i.e.
    ``0.0095 / 4 = 2.4 mm``, 7.9 % of its 3 cm USBL; here the pose sensor's
    5 mm asks for ``0.079 * 5 mm * 4 = 0.0016 m/s^2``, which 0.006 gives
    (0.05 would give 0.014 m/s^2, 70 %). With the spatial set's DVL and gyro
    as well the fluctuation at 0.006 is 0.0011-0.0013 m/s^2 (the rule would
    allow about 0.008; 0.006 is kept, one value for both sets). Rise time of
    the estimate to a step: the module notes.

    ``dvl_std`` [m/s] and ``rate_std`` [rad/s] are the velocity sensors'
    (the spatial set's DVL and gyro): the planar honest filter's figures
    (:class:`hctctrl.sim.disturbance_estimator.DisturbanceEstimatorParams`, the gyro's
    bias drift included).
    """

    sigma_acc: float = 0.5
    sigma_force: float = 200.0
    sigma_dist: float = 0.006
    pose_position_std: float = 0.005
    pose_pitch_std: float = 0.002
    encoder_std: float = 1e-4
    force_std: float = 1.0
    dvl_std: float = 0.005
    rate_std: float = 0.002


class StateEstimator:
    """Wraps :class:`filterpy.kalman.KalmanFilter` (dim_x = 2 n_q + 1, or 3 n_q + 1).

    Parameters
    ----------
    n_q : int
        Number of generalized coordinates.
    dt : float
        Prediction step [s].
    q0 : numpy.ndarray
        Initial configuration estimate (n_q,) [m, rad].
    f0 : float
        Initial force estimate along s [N].
    params : EstimatorParams
        Process and assumed measurement noise.
    frame : TaskFrame
        Which entries of ``q`` the pose and the encoders measure.
    disturbance : bool
        Add the lumped disturbance state ``a_d`` (module notes); ``f0`` is
        then also the task force F_d of the contact term.
    """

    #: Sensors whose first sample sets the initial estimate of what they measure.
    initial_names: tuple[str, ...] = ("pose",)

    def __init__(self, n_q: int, dt: float, q0: np.ndarray, f0: float,
                 params: EstimatorParams, frame: TaskFrame = PLANAR,
                 disturbance: bool = False) -> None:
        n = n_q
        self._build_filter(n, dt, q0, f0, params.sigma_acc, params.sigma_force,
                           (1e-4, 1e-4, 25.0),
                           disturbance=(params.sigma_dist, DIST_PRIOR_VAR) if disturbance
                           else None)
        idx = np.arange(n)
        pos, pitch = params.pose_position_std, params.pose_pitch_std
        n_pos = len(idx[frame.position])
        self.register("pose", idx[frame.pose],
                      [pos] * n_pos + [pitch] * (len(idx[frame.pose]) - n_pos))
        joints = idx[frame.joints]
        self.register("encoders", joints, [params.encoder_std] * len(joints))
        self.register("force", [self.i_f], [params.force_std])
        vel = idx[frame.position] + n  # the velocity sensors read qd
        self.register("dvl", vel, [params.dvl_std] * len(vel))
        rates = idx[frame.attitude] + n
        self.register("gyro", rates, [params.rate_std] * len(rates))
        self.use_compiled_steps()

    def use_compiled_steps(self) -> None:
        """Run predict and update through :mod:`hctctrl.sim._kalman` when its kernels cover ``kf``.

        Sets :attr:`compiled` (False: filterpy's own methods; set it to False to
        run them anyway, e.g. to compare); compiles the kernels now, not in the loop.
        """
        from hctctrl.sim import _kalman  # lazy: numba only when a loop runs

        self._kalman = _kalman
        self.compiled = _kalman.fits(self.kf)
        if self.compiled:
            _kalman.warm_up(self.kf)

    def _time_update(self, u: np.ndarray) -> None:
        """``x = F x + B u;  P = F P F' + Q`` (compiled, or filterpy's ``predict``)."""
        if self.compiled:
            self._kalman.predict(self.kf, u)
        else:
            self.kf.predict(u=u)

    def _build_filter(self, n: int, dt: float, q0: np.ndarray, f0: float, sigma_acc: float,
                      sigma_force: float, p0: tuple[float, float, float],
                      disturbance: tuple[float, float] | None = None,
                      bias: tuple[float, float] | None = None) -> None:
        """The filter on ``x = (q, qd, F[, a_d][, b])`` (one layout for both estimators).

        ``p0`` are the initial variances of q, qd and F; ``disturbance`` and
        ``bias`` add the lumped disturbance a_d (n,) and the force-sensor bias
        b as random-walk states, each given as (rate noise [unit/s^0.5],
        initial variance). The disturbance acts like the input ``u``.
        """
        self.n, self.dt = n, dt
        self.i_f = 2 * n
        self.has_disturbance = disturbance is not None
        self.f_d = float(f0)  # the task force of the contact term (with a disturbance state)
        self._g: np.ndarray | None = None  # contact gain, set by set_contact_gain
        nd = n if disturbance is not None else 0
        self.i_d = slice(2 * n + 1, 2 * n + 1 + nd)
        self.i_b = 2 * n + 1 + nd if bias is not None else -1
        nx = 2 * n + 1 + nd + (bias is not None)
        self.nx = nx
        from filterpy.kalman import KalmanFilter  # scipy.stats with it: seconds, so not at import

        kf = KalmanFilter(dim_x=nx, dim_z=1)
        f = np.eye(nx)
        f[:n, n : 2 * n] = dt * np.eye(n)
        f[:n, self.i_d] = 0.5 * dt * dt * np.eye(n, nd)
        f[n : 2 * n, self.i_d] = dt * np.eye(n, nd)
        kf.F = f
        b = np.zeros((nx, n))
        b[:n] = 0.5 * dt * dt * np.eye(n)
        b[n : 2 * n] = dt * np.eye(n)
        kf.B = b
        g = np.vstack([0.5 * dt * dt * np.eye(n), dt * np.eye(n)])
        qn = np.zeros((nx, nx))
        qn[: 2 * n, : 2 * n] = g @ g.T * sigma_acc**2  # Q = G G' sigma^2
        qn[self.i_f, self.i_f] = sigma_force**2 * dt
        x0: list[np.ndarray] = [np.asarray(q0, dtype=float), np.zeros(n), np.array([f0])]
        p_diag = [np.full(n, p0[0]), np.full(n, p0[1]), np.array([p0[2]])]
        if disturbance is not None:
            qn[self.i_d, self.i_d] = np.eye(n) * disturbance[0] ** 2 * dt
            x0.append(np.zeros(n))
            p_diag.append(np.full(n, disturbance[1]))
        if bias is not None:
            qn[self.i_b, self.i_b] = bias[0] ** 2 * dt
            x0.append(np.zeros(1))
            p_diag.append(np.array([bias[1]]))
        kf.Q = qn
        kf.x = np.concatenate(x0)
        kf.P = np.diag(np.concatenate(p_diag))
        self.kf = kf
        self.models: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self._stacked: dict[tuple[str, ...], tuple[np.ndarray, np.ndarray]] = {}

    def register(self, name: str, rows: Sequence[int | Sequence[int]] | np.ndarray,
                 std: Sequence[float]) -> None:
        """Measurement ``name`` reads the state entries ``rows`` with noise ``std``.

        Parameters
        ----------
        name : str
            The sensor's name.
        rows : sequence of int or of tuples of int
            Per measured value, the index into ``x`` it reads directly, or the
            indices whose sum it reads (a biased sensor: ``(i_F, i_b)``).
        std : sequence of float
            Assumed noise standard deviation of each (same units).
        """
        h = np.zeros((len(rows), self.nx))
        for i, r in enumerate(rows):
            h[i, np.atleast_1d(np.asarray(r, dtype=int))] = 1.0
        self.models[name] = (h, np.asarray(std, dtype=float) ** 2)
        self._stacked.clear()

    def knows(self, name: str) -> bool:
        """Whether measurement ``name`` has a model (the loop fuses only those).

        Parameters
        ----------
        name : str
            Name of a sensor.
        """
        return name in self.models

    def initialise(self, samples: dict[str, np.ndarray]) -> None:
        """Set the estimated entries measured by ``samples`` (name -> z) to the samples.

        Parameters
        ----------
        samples : dict[str, np.ndarray]
            First measurement of each sensor, by name.
        """
        for name, z in samples.items():
            h, _ = self.models[name]
            self.kf.x[np.argmax(h, axis=1)] = z

    def set_contact_gain(self, gain: np.ndarray) -> None:
        """``g = -M^-1 J_e^T s`` (n_q,): the acceleration per newton of contact force error.

        For a filter with the disturbance state (the loop calls it when
        :attr:`has_disturbance`): the contact force's share of the motion is
        then modelled, so a force error is not learnt as a disturbance.

        Parameters
        ----------
        gain : np.ndarray
            Contact stiffness row of the measurement model.
        """
        n, dt, f = self.n, self.dt, self.kf.F
        f[:n, self.i_f] = 0.5 * dt * dt * gain
        f[n : 2 * n, self.i_f] = dt * gain
        self._g = np.array(gain, dtype=float)

    def predict(self, acc: np.ndarray) -> None:
        """Time update with the predicted acceleration ``acc`` (n_q,).

        Parameters
        ----------
        acc : np.ndarray
            Generalized acceleration the model predicts (n_q,) [m/s^2, rad/s^2].
        """
        g = self._g
        if self.compiled:  # u = acc - g F_d inside the compiled step (the same rounding)
            if g is None:
                self._kalman.predict(self.kf, acc)
            else:
                self._kalman.predict(self.kf, acc, g, self.f_d)
            return
        u = acc if g is None else acc - g * self.f_d  # qdd = u + a_d + g (F - F_d)
        self._time_update(u)  # x = F x + B u;  P = F P F' + Q

    def update(self, names: tuple[str, ...], z: np.ndarray) -> None:
        """Measurement update with the samples of ``names``, concatenated in ``z``.

        Parameters
        ----------
        names : tuple[str, ...]
            Names of the items, in order.
        z : np.ndarray
            Stacked measurements, in the order of ``names``.
        """
        h, r = self._matrices(names)
        self._measurement_update(z, h, r)

    def _measurement_update(self, z: np.ndarray, h: np.ndarray, r: np.ndarray,
                            consider: int = -1) -> None:
        """Joseph-form update (compiled, or filterpy's); ``consider``: a state not updated.

        ``consider >= 0`` zeroes that row of the gain (a Schmidt consider
        state: its uncertainty is propagated, its estimate kept); the Joseph
        form keeps ``P`` exact for such a gain.
        """
        if self.compiled:  # the Joseph-form update of filterpy, compiled
            self._kalman.update(self.kf, z, r, h, consider)
        elif consider < 0:
            self.kf.update(z, R=r, H=h)
        else:
            kf = self.kf
            ph = kf.P @ h.T
            k = ph @ np.linalg.inv(h @ ph + r)  # K = P H' (H P H' + R)^-1
            k[consider] = 0.0
            kf.x = kf.x + k @ (z - h @ kf.x)  # x = x + K y
            ikh = np.eye(self.nx) - k @ h
            kf.P = ikh @ kf.P @ ikh.T + k @ r @ k.T  # P = (I-KH) P (I-KH)' + K R K'

    def _matrices(self, names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        """Stacked ``(H, R)`` of the measurements ``names`` (cached per tuple of names)."""
        hr = self._stacked.get(names)
        if hr is None:
            hs, rs = zip(*(self.models[n] for n in names))
            hr = (np.vstack(hs), np.diag(np.concatenate(rs)))
            self._stacked[names] = hr
        return hr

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
        return float(self.kf.x[self.i_f])

    @property
    def disturbance(self) -> np.ndarray:
        """Estimated lumped disturbance acceleration a_d (n_q,) [m/s^2, rad/s^2].

        Empty (0,) for a filter without the disturbance state.
        """
        return self.kf.x[self.i_d]
