"""Self-collision geometry: exact segment tests against dense sampling and hand cases."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl import models
from hctctrl.model.collision import (
    box_signed_distance,
    check_collisions,
    clearance_along,
    link_clearance,
    segment_box_signed_distance,
    segment_box_signed_distance_one,
    segment_distance,
    segment_enters_box,
)


@pytest.mark.parametrize("half", [np.array([0.2, 0.5]), np.array([0.5, 0.4, 0.3])],
                         ids=["planar", "spatial"])
def test_segment_enters_box_matches_dense_sampling(rng, half):
    hits, n = 0, 400
    for _ in range(n):
        p0, p1 = rng.uniform(-1, 1, len(half)), rng.uniform(-1, 1, len(half))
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
    assert 0.1 * n < hits < 0.9 * n  # both outcomes were exercised


def test_segment_on_a_face_does_not_enter():
    half = np.array([0.2, 0.5])
    assert not segment_enters_box(np.array([0.2, -0.3]), np.array([0.2, 0.4]), half)
    assert not segment_enters_box(np.array([0.2, 0.0]), np.array([1.0, 0.0]), half)
    assert segment_enters_box(np.array([0.2, 0.0]), np.array([-1.0, 0.0]), half)


@pytest.mark.parametrize("dim", [2, 3])
def test_segment_distance_matches_sampling(rng, dim):
    """Random, parallel and degenerate (point) segments against a dense grid."""
    cases = [tuple(rng.uniform(-1, 1, dim) for _ in range(4)) for _ in range(200)]
    a0, a1, b0 = (rng.uniform(-1, 1, dim) for _ in range(3))
    cases.append((a0, a1, b0, b0 + 0.7 * (a1 - a0)))  # parallel
    cases.append((a0, a0, b0, b0 + (a1 - a0)))  # a point and a segment
    cases.append((a0, a1, b0, b0))
    for a0, a1, b0, b1 in cases:
        t = np.linspace(0, 1, 801)[:, None]
        pa, pb = a0 + t * (a1 - a0), b0 + t * (b1 - b0)
        sampled = np.min(np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2))
        exact = segment_distance(a0, a1, b0, b1)
        assert exact <= sampled + 1e-12
        assert sampled - exact <= 5e-3


@pytest.mark.parametrize("joint_1,inside", [(np.pi / 2, False), (-np.pi / 2, True),
                                            (0.0, True), (np.pi / 4, False)])
def test_paper_link_1_hand_cases(paper, joint_1, inside):
    """Link 0 hangs down the front face; joint_1 = -pi/2 turns link 1 back into the vehicle.

    joint_1 = 0 lays link 1 along the front face: its capsule is half its width in the hull.
    """
    q = np.array([25.0, 10.0, 0.1, joint_1, 0.0])
    report = check_collisions(paper, q)
    assert ("link_1" in report.with_vehicle) is inside


def test_folded_arm_hits_its_own_mount(paper):
    """Link 2 folded back along link 1 (joint_2 = pi) lies on link 0's region: a link pair."""
    q = np.array([25.0, 10.0, 0.0, np.pi / 2, 2.6])
    report = check_collisions(paper, q)
    assert ("link_0", "link_2") in report.between_links
    assert not report.free


def test_spatial_crossing_segments_touch():
    """Two skew segments through a common point are at distance 0; lifted by h, at h."""
    a0, a1 = np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    b0, b1 = np.array([0.0, -1.0, 0.0]), np.array([0.0, 1.0, 0.0])
    assert segment_distance(a0, a1, b0, b1) == pytest.approx(0.0, abs=1e-15)
    lift = np.array([0.0, 0.0, 0.3])
    assert segment_distance(a0, a1, b0 + lift, b1 + lift) == pytest.approx(0.3)


def test_spatial_default_configuration_is_collision_free(spatial):
    assert check_collisions(spatial, spatial.default_configuration()).free


def test_spatial_folded_forearm_hits_the_base_link(spatial):
    """A hand-made fold: the forearm's last 5 cm reach back onto the base link.

    The elbow at pi lays the forearm (0.5 m) along the upper arm (0.45 m), so its
    end is 5 cm past the shoulder, 5 cm from the base link's end (half widths
    0.075 + 0.05 m): a link pair, not a vehicle hit (the arm hangs in front of the box).
    """
    q = spatial.default_configuration().copy()
    q[6:] = (0.0, -np.pi / 2, np.pi)  # upper arm straight down (z is down), forearm back up
    starts, ends = spatial.body_frames(q)
    # by hand: the forearm ends 5 cm above the shoulder pitch joint, at the base link's end
    np.testing.assert_allclose(ends[3], starts[2] - [0.0, 0.0, 0.05], atol=1e-12)
    report = check_collisions(spatial, q)
    assert report.between_links == (("base", "forearm"),)
    assert report.with_vehicle == ()
    q[8] = np.pi / 2  # elbow at a right angle: the forearm points forward, clear
    assert check_collisions(spatial, q).free


def test_spatial_arm_turned_back_enters_the_box(spatial):
    """Shoulder yaw pi turns the arm back over the vehicle: the upper arm enters its box."""
    q = spatial.default_configuration().copy()
    q[6:] = (np.pi, 0.0, 0.0)
    assert "upper_arm" in check_collisions(spatial, q).with_vehicle


def test_models_default_configuration_is_collision_free():
    system = models.paper_planar()
    assert check_collisions(system, system.default_configuration()).free


def test_compact_wrist_pairs_are_not_checked_but_a_folded_wrist_is():
    """Links closer along the chain than their half widths always touch: not checked.

    The work-class arm's compact wrist; the jaw folded back onto the forearm
    (wrist pitch pi) is still a hit.
    """
    work = models.work_class()
    q = work.default_configuration().copy()
    assert check_collisions(work, q).free  # forearm-wrist_2 and wrist_1-jaw would always touch
    q[9] = np.pi  # wrist pitch: the wrist and the jaw turn back along the forearm
    assert ("forearm", "jaw") in check_collisions(work, q).between_links


def test_box_signed_distance_hand_values():
    """Outside: Euclidean distance to the box; inside: minus the distance to the nearest face."""
    half = np.array([0.2, 0.5])
    assert box_signed_distance(np.array([0.5, 0.9]), half) == pytest.approx(0.5)  # (0.3, 0.4)
    assert box_signed_distance(np.array([0.5, 0.0]), half) == pytest.approx(0.3)
    assert box_signed_distance(np.array([0.1, 0.0]), half) == pytest.approx(-0.1)
    assert box_signed_distance(np.array([0.0, 0.45]), half) == pytest.approx(-0.05)


@pytest.mark.parametrize("half", [np.array([0.2, 0.5]), np.array([0.5, 0.4, 0.3])],
                         ids=["planar", "spatial"])
def test_segment_box_signed_distance_matches_dense_sampling(rng, half):
    """The closed forms (batched and per segment) equal the minimum over 20,001 samples."""
    dim = len(half)
    p0, p1 = rng.uniform(-1, 1, (300, dim)), rng.uniform(-1, 1, (300, dim))
    p1[:30, 0] = p0[:30, 0]  # segments parallel to a face
    p1[30:40] = p0[30:40]  # points
    batched = segment_box_signed_distance(p0, p1, half)
    t = np.linspace(0, 1, 20001)[:, None]
    inside = 0
    for a, b, exact in zip(p0, p1, batched):
        sampled = float(np.min(box_signed_distance(a + t * (b - a), half)))
        assert exact <= sampled + 1e-12
        assert sampled - exact <= 1e-4
        assert segment_box_signed_distance_one(a, b, half) == pytest.approx(exact, abs=1e-12)
        inside += exact < 0
    assert 0.1 * len(p0) < inside < 0.9 * len(p0)  # both signs were exercised


def test_segment_box_signed_distance_hand_values():
    """A segment past a corner, one along a face, one through the middle."""
    half = np.array([0.2, 0.5])
    # from (0.5, 0.9) to (0.9, 0.5): nearest to the corner (0.2, 0.5) at (0.5, 0.9)... and
    # along the diagonal x + z = 1.4 the nearest point to the corner is (0.55, 0.85)
    d = segment_box_signed_distance_one(np.array([0.5, 0.9]), np.array([0.9, 0.5]), half)
    assert d == pytest.approx(np.hypot(0.35, 0.35))
    assert segment_box_signed_distance_one(np.array([0.2, -1.0]), np.array([0.2, 1.0]),
                                           half) == pytest.approx(0.0, abs=1e-15)
    # through the centre: the deepest point is the centre, 0.2 from the x faces
    assert segment_box_signed_distance_one(np.array([-1.0, 0.0]), np.array([1.0, 0.0]),
                                           half) == pytest.approx(-0.2)


@pytest.mark.parametrize("joint_1,expected", [
    (0.0, -0.075),  # along the front face: the 0.15 m link's capsule half in the hull
    (np.pi / 2, 0.075),  # straight out: housing end 0.15 m off the face, minus 0.075 m
    (np.pi / 6, 0.0),  # 30 degrees: the housing's end 0.15 sin 30 = 0.075 m off, touching
    (-np.pi / 2, -0.1735 - 0.075),  # straight in at z = 0.315: deepest at the box's
])                                   # centre plane x = 0, L/2 = 0.1735 m from the x faces
def test_paper_link_1_capsule_clearance_by_hand(paper, joint_1, expected):
    """Link 1 turns about joint 1 on the front face (z = 0.315 m, inside the face's span).

    Its first width (0.15 m, the housing) is not checked; the rest is a capsule of
    radius 0.075 m, so outside the hull its clearance is 0.15 sin(angle to the face)
    - 0.075 m. Link 2 is folded out of the way (its own clearance is larger).
    """
    q = np.array([25.0, 10.0, 0.3, joint_1, 0.0])
    clear = link_clearance(paper, q)
    assert clear.names == ("link_1", "link_2")
    np.testing.assert_allclose(clear.radii, [0.075, 0.05])
    assert clear.values[0] == pytest.approx(expected, abs=1e-12)
    if joint_1 >= 0:
        assert clear.values[0] == pytest.approx(0.15 * np.sin(joint_1) - 0.075, abs=1e-12)
    report = check_collisions(paper, q)
    assert ("link_1" in report.with_vehicle) is (expected < -1e-9)
    assert report.clearance == pytest.approx(min(clear.values))


def test_paper_link_2_capsule_clearance_by_hand(paper):
    """Link 1 straight out, link 2 folded back towards the hull.

    Joint 2 at (L/2 + 0.45, 0.315) in the vehicle frame; joint_2 = pi folds link 2
    (0.5 m) back to x = L/2 - 0.05: its tip 0.05 m inside the front face (0.185 m
    from the bottom face), capsule radius 0.05 m, so its clearance is -0.10 m.
    joint_2 = pi/2 turns it down (z grows): 0.45 m off the face, clearance 0.40 m.
    """
    q = np.array([25.0, 10.0, -0.2, np.pi / 2, np.pi])
    assert link_clearance(paper, q).values[1] == pytest.approx(-0.10, abs=1e-12)
    assert "link_2" in check_collisions(paper, q).with_vehicle
    q[4] = np.pi / 2
    assert link_clearance(paper, q).values[1] == pytest.approx(0.40, abs=1e-12)


def test_spatial_capsule_clearance_by_hand(spatial):
    """The spatial arm straight ahead: the base's housing, then the arm along the x axis."""
    q = spatial.default_configuration().copy()
    q[3:6] = (0.2, -0.1, 0.4)  # any attitude: the clearance is in the vehicle frame
    q[6:] = 0.0
    desc = spatial.description
    clear = link_clearance(spatial, q)
    first = desc.links[[lk.joint is not None for lk in desc.links].index(True)]
    r = 0.5 * first.width
    # the first link starts on the front face (x = 0.5 m, z = 0.2 m, inside the 0.5 m
    # half width) and points straight out: its housing (one width) ends 2r off the face,
    # so its clearance is 2r - r = r
    np.testing.assert_allclose(desc.arm.mount_position, (0.5 * desc.vehicle.length, 0.0, 0.2))
    assert clear.values[0] == pytest.approx(r, abs=1e-12)
    assert clear.minimum == pytest.approx(min(clear.values))
    assert np.all(clear.values > 0)


def test_clearance_along_equals_the_pointwise_minimum(paper, rng):
    qs = np.tile(paper.default_configuration(), (20, 1))
    qs[:, 2:] += rng.uniform(-2.0, 2.0, (20, 3))
    along = clearance_along(paper, qs)
    np.testing.assert_allclose(along, [link_clearance(paper, x).minimum for x in qs],
                               atol=1e-12)
    assert np.any(along < 0) and np.any(along > 0)
