"""The spatial filter's lumped disturbance state against an unmodelled constant load.

The plant is the lightweight one with a constant generalized force ``w`` added
(:class:`PushedPlant`: the controller, the allocator and the filter keep the
nominal model and are not told). With the disturbance state
(``spatial_components(disturbance=True)``) the filter learns ``w`` (as
``M a_d``) and the controller feeds it forward, so the tip holds its
reference; with the plain filter of the same loop the PD leaves a steady
offset of about ``a / kp`` (``a`` the tip's share of ``M^-1 w``). The same
holds with the velocity sensors (the spatial default) and with the
feed-forward through the rigid bodies' inertia M_RB
(``ControllerParams.disturbance_inertia="rigid"``), which, unlike the
model's M, also holds a plant that lacks the added mass.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hctctrl import models
from hctctrl.model.rigid import without_added_mass
from hctctrl.model.system import HCTSystem
from hctctrl.sim.components import spatial_components
from hctctrl.sim.config import SimConfig
from hctctrl.sim.controller import ControllerParams
from hctctrl.sim.environment import MovingContact
from hctctrl.sim.estimator import EstimatorParams, StateEstimator
from hctctrl.sim.frames import SPATIAL, TaskFrame
from hctctrl.sim.loop import build
from hctctrl.sim.plants.base import PlantState
from hctctrl.sim.plants.lightweight import LightweightPlant
from hctctrl.sim.task import TaskParams

#: The unmodelled load [N, N, N, N m, N m, N m, N m, N m, N m]: a push on the vehicle in
#: x and y (the size of MuJoCo's extra fluid load in the current, docs/design) and a yaw moment.
W = np.array([30.0, -20.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0])


class PushedPlant:
    """The lightweight plant with a constant generalized force ``w`` [N, N m] added.

    ``w`` enters as the actuator forces ``pinv(J_a^T(q)) w`` added to the applied
    ones at the start of each step (``J_a^T`` has full row rank), so the plant
    sees ``J_a^T f_applied + w`` exactly, with no bound on the extra part.
    """

    name = "lightweight+w"

    def __init__(self, system: HCTSystem, config: SimConfig, contact: MovingContact,
                 frame: TaskFrame, w: np.ndarray) -> None:
        self.system, self.w = system, np.asarray(w, dtype=float)
        self.inner = LightweightPlant(system, contact, config.current, config.integrator,
                                      frame)

    def reset(self, q: np.ndarray, qd: np.ndarray | None = None, t: float = 0.0) -> None:
        self.inner.reset(q, qd, t)

    def state(self) -> PlantState:
        return self.inner.state()

    def step(self, applied: np.ndarray, dt: float) -> None:
        jat = self.system.actuation_matrix(self.inner.state().q)
        self.inner.step(applied + np.linalg.pinv(jat) @ self.w, dt)


def _run(with_disturbance: bool, w: np.ndarray = W, duration: float = 12.0,
         velocity: bool = False, inertia: str = "model", true: HCTSystem | None = None):
    """``duration`` s holding the circle's start point (the task never starts), 150 N up.

    The estimate's rise time to a step is about 3 s (63 %), 8 s (95 %) with the
    default ``sigma_dist`` (:class:`hctctrl.sim.estimator.EstimatorParams`), with or
    without the velocity sensors. ``velocity``: the DVL and the gyro;
    ``inertia``: the observer inertia (``ControllerParams.disturbance_inertia``);
    ``true``: the plant's system (default: the controller's).
    """
    system = models.spatial_example()
    plant_system = system if true is None else true
    cfg = SimConfig(duration=duration, task=TaskParams(t_hold=2.0 * duration),
                    controller=ControllerParams(disturbance_inertia=inertia))
    comp = spatial_components(disturbance=with_disturbance, velocity=velocity)
    comp = dataclasses.replace(
        comp, plant=lambda s, c, ct, f: PushedPlant(plant_system, c, ct, f, w))
    loop = build(system, cfg, comp, "hct")
    res = loop.run()
    late = res.log["t"] >= duration - 1.0  # the last second
    path = np.linalg.norm(res.log["x_e"][late] - res.log["x_ref"][late], axis=1)
    return loop, res, late, path


def _offset(res, late) -> float:
    """Norm of the mean tip offset from the reference over ``late`` [m]."""
    return float(np.linalg.norm((res.log["x_e"][late] - res.log["x_ref"][late]).mean(axis=0)))


@pytest.mark.parametrize(("velocity", "inertia"), [(True, "model"), (False, "rigid"),
                                                   (True, "rigid")])
def test_load_is_learnt_with_each_sensor_set_and_observer_inertia(velocity, inertia):
    """The same load, the filter with the DVL and gyro (the default) or the M_RB feed-forward.

    The generalized force learnt, ``M_o a_d`` with the observer inertia M_o
    (M or M_RB), is within 10 % of ``w``; the mean tip offset over the last
    second is below the pose sensor's 5 mm noise (measured 0.5-4.4 mm at
    12 s: the loop's own noise wander, not the load), against the plain
    filter's 4 cm, with the same sensors (checked here too).
    """
    loop, res, late, path = _run(True, velocity=velocity, inertia=inertia)
    assert res.summary["status"] == "completed"
    ctrl = loop.controller
    m_o = ctrl.m_obs if inertia == "rigid" else ctrl.mm
    w_est = m_o @ loop.estimator.disturbance
    assert np.linalg.norm(w_est - W) < 0.1 * np.linalg.norm(W)
    assert _offset(res, late) < 5e-3
    assert np.sqrt(np.mean((res.log["force"][late] - 150.0) ** 2)) < 2.0
    if inertia == "model":  # the plain filter with the same sensors: the PD's offset
        loop_0, res_0, late_0, _ = _run(False, velocity=velocity)
        assert not loop_0.estimator.has_disturbance
        assert _offset(res_0, late_0) > 3e-2


def test_rigid_observer_inertia_holds_a_plant_without_added_mass():
    """A plant whose inertia is the rigid bodies' (MuJoCo's kind): M_RB holds, M runs away.

    The lightweight plant without added mass (drag, buoyancy and current
    kept; :func:`hctctrl.model.rigid.without_added_mass`), pushed by
    ``w``, the pose-only filter with the disturbance state. Fed forward
    through the model's M, which is up to 4.2 times the plant's inertia,
    the loop learns its own command as a disturbance and runs away (measured:
    90 N of force RMS error and a 42 cm offset over the last second at 12 s,
    speeds up to 4.5 m/s or rad/s); through M_RB, the lower bound of the
    plant's inertia, it holds (0.2 N, 0.9 mm).
    """
    true = without_added_mass(models.spatial_example())
    for inertia, holds in (("rigid", True), ("model", False)):
        loop, res, late, path = _run(True, inertia=inertia, true=true)
        force_rms = float(np.sqrt(np.mean((res.log["force"][late] - 150.0) ** 2)))
        fast = float(np.abs(res.log["qd"]).max())
        if holds:
            assert res.summary["status"] == "completed"
            assert force_rms < 2.0 and _offset(res, late) < 5e-3 and fast < 0.5
        else:
            assert force_rms > 20.0 or fast > 1.0 or res.summary["status"] != "completed"


def test_pushed_plant_adds_exactly_w():
    """The wrapper's extra actuator forces map to ``w`` through ``J_a^T`` (1e-9)."""
    system = models.spatial_example()
    q = system.default_configuration()
    jat = system.actuation_matrix(q)
    assert np.allclose(jat @ (np.linalg.pinv(jat) @ W), W, atol=1e-9)


def test_constant_unmodelled_load_is_estimated_and_compensated():
    """With the disturbance state: ``M a_d`` within 10 % of ``w`` and the tip on its reference.

    "On its reference": the mean tip offset over the last second below 4 mm,
    the level the 5 mm pose noise leaves (the nominal spatial run's path RMS
    is 2.65 mm). Without it (the same loop, the plain filter) the PD holds the
    load with a steady offset of about 4 cm (``a / kp``).
    """
    loop, res, late, path = _run(True)
    assert res.summary["status"] == "completed"
    est = loop.estimator
    assert est.has_disturbance
    w_est = loop.controller.mm @ est.disturbance  # the generalized force it learnt [N, N m]
    assert np.linalg.norm(w_est - W) < 0.1 * np.linalg.norm(W)
    offset = (res.log["x_e"][late] - res.log["x_ref"][late]).mean(axis=0)
    assert np.linalg.norm(offset) < 4e-3  # steady path error ~0 [m] (noise level)
    assert np.sqrt(np.mean((res.log["force"][late] - 150.0) ** 2)) < 2.0
    loop_0, res_0, late_0, path_0 = _run(False)
    assert res_0.summary["status"] == "completed"
    assert not loop_0.estimator.has_disturbance
    offset_0 = (res_0.log["x_e"][late_0] - res_0.log["x_ref"][late_0]).mean(axis=0)
    assert np.linalg.norm(offset_0) > 3e-2  # the plain filter: a steady offset [m]
    assert np.min(path_0) > 3e-2


def test_no_load_no_disturbance():
    """On the nominal plant (``w = 0``) the estimate stays small: nothing to learn."""
    loop, res, late, path = _run(True, np.zeros(9), duration=6.0)
    w_est = loop.controller.mm @ loop.estimator.disturbance
    assert np.linalg.norm(w_est) < 0.1 * np.linalg.norm(W)
    offset = (res.log["x_e"][late] - res.log["x_ref"][late]).mean(axis=0)
    assert np.linalg.norm(offset) < 4e-3


def test_disturbance_state_layout():
    """``disturbance=True`` adds n_q random-walk states after F; without it a_d is empty."""
    n = 9
    est = StateEstimator(n, 1e-3, np.zeros(n), 150.0, EstimatorParams(), SPATIAL,
                         disturbance=True)
    assert est.nx == 3 * n + 1 and est.has_disturbance and est.disturbance.shape == (n,)
    q = est.kf.Q[est.i_d, est.i_d]
    assert np.allclose(q, np.eye(n) * EstimatorParams().sigma_dist ** 2 * 1e-3)
    plain = StateEstimator(n, 1e-3, np.zeros(n), 150.0, EstimatorParams(), SPATIAL)
    assert plain.nx == 2 * n + 1 and not plain.has_disturbance
    assert plain.disturbance.shape == (0,)
    # the contact term: the predicted acceleration is u + g (F - F_d) with the estimate F
    g = np.linspace(-1.0, 1.0, n)
    est.set_contact_gain(g)
    est.kf.x[est.i_f] = 160.0
    est.predict(np.zeros(n))
    assert est.qd == pytest.approx(1e-3 * g * 10.0)
