"""The posture search respects the body and the hover condition."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl import models
from hctctrl.sim.task import TaskParams, capable_posture, search_posture

# the statically feasible configuration the documentation names
HOVERING_Q = np.array([25.0, 10.0, -0.175, 0.25, 0.0])


def _hover_lp(system, q):
    """Independent check: an LP (scipy) for f_a in bounds with J_a^T f_a = h(q), f_e = 0."""
    optimize = pytest.importorskip("scipy.optimize")
    lo, hi = system.actuator_bounds()
    res = optimize.linprog(np.zeros(system.n_a), A_eq=system.actuation_matrix(q),
                           b_eq=system.bias(q), bounds=list(zip(lo, hi)), method="highs")
    return res.status == 0


def _sampled_points_inside_vehicle(system, q, samples=21):
    """Sample points of the jointed links strictly inside the vehicle box (the audit's check)."""
    d = system.description
    starts, ends = system.body_frames(q)
    c, s = np.cos(q[2]), np.sin(q[2])
    rot_t = np.array([[c, -s], [s, c]])
    half = 0.5 * np.array([d.vehicle.length, d.vehicle.width])
    inside, jointed = 0, False
    for k, link in enumerate(d.arm.links):
        jointed = jointed or link.joint is not None
        if not jointed:
            continue
        for t in np.linspace(0, 1, samples):
            p = rot_t @ (starts[k + 1] + t * (ends[k + 1] - starts[k + 1]) - q[:2])
            inside += bool(np.all(np.abs(p) < half - 1e-9))
    return inside


@pytest.fixture(scope="module")
def searches():
    out = {}
    for label, system in (("hct", models.paper_planar()),
                          ("free", models.paper_planar().without_cables())):
        for force in (0.0, 150.0, 400.0):
            out[label, force] = (system, search_posture(
                system, system.default_configuration().copy(), force, TaskParams(), steps=7))
    return out


def test_search_never_puts_a_link_inside_the_vehicle(searches):
    for (_, _), (system, found) in searches.items():
        assert found.collision_free
        assert _sampled_points_inside_vehicle(system, found.q) == 0
        assert found.rejected_collision > 0  # the check did reject grid points


def test_every_returned_posture_hovers(searches):
    for (_, _), (system, found) in searches.items():
        assert found.hovers and found.status in ("capable", "hover_only")
        assert _hover_lp(system, found.q)
        assert found.rejected_hover > 0


def test_search_prefers_postures_that_hold_the_force(searches):
    system, found = searches["hct", 150.0]
    assert found.status == "capable" and found.alpha_min <= 150.0 <= found.alpha_max
    # 400 N is beyond the cable-free system on this grid: it says so
    _, free = searches["free", 400.0]
    assert free.status == "hover_only" and free.alpha_max < 400.0


def test_capable_posture_returns_the_search_result(searches):
    system, found = searches["hct", 150.0]
    q, alpha = capable_posture(system, system.default_configuration().copy(), 150.0,
                               TaskParams(), steps=7)
    assert np.array_equal(q, found.q) and alpha == found.alpha_max


@pytest.mark.parametrize("cables", [True, False])
def test_default_configuration_cannot_hover_as_the_readme_says(cables):
    """Documented: default_configuration() is not statically feasible; HOVERING_Q is."""
    system = models.paper_planar() if cables else models.paper_planar().without_cables()
    assert not _hover_lp(system, system.default_configuration())
    assert _hover_lp(system, HOVERING_Q)


def test_a_stronger_posture_that_cannot_hover_loses():
    """Pitch within 0.1 rad: the strongest posture cannot hover; the search must not take it.

    The largest alpha_M on that grid (about 236 N) has alpha_min > 0; the best
    hovering one has about 200 N.
    """
    system = models.paper_planar()
    params = TaskParams(pitch_limit=0.1)
    found = search_posture(system, system.default_configuration().copy(), 150.0, params, steps=7)
    assert found.hovers and _hover_lp(system, found.q)
    assert found.alpha_min <= 0.0 <= found.alpha_max
    assert found.alpha_max < 230.0


def test_no_hovering_posture_is_reported():
    """Level vehicle only (pitch_limit = 0): nothing hovers, and the result says so."""
    system = models.paper_planar()
    found = search_posture(system, system.default_configuration().copy(), 150.0,
                           TaskParams(pitch_limit=0.0), steps=7)
    assert not found.hovers and found.status == "none"
    assert not _hover_lp(system, found.q)


def test_capable_posture_is_searched_once_per_inputs_and_answers_a_copy(monkeypatch):
    """A second call with equal inputs reuses the search and answers a copy.

    A new system from the same description hits; the answer is the search's,
    and changing it does not change the next answer.
    """
    from hctctrl.sim import task

    monkeypatch.setattr(task, "_POSTURES", {})
    calls = []
    search = task.search_posture
    monkeypatch.setattr(task, "search_posture", lambda *a, **k: calls.append(1) or search(*a, **k))
    params = TaskParams()
    system = models.paper_planar()
    q_start = system.default_configuration()
    q1, a1 = capable_posture(system, q_start, 150.0, params)
    found = search(system, q_start, 150.0, params)
    np.testing.assert_array_equal(q1, found.q)
    assert a1 == found.alpha_max
    q1[:] = 0.0
    q2, a2 = capable_posture(models.paper_planar(), q_start.copy(), 150.0, params)
    np.testing.assert_array_equal(q2, found.q)
    assert a2 == a1 and len(calls) == 1
    capable_posture(system, q_start, 120.0, params)  # another force: searched again
    capable_posture(system.without_cables(), q_start, 150.0, params)  # another system
    assert len(calls) == 3
