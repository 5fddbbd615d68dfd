"""Vehicle path (arm fixed, vehicle translates), posture(), and the batch's model facts."""

from __future__ import annotations

import numpy as np
import pytest
from random_systems import random_q, random_system

from hctctrl import CapabilityError
from hctctrl.capability.paths import circle_point, posture, vehicle_circle_path


@pytest.mark.parametrize("q0", [None, (25.0, 12.02, -0.0936, 0.0, 0.0),
                                (24.0, 9.0, 0.3, 1.0, -2.0)])
def test_vehicle_path_tip_on_circle_and_arm_fixed(paper, q0):
    c = vehicle_circle_path(paper, q0, radius=1.0, n_points=90)
    tips = np.stack([paper.end_effector_position(q) for q in c.q])
    assert np.max(np.linalg.norm(tips - circle_point(c.centre, 1.0, c.angle), axis=1)) <= 1e-9
    assert c.max_error <= 1e-9
    start = paper.default_configuration() if q0 is None else np.asarray(q0)
    assert np.array_equal(c.q[:, 2:], np.repeat(start[None, 2:], 90, axis=0))  # pitch, joints
    assert np.allclose(c.q[0], start)
    np.testing.assert_allclose(tips[0], paper.end_effector_position(start), atol=1e-12)
    # the vehicle itself traces a circle of the same radius, centre 1 m behind its start
    np.testing.assert_allclose(np.linalg.norm(c.q[:, :2] - (start[:2] - [1.0, 0.0]), axis=1), 1.0)


def test_vehicle_path_spatial_keeps_y_and_attitude(spatial):
    c = vehicle_circle_path(spatial, n_points=24, radius=0.5)
    q0 = spatial.default_configuration()
    tips = np.stack([spatial.end_effector_position(q) for q in c.q])
    assert np.allclose(tips[:, 1], tips[0, 1], atol=1e-12)
    assert np.max(np.linalg.norm(tips[:, [0, 2]] - circle_point(c.centre, 0.5, c.angle),
                                 axis=1)) <= 1e-9
    assert np.array_equal(c.q[:, 3:], np.repeat(q0[None, 3:], 24, axis=0))
    assert np.all(c.q[:, 1] == q0[1])


def test_min_norm_circle_spatial_stays_in_the_xz_plane(spatial):
    from hctctrl.capability import circle_path

    c = circle_path(spatial, n_points=24, radius=0.5)
    tips = np.stack([spatial.end_effector_position(q) for q in c.q])
    assert np.allclose(tips[:, 1], tips[0, 1], atol=1e-9)
    assert np.max(np.linalg.norm(tips[:, [0, 2]] - circle_point(c.centre, 0.5, c.angle),
                                 axis=1)) <= 1e-9
    assert np.ptp(c.q[:, 6:], axis=0).max() > 0.01  # minimum norm moves the joints too


def test_min_norm_path_moves_the_arm_vehicle_path_does_not(paper):
    from hctctrl.capability import circle_path

    mn = circle_path(paper, n_points=36)
    assert np.ptp(mn.q[:, 3:], axis=0).max() > 0.1  # the minimum-norm circle turns the joints


@pytest.mark.parametrize("kw, match", [
    ({"radius": 0.0}, "radius = 0.0 m must be positive"),
    ({"radius": float("nan")}, "radius"),
    ({"n_points": 1}, "n_points = 1 must be >= 2"),
    ({"q0": [1.0, 2.0]}, "q0 must have length 5"),
])
def test_vehicle_path_bad_input(paper, kw, match):
    with pytest.raises(CapabilityError, match=match):
        vehicle_circle_path(paper, **kw)


def test_posture_sets_depth_pitch_arm(paper, spatial):
    q = posture(paper, 12.5, -0.1, (0.2, -0.3))
    np.testing.assert_array_equal(q, [25.0, 12.5, -0.1, 0.2, -0.3])
    np.testing.assert_array_equal(posture(paper), paper.default_configuration())
    qs = posture(spatial, depth=30.0, pitch=0.05, arm=(0.1, 0.2, 0.3))
    assert qs[2] == 30.0 and qs[4] == 0.05 and tuple(qs[6:]) == (0.1, 0.2, 0.3)
    with pytest.raises(CapabilityError, match="arm must have length 2"):
        posture(paper, arm=(0.0,))
    with pytest.raises(CapabilityError, match="depth"):
        posture(paper, depth=float("inf"))


@pytest.mark.parametrize("seed", range(6))
def test_model_properties_the_batched_search_uses(seed, paper):
    """J_a^T does not depend on the joints; J_e and h not on the vehicle position."""
    rng = np.random.default_rng(seed)
    for system in (paper, random_system(seed)):
        q = random_q(system, rng)
        q2 = q.copy()
        q2[system.n_q - system.n_m:] += rng.uniform(-1, 1, system.n_m)
        np.testing.assert_array_equal(system.actuation_matrix(q), system.actuation_matrix(q2))
        q3 = q.copy()
        q3[:2] += rng.uniform(-1, 1, 2)
        np.testing.assert_allclose(system.end_effector_jacobian(q3),
                                   system.end_effector_jacobian(q), atol=1e-12)
        np.testing.assert_allclose(system.bias(q3), system.bias(q), atol=1e-9)
