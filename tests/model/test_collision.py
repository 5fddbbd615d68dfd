"""Self-collision geometry: exact segment tests against dense sampling and hand cases."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl import ModelError, models
from hctctrl.model.collision import check_collisions, segment_distance, segment_enters_box


def test_segment_enters_box_matches_dense_sampling(rng):
    half = np.array([0.2, 0.5])
    hits = 0
    for _ in range(400):
        p0, p1 = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
        t = np.linspace(0, 1, 2001)[:, None]
        pts = p0 + t * (p1 - p0)
        sampled = bool(np.any(np.all(np.abs(pts) < half, axis=1)))
        exact = segment_enters_box(p0, p1, half)
        if sampled:
            assert exact
            hits += 1
        elif exact:  # a grazing cut the sampling missed: the cut must be tiny
            mid = [p for p in pts if np.all(np.abs(p) < half + 1e-3)]
            assert mid
    assert 50 < hits < 350  # both outcomes were exercised


def test_segment_on_a_face_does_not_enter():
    half = np.array([0.2, 0.5])
    assert not segment_enters_box(np.array([0.2, -0.3]), np.array([0.2, 0.4]), half)
    assert not segment_enters_box(np.array([0.2, 0.0]), np.array([1.0, 0.0]), half)
    assert segment_enters_box(np.array([0.2, 0.0]), np.array([-1.0, 0.0]), half)


def test_segment_distance_matches_sampling(rng):
    for _ in range(200):
        a0, a1, b0, b1 = (rng.uniform(-1, 1, 2) for _ in range(4))
        t = np.linspace(0, 1, 801)[:, None]
        pa, pb = a0 + t * (a1 - a0), b0 + t * (b1 - b0)
        sampled = np.min(np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2))
        exact = segment_distance(a0, a1, b0, b1)
        assert exact <= sampled + 1e-12
        assert sampled - exact <= 5e-3


@pytest.mark.parametrize("joint_1,inside", [(np.pi / 2, False), (-np.pi / 2, True),
                                            (0.0, False), (np.pi / 4, False)])
def test_paper_link_1_hand_cases(paper, joint_1, inside):
    """Link 0 hangs down the front face; joint_1 = -pi/2 turns link 1 back into the vehicle."""
    q = np.array([25.0, 10.0, 0.1, joint_1, 0.0])
    report = check_collisions(paper, q)
    assert ("link_1" in report.with_vehicle) is inside


def test_folded_arm_hits_its_own_mount(paper):
    """Link 2 folded back along link 1 (joint_2 = pi) lies on link 0's region: a link pair."""
    q = np.array([25.0, 10.0, 0.0, np.pi / 2, 2.6])
    report = check_collisions(paper, q)
    assert ("link_0", "link_2") in report.between_links
    assert not report.free


def test_spatial_is_refused(spatial):
    with pytest.raises(ModelError, match="only planar"):
        check_collisions(spatial, spatial.default_configuration())


def test_models_default_configuration_is_collision_free():
    system = models.paper_planar()
    assert check_collisions(system, system.default_configuration()).free
