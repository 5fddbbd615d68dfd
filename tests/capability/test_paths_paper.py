"""The --paper reading: statements, LP cross-check, the fitting search, the joint bound."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from hctctrl.capability import capability_along_path, circle_path
from hctctrl.capability.paper_reading import (
    PAPER_READING,
    consistent,
    objective,
    reading_statistics,
    search_paper_reading,
)
from hctctrl.capability.paths import posture, vehicle_circle_path

S = np.array([0.0, -1.0])


@pytest.fixture(scope="module")
def preset_path():
    from hctctrl import models

    hct = models.paper_planar()
    q0 = posture(hct, PAPER_READING["depth"], PAPER_READING["pitch"], PAPER_READING["arm"])
    return hct, vehicle_circle_path(hct, q0, n_points=360)


def test_preset_reproduces_the_papers_three_statements(preset_path):
    """With cables min alpha_M >= 975 N, cable-free max alpha_M <= 65 N, alpha_m within 20 N."""
    hct, path = preset_path
    a = capability_along_path(hct, path.q, S, explain=False)
    b = capability_along_path(hct.without_cables(), path.q, S, explain=False)
    assert not np.isnan(a.alpha_max).any() and not np.isnan(b.alpha_max).any()
    assert a.alpha_max.min() >= 975.0
    assert b.alpha_max.max() <= 65.0
    assert np.abs(a.alpha_min - b.alpha_min).max() <= 20.0
    assert bool(consistent(a.alpha_max.min(), b.alpha_max.max(),
                           np.abs(a.alpha_min - b.alpha_min).max()))


def _lp_max_alpha(system, q, sign):
    """Max (sign = -1) or min (sign = +1) alpha: J_a^T f_a = h + J_e^T alpha s, box on f_a."""
    jat = system.actuation_matrix(q)
    lo, hi = system.actuator_bounds()
    a_eq = np.hstack([jat, -(system.end_effector_jacobian(q).T @ S)[:, None]])
    c = np.zeros(system.n_a + 1)
    c[-1] = sign
    r = linprog(c, A_eq=a_eq, b_eq=system.bias(q), bounds=list(zip(lo, hi)) + [(None, None)],
                method="highs")
    assert r.status == 0, r.message
    return r.x[-1], r.x[:-1]


@pytest.mark.parametrize("index", [0, 45, 180, 272, 300])
def test_alpha_along_preset_path_equals_lp(preset_path, index):
    hct, path = preset_path
    q = path.q[index]
    for system in (hct, hct.without_cables()):
        r = capability_along_path(system, q[None], S)
        top, f_a = _lp_max_alpha(system, q, -1.0)
        bottom, _ = _lp_max_alpha(system, q, 1.0)
        assert r.alpha_max[0] == pytest.approx(top, rel=1e-7, abs=1e-6)
        assert r.alpha_min[0] == pytest.approx(bottom, rel=1e-7, abs=1e-6)
        # the binding limits named at alpha_max are the ones the LP optimum saturates
        lo, hi = system.actuator_bounds()
        for part in r.binding_max[0].split():
            name, side = part.split(":")
            j = system.actuator_names.index(name)
            assert f_a[j] == pytest.approx(hi[j] if side == "max" else lo[j], abs=1e-5)


def test_arm_down_search_finds_the_preset(paper):
    fit = search_paper_reading(paper, arm=PAPER_READING["arm"])
    assert fit.arm == PAPER_READING["arm"]
    assert abs(fit.depth - PAPER_READING["depth"]) <= fit.spacing[0] + 1e-9
    assert abs(fit.pitch - PAPER_READING["pitch"]) <= fit.spacing[1] + 1e-9
    # a grid neighbour is no better than the fit (on the 360-point path)
    here = fit.statistics.objective
    for dd, dp in ((0.1, 0.0), (-0.1, 0.0), (0.0, 0.002), (0.0, -0.002)):
        other = reading_statistics(paper, fit.depth + dd, fit.pitch + dp, fit.arm)
        assert other.objective >= here - 1.0


def test_objective_is_the_stated_sum_of_squares():
    assert objective(np.array(990.0), np.array(60.0), np.array(4.0)) == 100.0 + 9.0 + 16.0
    assert objective(np.array(np.nan), np.array(60.0), np.array(4.0)) == np.inf


def test_min_norm_circle_is_bounded_by_the_joint_torques(paper):
    """Joint 2's row of J_a^T f_a = h + J_e^T alpha s bounds alpha_M far below 980 N."""
    path = circle_path(paper, n_points=72)
    r = capability_along_path(paper, path.q, S, explain=False)
    _, hi = paper.actuator_bounds()
    bounds = []
    for q in path.q:
        v = paper.end_effector_jacobian(q).T @ S
        h = paper.bias(q)
        b = np.inf
        for i, tau in zip((3, 4), hi[paper.joints]):
            if abs(v[i]) > 1e-12:
                b = min(b, (tau - np.sign(v[i]) * h[i]) / abs(v[i]))
        bounds.append(b)
    bounds = np.array(bounds)
    ok = ~np.isnan(r.alpha_max)
    assert np.all(r.alpha_max[ok] <= bounds[ok] + 1e-6)
    assert bounds.min() < 200.0 and np.nanmax(r.alpha_max) < 980.0
