"""The spatial velocity sensors (DVL, gyro), their filter models, the observer-inertia option."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hctctrl import HCTSystem, models
from hctctrl.exceptions import ConfigurationError
from hctctrl.sim.controller import ControllerParams, MotionForceController
from hctctrl.sim.estimator import EstimatorParams, StateEstimator
from hctctrl.sim.frames import SPATIAL
from hctctrl.sim.plants.base import PlantState
from hctctrl.sim.sensors.ideal import SensorParams, ideal_sensors
from hctctrl.sim.sensors.navigation import DvlSensor, GyroSensor, NavigationParams

N_Q = 9  # the spatial example: 6 vehicle coordinates, 3 joints


def _state(qd: np.ndarray, t: float = 0.0) -> PlantState:
    return PlantState(t, np.zeros(N_Q), np.asarray(qd, dtype=float), np.zeros(3), np.zeros(3),
                      np.array([0.0, 0.0, -150.0]))


def test_dvl_and_gyro_read_the_spatial_rates_with_the_navigation_noise(rng):
    """Means are the true rates, standard deviations the navigation set's figures (4000 draws)."""
    p = NavigationParams()
    qd = np.array([0.1, -0.2, 0.05, 0.01, -0.02, 0.03, 0.5, 0.6, 0.7])
    dvl, gyro = DvlSensor(SPATIAL, p), GyroSensor(SPATIAL, p)
    assert (dvl.rate, gyro.rate) == (p.dvl_rate, p.imu_rate)
    z = np.array([dvl.measure(_state(qd), rng) for _ in range(4000)])
    assert z.shape == (4000, 3)
    assert np.mean(z, axis=0) == pytest.approx(qd[:3], abs=4 * p.dvl_std / 60)
    assert np.std(z, axis=0) == pytest.approx([p.dvl_std] * 3, rel=0.06)
    # the gyro at one instant: its bias does not move, only the white noise
    w = np.array([gyro.measure(_state(qd, t=0.0), rng) for _ in range(4000)])
    assert w.shape == (4000, 3)
    assert np.mean(w, axis=0) == pytest.approx(qd[3:6], abs=4 * p.rate_std / 60)
    assert np.std(w, axis=0) == pytest.approx([p.rate_std] * 3, rel=0.06)


def test_gyro_bias_is_the_imus_random_walk(rng):
    """Over 100 s each axis's bias spreads as rate_bias_walk sqrt(t) (300 sensors)."""
    p = NavigationParams()
    ends = []
    for _ in range(300):
        gyro = GyroSensor(SPATIAL, p)
        for t in np.arange(0.0, 100.01, 1.0):
            gyro.measure(_state(np.zeros(N_Q), t=t), rng)
        ends.append(gyro.bias.value.copy())
    assert np.std(np.array(ends), axis=0) == pytest.approx([p.rate_bias_walk * 10] * 3,
                                                           rel=0.15)


def test_spatial_sensor_set_appends_the_velocity_sensors():
    """Pose, encoders, force first (their seeds unchanged), then dvl and gyro."""
    plain = ideal_sensors(SensorParams(), 3, SPATIAL)
    full = ideal_sensors(SensorParams(), 3, SPATIAL, NavigationParams())
    assert [s.name for s in plain] == ["pose", "encoders", "force"]
    assert [s.name for s in full] == ["pose", "encoders", "force", "dvl", "gyro"]


def test_filter_reads_the_velocity_sensors_from_qd():
    """``dvl`` reads qd[0:3], ``gyro`` qd[3:6]; fused, they set the velocity estimate."""
    est = StateEstimator(N_Q, 1e-3, np.zeros(N_Q), 150.0, EstimatorParams(), SPATIAL)
    h_dvl, r_dvl = est.models["dvl"]
    h_gyro, r_gyro = est.models["gyro"]
    assert [tuple(np.flatnonzero(row)) for row in h_dvl] == [(9,), (10,), (11,)]
    assert [tuple(np.flatnonzero(row)) for row in h_gyro] == [(12,), (13,), (14,)]
    assert r_dvl == pytest.approx([0.005**2] * 3) and r_gyro == pytest.approx([0.002**2] * 3)
    v = np.array([0.1, -0.05, 0.02, 0.01, 0.0, -0.01])
    for _ in range(200):  # a vehicle at constant velocity, measured noise-free every tick
        est.predict(np.zeros(N_Q))
        est.update(("dvl", "gyro"), v)
    assert est.qd[:6] == pytest.approx(v, abs=1e-4)
    assert est.qd[6:] == pytest.approx(np.zeros(3), abs=1e-12)  # the joints: not measured


class _FullAllocator:
    """Delivers every request exactly (feasible)."""

    def allocate(self, q: np.ndarray, f_q: np.ndarray) -> object:
        class _Res:
            feasible = True
            achieved = np.array(f_q, dtype=float)

        return _Res()


def _rigid_bodies(system):
    """``system`` with every body's added mass zeroed, built here for an independent M_RB."""
    d = system.description
    links = tuple(dataclasses.replace(b, added_mass=(0.0,) * 6) for b in d.arm.links)
    return HCTSystem(dataclasses.replace(d, vehicle=dataclasses.replace(
        d.vehicle, added_mass=(0.0,) * 6), arm=dataclasses.replace(d.arm, links=links)))


@settings(max_examples=8, deadline=None)
@given(st.lists(st.floats(-0.5, 0.5), min_size=N_Q, max_size=N_Q))
def test_rigid_observer_inertia_feeds_m_rb_forward(a_d):
    """``"rigid"``: f_q = f_law - M_RB a_d, the filter told M_RB^-1 (f_q - h - J_e^T f_e^d).

    ``"model"``: f_q = f_law - M a_d and M^-1 (...). M_RB from the system with its
    added mass zeroed here (:func:`_rigid_bodies`, not the controller's
    :func:`hctctrl.model.rigid.without_added_mass`), f_law from the controller
    without a_d.
    """
    a_d = np.array(a_d)
    system = models.spatial_example()
    q = system.default_configuration()
    qd = np.zeros(N_Q)
    ref = np.zeros((3, 3))
    ref[0] = system.end_effector_position(q) + np.array([0.05, -0.03, 0.0])  # a path error
    fe = SPATIAL.force_vector(150.0)
    h = system.bias(q) + system.end_effector_jacobian(q).T @ fe
    for kind, mm in (("model", system.mass_matrix(q)),
                     ("rigid", _rigid_bodies(system).mass_matrix(q))):
        params = ControllerParams(disturbance_inertia=kind)
        law = MotionForceController(system, q, 150.0, params, SPATIAL)
        f_law = law.step(q, qd, 140.0, ref, 1e-3)  # and a force error
        ctrl = MotionForceController(system, q, 150.0, params, SPATIAL)
        f_q = ctrl.step(q, qd, 140.0, ref, 1e-3, a_d)
        ctrl.observe(_FullAllocator().allocate(q, f_q))  # type: ignore[arg-type]
        assert f_q == pytest.approx(f_law - mm @ a_d, rel=1e-9, abs=1e-6)
        assert np.linalg.norm(np.linalg.solve(mm, f_law - h)) > 0.05  # the law accelerates
        assert ctrl.last_acc == pytest.approx(np.linalg.solve(mm, f_q - h), rel=1e-6, abs=1e-8)
        j_s = system.end_effector_jacobian(q).T @ SPATIAL.s
        assert ctrl.contact_gain == pytest.approx(-np.linalg.solve(mm, j_s), rel=1e-9)


def test_unknown_observer_inertia_names_the_choices():
    with pytest.raises(ConfigurationError, match=r"disturbance_inertia = 'added'.*'model', "
                       r"'rigid'") as info:
        ControllerParams(disturbance_inertia="added")
    assert isinstance(info.value, ValueError)
