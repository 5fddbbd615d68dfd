"""Force sets (paper Sections III-IV) against linear programs, vertex enumeration and by hand."""

from __future__ import annotations

import itertools
from math import comb

import numpy as np
import pytest
from random_systems import random_q
from scipy.optimize import linprog

from hctctrl import CapabilityError
from hctctrl.capability import (
    HPolytope,
    capability_along_path,
    check_force,
    circle_path,
    end_effector_force_set,
    generalized_force_set,
    hyperplane_shifting,
)


def lp_ray_range(jat, lo, hi, je, h, s):
    """Alpha range by LP over (f_a, alpha): J_a^T f_a - alpha J_e^T s = h, box on f_a."""
    n, m = jat.shape
    a_eq = np.hstack([jat, -(je.T @ s)[:, None]])
    bounds = [(lo[j], hi[j]) for j in range(m)] + [(None, None)]
    out = []
    for sign in (1.0, -1.0):  # minimise alpha, then maximise
        c = np.zeros(m + 1)
        c[-1] = sign
        r = linprog(c, A_eq=a_eq, b_eq=h, bounds=bounds, method="highs")
        if r.status == 2:
            return (np.nan, np.nan)
        if r.status == 3:
            out.append(-sign * np.inf)
            continue
        assert r.status == 0, r.message
        out.append(r.x[-1])
    return tuple(out)


def lp_contains(jat, lo, hi, y):
    r = linprog(np.zeros(jat.shape[1]), A_eq=jat, b_eq=y,
                bounds=list(zip(lo, hi)), method="highs")
    return r.status == 0


def _close(a, b, rel=1e-6):
    if np.isnan(a) or np.isnan(b):
        return np.isnan(a) and np.isnan(b)
    if np.isinf(a) or np.isinf(b):
        return a == b
    return abs(a - b) <= rel * max(1.0, abs(a), abs(b))


def test_ray_range_equals_lp_on_random_problems(rng):
    """Hundreds of random (J_a^T, bounds, J_e, h, s): eq. (18) on F_e equals the LP."""
    empty = 0
    for trial in range(300):
        n = int(rng.integers(2, 6))
        m = int(rng.integers(n + 1, n + 5))
        ne = int(rng.integers(1, n + 1))
        jat = rng.standard_normal((n, m))
        lo = -rng.uniform(0.1, 2.0, m)
        hi = rng.uniform(0.1, 2.0, m)
        if trial % 3 == 0:  # cable-like: strictly positive lower bounds
            k = int(rng.integers(1, m))
            lo[:k] = rng.uniform(0.0, 0.5, k)
            hi[:k] = lo[:k] + rng.uniform(0.5, 3.0, k)
        je = rng.standard_normal((ne, n))
        h = rng.standard_normal(n) * (3.0 if trial % 4 == 0 else 0.5)  # some miss the set
        s = rng.standard_normal(ne)
        s /= np.linalg.norm(s)
        fe = hyperplane_shifting(jat, lo, hi).pull_back(je.T, h)
        ours = fe.ray_range(s)
        ref = lp_ray_range(jat, lo, hi, je, h, s)
        empty += np.isnan(ref[0])
        assert _close(ours[0], ref[0]) and _close(ours[1], ref[1]), (trial, ours, ref)
    assert empty >= 10  # the empty case is exercised


@pytest.mark.parametrize("cables", [True, False])
def test_ray_range_equals_lp_on_paper_system(cables, paper, paper_free, rng):
    system = paper if cables else paper_free
    lo, hi = system.actuator_bounds()
    for _ in range(60):
        q = random_q(system, rng)
        s = rng.standard_normal(2)
        s /= np.linalg.norm(s)
        ours = end_effector_force_set(system, q).ray_range(s)
        ref = lp_ray_range(system.actuation_matrix(q), lo, hi, system.end_effector_jacobian(q),
                           system.bias(q), s)
        assert _close(ours[0], ref[0]) and _close(ours[1], ref[1])


def test_spatial_ray_range_equals_lp(spatial, rng):
    lo, hi = spatial.actuator_bounds()
    for _ in range(10):
        q = random_q(spatial, rng)
        s = rng.standard_normal(3)
        s /= np.linalg.norm(s)
        ours = end_effector_force_set(spatial, q).ray_range(s)
        ref = lp_ray_range(spatial.actuation_matrix(q), lo, hi,
                           spatial.end_effector_jacobian(q), spatial.bias(q), s)
        assert _close(ours[0], ref[0]) and _close(ours[1], ref[1])


@pytest.mark.parametrize("which", ["spatial_example", "random"])
def test_spatial_ray_range_in_motion_equals_lp(which, spatial, rng):
    """F_e of a moving spatial system (qd, qdd != 0) along random directions equals the LP.

    The LP's right side is assembled from the separate terms ``M qdd + C qd + D + Q``
    (``C qd`` with the added mass on the relative velocity); the force sets
    really move with the velocity (a set at rest would fail the LP).
    """
    from random_systems import random_spatial_system

    system = spatial if which == "spatial_example" else random_spatial_system(4)
    lo, hi = system.actuator_bounds()
    moved = nonempty = 0
    for _ in range(12):
        q = system.default_configuration() + 0.05 * rng.standard_normal(system.n_q)
        qd = 0.1 * rng.standard_normal(system.n_q)
        qdd = 0.01 * rng.standard_normal(system.n_q)
        mm, cqd, dd, qq = system.dynamics_terms(q, qd)
        h = mm @ qdd + cqd + dd + qq
        jat, je = system.actuation_matrix(q), system.end_effector_jacobian(q)
        s = rng.standard_normal(3) + np.array([0.0, 0.0, -1.0])  # mostly up: lines hit F_e
        s /= np.linalg.norm(s)
        ours = end_effector_force_set(system, q, qd, qdd).ray_range(s)
        ref = lp_ray_range(jat, lo, hi, je, h, s)
        assert _close(ours[0], ref[0]) and _close(ours[1], ref[1]), (ours, ref)
        rest = end_effector_force_set(system, q).ray_range(s)
        moved += not (_close(rest[0], ref[0]) and _close(rest[1], ref[1]))
        if not np.isnan(ref[0]):
            nonempty += 1
            assert check_force(system, q, 0.5 * (ref[0] + ref[1]) * s, qd, qdd).feasible
    assert moved >= 4 and nonempty >= 4, (moved, nonempty)


def test_contains_agrees_with_lp_feasibility(paper, rng):
    lo, hi = paper.actuator_bounds()
    inside = 0
    for _ in range(200):
        q = random_q(paper, rng)
        jat = paper.actuation_matrix(q)
        y = jat @ rng.uniform(lo, hi) + rng.standard_normal(5) * rng.choice([0.0, 30.0, 300.0])
        ours = generalized_force_set(paper, q).contains(y)
        inside += ours
        assert ours == lp_contains(jat, lo, hi, y)
    assert 20 < inside < 190


@pytest.mark.parametrize("n,m", [(2, 5), (3, 6), (4, 7), (5, 8)])
def test_generic_zonotope_facets_and_support_function(n, m, rng):
    """2 C(m, n-1) facets; each offset is the support value from vertex enumeration."""
    a = rng.standard_normal((n, m))
    lo, hi = -rng.uniform(0.5, 2, m), rng.uniform(0.5, 2, m)
    p = hyperplane_shifting(a, lo, hi)
    assert p.n_facets == 2 * comb(m, n - 1)
    assert np.allclose(np.linalg.norm(p.normals, axis=1), 1.0)
    corners = np.array(list(itertools.product(*zip(lo, hi))))  # all 2^m box vertices
    support = np.max(p.normals @ a @ corners.T, axis=1)
    assert np.allclose(p.offsets, support, rtol=1e-12, atol=1e-12)


def test_hand_derived_2r_arm():
    """Planar 2R arm, l1 = l2 = 1, q = (0, 90 deg): J = [[-1, -1], [1, 0]].

    tau = J^T f. Along s = (0, 1): tau = (alpha, 0), so alpha in [-tau1, tau1].
    Along s = (1, 0): tau = (-alpha, -alpha), so |alpha| <= min(tau1, tau2).
    """
    j = np.array([[-1.0, -1.0], [1.0, 0.0]])
    tau = np.array([30.0, 12.0])
    fq = hyperplane_shifting(np.eye(2), -tau, tau)
    assert fq.n_facets == 4
    fe = fq.pull_back(j.T)
    assert fe.ray_range([0.0, 1.0]) == pytest.approx((-30.0, 30.0))
    assert fe.ray_range([1.0, 0.0]) == pytest.approx((-12.0, 12.0))
    # with gravity on joint 1 (h = (6, 0)): alpha + 6 in [-30, 30] along s = (0, 1)
    assert fq.pull_back(j.T, [6.0, 0.0]).ray_range([0.0, 1.0]) == pytest.approx((-36.0, 24.0))
    verts = fe.vertices()
    assert verts.shape == (4, 2)


def test_hand_derived_two_cable_point():
    """A point held by two cables at +-45 deg (tension 0..100 N) and a +-10 N thruster along x."""
    u1 = np.array([-1.0, -1.0]) / np.sqrt(2)
    u2 = np.array([1.0, -1.0]) / np.sqrt(2)
    a = np.column_stack([u1, u2, [1.0, 0.0]])
    f = hyperplane_shifting(a, [0, 0, -10], [100, 100, 10])
    # straight up (-z): both cables at 100 N -> 100 sqrt(2); the thruster cannot help
    assert f.ray_range([0.0, -1.0]) == pytest.approx((0.0, 100.0 * np.sqrt(2)))
    # downwards only nothing: cables cannot push
    assert f.ray_range([0.0, 1.0]) == pytest.approx((-100.0 * np.sqrt(2), 0.0))


def test_ray_range_flat_rows_and_unbounded():
    p = HPolytope([[1.0, 0.0]], [1.0])
    assert p.ray_range([0.0, 1.0]) == (-np.inf, np.inf)
    assert p.ray_range([1.0, 0.0]) == (-np.inf, 1.0)
    lo, hi = p.ray_range([0.0, 1.0], origin=[2.0, 0.0])
    assert np.isnan(lo) and np.isnan(hi)


def test_margin_is_signed_distance():
    box = hyperplane_shifting(np.eye(2), [-1, -2], [1, 2])
    assert box.margin([0.0, 0.0]) == pytest.approx(1.0)
    assert box.margin([0.5, 1.9]) == pytest.approx(0.1)
    assert box.margin([3.0, 0.0]) == pytest.approx(-2.0)


def test_degenerate_inputs():
    with pytest.raises(CapabilityError, match=r"lower\[1\] = 2.0 is above upper\[1\] = 1.0"):
        hyperplane_shifting(np.eye(2), [0, 2], [1, 1])
    with pytest.raises(CapabilityError, match=r"is flat: its generators span rank 1 < n = 2"):
        hyperplane_shifting([[1.0, 2.0], [2.0, 4.0]], [-1, -1], [1, 1])
    with pytest.raises(CapabilityError, match=r"rank 1 < n = 2"):
        hyperplane_shifting(np.eye(2), [-1, 0], [1, 0])  # lower == upper: no generator
    # zero and parallel columns are fine when the rest spans
    a = np.array([[1.0, 0.0, 0.0, 2.0], [0.0, 1.0, 0.0, 0.0]])
    p = hyperplane_shifting(a, -np.ones(4), np.ones(4))
    assert p.n_facets == 4
    assert p.ray_range([1.0, 0.0]) == pytest.approx((-3.0, 3.0))


def test_hpolytope_input_errors():
    with pytest.raises(CapabilityError, match=r"offsets must have length 2"):
        HPolytope(np.eye(2), [1.0])
    with pytest.raises(CapabilityError, match=r"x = .* NaN"):
        HPolytope(np.eye(2), [1.0, 1.0]).contains([np.nan, 0])


def test_check_force_and_violations(paper):
    path = circle_path(paper, n_points=72)
    cap = capability_along_path(paper, path.q, [0.0, -1.0])
    i = int(np.nanargmax(cap.alpha_max))
    ok = check_force(paper, path.q[i], [0.0, -0.5 * cap.alpha_max[i]])
    assert ok.feasible and ok.margin > 0 and ok.violated.size == 0
    bad = check_force(paper, path.q[i], [0.0, -1.01 * cap.alpha_max[i]])
    assert not bad.feasible and bad.margin < 0 and np.all(bad.violation > 0)


def test_circle_path_stays_on_circle(paper):
    path = circle_path(paper, n_points=90)
    err = np.linalg.norm(np.array([paper.end_effector_position(q) for q in path.q]) - path.x_e,
                         axis=1)
    assert np.max(err) <= 1e-6
    assert np.allclose(np.linalg.norm(path.x_e - path.centre, axis=1), 1.0)


def test_first_points_of_a_circle_path_are_the_laps_first_points(paper):
    """``first=k``: the arc of the lap's k first points, bit for bit, not a coarser lap."""
    lap = circle_path(paper, n_points=72)
    arc = circle_path(paper, n_points=72, first=9)
    assert arc.q.shape == (9, paper.n_q)
    assert np.array_equal(arc.q, lap.q[:9]) and np.array_equal(arc.x_e, lap.x_e[:9])
    assert np.array_equal(arc.angle, lap.angle[:9])
    for bad in (0, 73):
        with pytest.raises(CapabilityError, match=rf"first = {bad} "):
            circle_path(paper, n_points=72, first=bad)


def test_circle_path_is_minimum_norm(paper):
    """Each step's dq has no component in the null space of J_e (min-norm solution)."""
    path = circle_path(paper, n_points=360)
    for i in range(1, 50):
        dq = path.q[i] - path.q[i - 1]
        je = paper.end_effector_jacobian(path.q[i - 1])
        null = np.eye(5) - np.linalg.pinv(je) @ je
        assert np.linalg.norm(null @ dq) <= 0.05 * np.linalg.norm(dq)


def test_binding_limits_are_named(paper):
    path = circle_path(paper, n_points=12)
    cap = capability_along_path(paper, path.q, [0.0, -1.0])
    for b, a in zip(cap.binding_max, cap.alpha_max):
        if np.isfinite(a):
            assert all(part.split(":")[0] in paper.actuator_names for part in b.split())
        else:
            assert b == "infeasible"


def test_section_polygon_support_equals_lp(spatial, rng):
    """Sections of a spatial F_e: the polygon's support function equals the LP over F_e ∩ plane.

    Also: every vertex lies in F_e, and a plane beyond the set gives no polygon.
    """
    from hctctrl.capability.sections import section_polygon

    fe = end_effector_force_set(spatial, spatial.default_configuration())
    cases = [(np.zeros(3), np.eye(3)[0], -np.eye(3)[2]),
             (np.array([0.0, 0.0, -5.0]), np.eye(3)[0], np.eye(3)[1])]
    for origin, u, v in cases:
        pts = section_polygon(fe, origin, u, v)
        assert len(pts) >= 3
        world = origin + pts[:, :1] * u + pts[:, 1:] * v
        assert np.all(fe.normals @ world.T <= fe.offsets[:, None] + 1e-6)
        a_ub = np.stack([fe.normals @ u, fe.normals @ v], axis=1)
        b_ub = fe.offsets - fe.normals @ origin
        for _ in range(12):
            d = rng.standard_normal(2)
            r = linprog(-d, A_ub=a_ub, b_ub=b_ub, bounds=[(None, None)] * 2, method="highs")
            assert r.status == 0
            assert np.max(pts @ d) == pytest.approx(-r.fun, rel=1e-6, abs=1e-6)
    far = section_polygon(fe, np.array([0.0, 0.0, -1e5]), np.eye(3)[0], np.eye(3)[1])
    assert far.shape == (0, 2)


def test_circle_path_in_the_horizontal_plane(spatial):
    """plane=(0, 1): the tip follows the x-y circle at the start's height (spatial task)."""
    path = circle_path(spatial, radius=0.5, n_points=24, plane=(0, 1))
    tips = np.stack([spatial.end_effector_position(q) for q in path.q])
    start = spatial.end_effector_position(spatial.default_configuration())
    assert np.allclose(tips[:, 2], start[2], atol=1e-8)
    assert np.allclose(np.hypot(*(tips[:, :2] - path.centre).T), 0.5, atol=1e-8)
    with pytest.raises(CapabilityError, match=r"plane = \(0, 0\) must be two different"):
        circle_path(spatial, plane=(0, 0))
