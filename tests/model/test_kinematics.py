"""Model kinematics: J_e, vehicle Jacobian and body frames against independent checks."""

from __future__ import annotations

import numpy as np
import pytest
from random_systems import central_diff, random_q

from hctctrl import models
from hctctrl.model.kinematics import rpy_matrix


@pytest.mark.parametrize("name", ["paper_planar", "spatial_example"])
def test_end_effector_jacobian_matches_central_differences(name, rng):
    """J_e equals the central-difference derivative of the end-effector position."""
    system = models.BUILTIN[name]()
    for _ in range(20):
        q = random_q(system, rng)
        num = central_diff(system.end_effector_position, q)
        assert np.max(np.abs(system.end_effector_jacobian(q) - num)) <= 1e-6


def test_vehicle_jacobian_planar_matches_differences(paper, rng):
    """J_v maps qd_v to the body-frame velocity R^T p_dot and the pitch rate."""
    for _ in range(20):
        q = random_q(paper, rng)
        qd = rng.standard_normal(paper.n_q)
        jv = paper.vehicle_jacobian(q)
        th = q[2]
        r = np.array([[np.cos(th), np.sin(th)], [-np.sin(th), np.cos(th)]])
        h = 1e-6
        dr = (np.array([[np.cos(th + h * qd[2]), np.sin(th + h * qd[2])],
                        [-np.sin(th + h * qd[2]), np.cos(th + h * qd[2])]])
              - np.array([[np.cos(th - h * qd[2]), np.sin(th - h * qd[2])],
                          [-np.sin(th - h * qd[2]), np.cos(th - h * qd[2])]])) / (2 * h)
        omega = (r.T @ dr)[0, 1]  # R^T R_dot = [[0, w], [-w, 0]]
        expect = np.r_[r.T @ qd[:2], omega]
        assert np.allclose(jv @ qd[:3], expect, atol=1e-6)


def test_vehicle_jacobian_spatial_matches_rotation_differences(spatial, rng):
    """omega_b from J_v equals vee(R^T dR/dt) by central differences of the rotation."""
    for _ in range(20):
        q = random_q(spatial, rng)
        qd = rng.standard_normal(spatial.n_q)
        jv = spatial.vehicle_jacobian(q)
        rot = rpy_matrix(*q[3:6])
        h = 1e-6
        dr = (rpy_matrix(*(q[3:6] + h * qd[3:6])) - rpy_matrix(*(q[3:6] - h * qd[3:6]))) / (2 * h)
        w = rot.T @ dr
        omega = np.array([w[2, 1], w[0, 2], w[1, 0]])
        assert np.allclose(jv[3:, 3:] @ qd[3:6], omega, atol=1e-6)
        assert np.allclose(jv[:3, :3] @ qd[:3], rot.T @ qd[:3], atol=1e-12)


def test_fast_end_effector_kinematics(paper, rng):
    ev = paper.dynamics_evaluator()
    for _ in range(10):
        q, qd = random_q(paper, rng), rng.standard_normal(5)
        full = ev.evaluate(q, qd)
        for a, b in zip(ev.end_effector(q, qd), full[2:]):
            assert np.allclose(a, b, atol=1e-12)

