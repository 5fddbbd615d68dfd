"""Navigation sensors (USBL, DVL, IMU, depth, force bias) and the disturbance filter."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hctctrl.sim.disturbance_estimator import DisturbanceEstimator, DisturbanceEstimatorParams
from hctctrl.sim.frames import PLANAR
from hctctrl.sim.plants.base import PlantState
from hctctrl.sim.sensors.navigation import (
    BiasedForceSensor,
    ImuSensor,
    NavigationParams,
    UsblSensor,
    navigation_sensors,
)


def _state(q, qd=None, t=0.0, force=150.0):
    q = np.asarray(q, dtype=float)
    qd = np.zeros_like(q) if qd is None else np.asarray(qd, dtype=float)
    return PlantState(t, q, qd, np.zeros(2), np.zeros(2), np.array([0.0, -force]))


def test_usbl_noise_grows_with_the_slant_range(rng):
    p = NavigationParams()
    usbl = UsblSensor(PLANAR, p)
    for depth in (5.0, 40.0):
        q = np.array([25.0, depth, 0.0, 0.0, 0.0])
        z = np.array([usbl.measure(_state(q), rng) for _ in range(4000)])
        expect = math.hypot(p.usbl_floor, p.usbl_fraction * depth)
        assert np.std(z - q[:2], axis=0) == pytest.approx([expect, expect], rel=0.06)
        assert np.mean(z - q[:2], axis=0) == pytest.approx([0, 0], abs=4 * expect / 60)


def test_imu_bias_is_a_random_walk(rng):
    """Over 100 s the pitch bias spreads as sigma_w sqrt(t) (checked over 300 sensors)."""
    p = NavigationParams()
    ends = []
    for _ in range(300):
        imu = ImuSensor(PLANAR, p)
        for t in np.arange(0, 100.01, 1.0):
            imu.measure(_state(np.zeros(5), t=t), rng)
        ends.append(imu.bias.value.copy())
    ends = np.array(ends)
    assert np.std(ends[:, 0]) == pytest.approx(p.pitch_bias_walk * 10, rel=0.15)
    assert np.std(ends[:, 1]) == pytest.approx(p.rate_bias_walk * 10, rel=0.15)


def test_force_sensor_has_a_bias_that_stays(rng):
    p = NavigationParams()
    sensor = BiasedForceSensor(PLANAR, p, np.random.default_rng(5))
    b0 = float(sensor.bias.value[0])
    z = np.array([sensor.measure(_state(np.zeros(5), t=k * 0.004), rng)[0]
                  for k in range(2500)])
    assert abs(b0) > 0.0
    assert np.mean(z) - 150.0 == pytest.approx(b0, abs=0.15)
    assert np.std(z) == pytest.approx(p.force_std, rel=0.15)


def test_navigation_sensors_names_and_rates():
    sensors = navigation_sensors(NavigationParams(), 2, PLANAR, np.random.default_rng(0))
    assert [s.name for s in sensors] == ["usbl", "dvl", "imu", "depth", "encoders", "force"]
    assert [s.rate for s in sensors] == [5.0, 8.0, 100.0, 10.0, 250.0, 250.0]
    est = DisturbanceEstimator(5, 1e-3, np.zeros(5), 150.0, DisturbanceEstimatorParams())
    assert all(est.knows(s.name) for s in sensors)


def test_filter_learns_a_constant_disturbance(rng):
    """A unit mass pushed by an unknown 0.2 m/s^2 along x: the filter's a_d converges to it."""
    dt, n = 1e-3, 5
    est = DisturbanceEstimator(n, dt, np.zeros(n), 0.0, DisturbanceEstimatorParams())
    a_true = np.array([0.2, -0.1, 0.0, 0.0, 0.0])
    q, qd = np.zeros(n), np.zeros(n)
    sensors = navigation_sensors(NavigationParams(), 2, PLANAR, np.random.default_rng(1))
    every = {s.name: max(1, int(round(1 / (s.rate * dt)))) for s in sensors}
    late = []
    for k in range(30000):
        qd = qd + dt * a_true
        q = q + dt * qd
        st = _state(q, qd, t=k * dt, force=0.0)
        est.predict(np.zeros(n))
        names = [s.name for s in sensors if k % every[s.name] == 0]
        if names:
            z = np.concatenate([s.measure(st, rng) for s in sensors if s.name in names])
            est.update(tuple(names), z)
        if k >= 20000:
            late.append(est.disturbance[:2].copy())
    late = np.array(late)
    assert np.mean(late, axis=0) == pytest.approx(a_true[:2], abs=0.02)
    assert np.all(np.std(late, axis=0) < 0.05)
    assert est.q[:2] == pytest.approx(q[:2], abs=0.05)
