"""Model actuation (eqs. 5-9): J_t^T, J_c^T, J_a^T against independent checks."""

from __future__ import annotations

import numpy as np
import pytest
from random_systems import central_diff, random_q

from hctctrl import models
from hctctrl.model.kinematics import rpy_matrix


def _world_point(system, q, local):
    """World position of a vehicle-frame point (an independent rotation, from the conventions)."""
    if system.planar:
        c, s = np.cos(q[2]), np.sin(q[2])
        rot = np.array([[c, s], [-s, c]])  # body to world, z down, pitch positive nose up
        return q[:2] + rot @ local, rot
    rot = rpy_matrix(*q[3:6])
    return q[:3] + rot @ local, rot



@pytest.mark.parametrize("name", ["paper_planar", "spatial_example"])
def test_actuation_matrix_is_virtual_work(name, rng):
    """Each column of J_a^T(q) is (d B / d q)^T F for its force F at its point B(q).

    Thrusters: F = R f_b at B = p + R r; cables: the unit vector from the
    attachment point to the anchor; joints: a unit torque on their own
    coordinate. Derivatives by central differences: independent of the
    compiled kernels and of the wrench algebra of eqs. (5)-(9).
    """
    system = models.BUILTIN[name]()
    desc = system.description
    dim = 2 if system.planar else 3
    for _ in range(10):
        q = random_q(system, rng)
        jat = system.actuation_matrix(q)
        cols = []
        for t in desc.thrusters:
            r, d = np.array(t.position, float), np.array(t.direction, float)
            d = d / np.linalg.norm(d)
            jac = central_diff(lambda qq, r=r: _world_point(system, qq, r)[0], q)
            cols.append(jac.T @ (_world_point(system, q, r)[1] @ d))
        for c in desc.cables:
            r, anchor = np.array(c.attachment, float), np.array(c.anchor, float)
            b = _world_point(system, q, r)[0]
            jac = central_diff(lambda qq, r=r: _world_point(system, qq, r)[0], q)
            cols.append(jac.T @ ((anchor - b) / np.linalg.norm(anchor - b)))
        for k in range(system.n_m):
            cols.append(np.eye(system.n_q)[system.n_v + k])
        assert np.allclose(jat, np.array(cols).T, atol=1e-6), name
        assert dim == system.n_e


def test_actuation_matrix_at_zero_pitch_equals_table_one_by_hand(paper):
    """Thruster columns of J_a^T at pitch 0: (u_x, u_z, r_z u_x - r_x u_z) from Table I."""
    q = paper.default_configuration().copy()
    q[2] = 0.0
    jat = paper.actuation_matrix(q)
    by_hand = np.array(
        [
            [1.0, 0.0, -1.0, 0.0],
            [0.0, -1.0, 0.0, 1.0],
            [-0.25, 0.25, -0.25, 0.25],  # e.g. thruster 1: (-0.25)(1) - (0.25)(0)
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
        ]
    )
    assert np.array_equal(jat[:, :4], by_hand)
    assert np.array_equal(jat[3:, 6:], np.eye(2))
    assert np.array_equal(jat[3:, :6], np.zeros((2, 6)))


def test_cable_columns_point_from_attachment_to_anchor(paper, rng):
    """Each cable column's force is the unit vector from B_j (on the vehicle) to A_j."""
    for _ in range(10):
        q = random_q(paper, rng)
        jat = paper.actuation_matrix(q)
        th = q[2]
        r = np.array([[np.cos(th), np.sin(th)], [-np.sin(th), np.cos(th)]])
        for j, cable in enumerate(paper.description.cables):
            b_world = q[:2] + r @ np.array(cable.attachment)
            u = np.array(cable.anchor) - b_world
            u /= np.linalg.norm(u)
            col = jat[:, paper.n_t + j]
            assert np.allclose(col[:2], u, atol=1e-12)
            assert np.linalg.norm(col[:2]) == pytest.approx(1.0)


def test_spatial_cable_columns_point_to_anchor(spatial, rng):
    q = random_q(spatial, rng)
    u, length = spatial.cable_directions(q)
    rot = rpy_matrix(*q[3:6])
    for j, cable in enumerate(spatial.description.cables):
        b = q[:3] + rot @ np.array(cable.attachment)
        d = np.array(cable.anchor) - b
        assert length[j] == pytest.approx(np.linalg.norm(d))
        assert np.allclose(rot @ u[:, j], d / np.linalg.norm(d))


def test_cable_free_actuation_drops_cable_columns(paper, paper_free, rng):
    q = random_q(paper, rng)
    a, b = paper.actuation_matrix(q), paper_free.actuation_matrix(q)
    assert b.shape == (5, 6)
    assert np.array_equal(np.delete(a, [4, 5], axis=1), b)


def test_thruster_matrix_and_body_frames(paper):
    """J_t^T is Table I in the vehicle frame; the arm hangs from the front face when straight."""
    jt = paper.thruster_matrix()
    assert np.array_equal(jt[:, 0], [1.0, 0.0, -0.25])
    assert np.array_equal(jt[:, 3], [0.0, 1.0, 0.25])
    q = np.array([25.0, 10.0, 0.0, 0.0, 0.0])
    origins, ends = paper.body_frames(q)
    assert np.allclose(origins[1], [25.1735, 10.0])  # mount at x = L/2 of the vehicle
    assert np.allclose(ends[-1], [25.1735, 10.0 + 0.315 + 0.45 + 0.5])  # straight down (+z)
    assert np.allclose(ends[-1], paper.end_effector_position(q))



@pytest.mark.parametrize("name", ["paper_planar", "spatial_example"])
def test_actuation_matrix_into_refreshes_a_filled_matrix(name, rng):
    """The loop path (constant entries once, then in place) equals a fresh J_a^T(q)."""
    system = getattr(models, name)()
    out = system.actuation_matrix(system.default_configuration()).copy()
    for _ in range(5):
        q = random_q(system, rng)
        system.actuation_matrix_into(q, out)
        np.testing.assert_array_equal(out, system.actuation_matrix(q))


@pytest.mark.parametrize("name", ["paper_planar", "spatial_example"])
def test_public_control_loop_path_equals_actuation_matrix(name, rng):
    """``system.actuation``: fill_constant once, fill per tick = J_a^T(q); constants read-only."""
    system = models.BUILTIN[name]()
    act = system.actuation
    buf = np.full((system.n_q, system.n_a), np.nan)
    act.fill_constant(buf)
    for _ in range(5):
        q = random_q(system, rng)
        act.fill(q, buf)
        assert np.array_equal(buf, system.actuation_matrix(q))
    assert act.spatial == (not system.planar)
    assert act.anchors.shape == act.attachments.shape == (system.n_e, system.n_c)
    for arr in (act.thruster_wrench, act.anchors, act.attachments):
        with pytest.raises(ValueError):
            arr[0, 0] = 1.0
    assert np.array_equal(act.thruster_wrench, system.thruster_matrix())
