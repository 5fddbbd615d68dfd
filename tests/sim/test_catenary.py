"""The plant's elastic catenary against MoorPy's, and its force on the vehicle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hctctrl import models
from hctctrl.exceptions import ConfigurationError
from hctctrl.sim.plants.catenary import (
    CatenaryCables,
    Rope,
    least_tension_catenary,
    span_catenary,
    winch_catenary,
)

# spans [m], heights of A above B [m], unstretched lengths [m], weights [N/m], EA [N]:
# the paper's cables (24.5 m across, 9.5 m up) from taut to metres of sag, a heavy chain,
# a soft rope, a winch below the attachment
TABLE = [
    (24.5, 9.5, 26.3, 1.11, 1.4e6),
    (24.5, 9.5, 27.0, 1.11, 1.4e6),
    (24.5, 9.5, 30.0, 1.11, 1.4e6),
    (25.5, 9.5, 27.5, 1.11, 1.4e6),
    (10.0, 3.0, 12.0, 50.0, 1e8),
    (10.0, 3.0, 10.6, 5.0, 2e4),
    (30.0, -5.0, 35.0, 2.0, 1e6),
    (5.0, 20.0, 21.0, 1.11, 1.4e6),
]


@pytest.mark.parametrize("span,height,length,weight,ea", TABLE)
def test_catenary_equals_moorpy_tension_and_shape(span, height, length, weight, ea):
    """End tensions, the tension along the rope and its shape to 1e-6 relative."""
    moorpy = pytest.importorskip("moorpy.Catenary")
    ours = span_catenary(span, height, length, weight, ea)
    f_ah, f_av, f_bh, f_bv, info = moorpy.catenary(span, height, length, ea, weight,
                                                    CB=-1e3, Tol=1e-12, MaxIter=500,
                                                    plots=1)
    scale = math.hypot(f_bh, f_bv)
    # MoorPy's end 1 is our B (lower, the vehicle), its end 2 our A (the winch)
    assert ours.horizontal == pytest.approx(f_ah, rel=1e-6)
    assert ours.vertical_b == pytest.approx(f_av, abs=1e-6 * scale)
    assert ours.vertical_a == pytest.approx(-f_bv, rel=1e-6)
    s = np.asarray(info["s"])
    np.testing.assert_allclose(ours.tension(s), info["Te"], rtol=1e-6)
    xz = ours.shape(s)
    np.testing.assert_allclose(xz[:, 0], info["X"], atol=1e-6 * math.hypot(span, height))
    np.testing.assert_allclose(xz[:, 1], info["Z"], atol=1e-6 * math.hypot(span, height))
    np.testing.assert_allclose(ours.shape([length])[0], [span, height], atol=1e-9)


@pytest.mark.parametrize("span,height,length,weight,ea", TABLE)
def test_winch_form_recovers_the_length(span, height, length, weight, ea):
    """Given the tension at A of a span solution, the winch form finds the same rope."""
    ref = span_catenary(span, height, length, weight, ea)
    sol = winch_catenary(span, height, ref.tension_a, weight, ea)
    assert sol.length == pytest.approx(length, rel=1e-9)
    assert sol.horizontal == pytest.approx(ref.horizontal, rel=1e-9)
    assert sol.vertical_b == pytest.approx(ref.vertical_b, abs=1e-9 * ref.tension_a)


def test_a_heavy_rope_pulls_less_and_steeper_than_the_chord():
    """The paper's cable_1 at 50 N: the vehicle gets T_A minus about w h, 20 degrees off."""
    sol = winch_catenary(24.5, 9.5, 50.0, 1.11, 1.4e6)
    # inextensible catenary identity T_A - T_B = w h, up to the stretch (50 N / 1.4e6 N)
    assert sol.tension_a - sol.tension_b == pytest.approx(1.11 * 9.5, rel=1e-4)
    chord = math.degrees(math.atan2(9.5, 24.5))
    at_b = math.degrees(math.atan2(sol.vertical_b, sol.horizontal))
    assert at_b < chord - 15.0  # tens of degrees off the chord (below it: the rope sags)
    taut = winch_catenary(24.5, 9.5, 1000.0, 1.11, 1.4e6)
    assert abs(math.degrees(math.atan2(taut.vertical_b, taut.horizontal)) - chord) < 1.0


def test_below_the_least_tension_no_rope_reaches_and_the_winch_is_braked(paper):
    """20 N (the allocator's minimum) is below the 26.7 N any length of 1.11 N/m rope needs."""
    least = least_tension_catenary(24.5, 9.5, 1.11, 1.4e6)
    assert least.tension_a == pytest.approx(26.73, abs=0.01)
    for length in (least.length * 0.98, least.length * 1.02):  # a minimum over the length
        assert span_catenary(24.5, 9.5, length, 1.11, 1.4e6).tension_a > least.tension_a
    with pytest.raises(ConfigurationError, match="did not converge"):
        winch_catenary(24.5, 9.5, 20.0, 1.11, 1.4e6)
    q = paper.default_configuration()
    cab = CatenaryCables(paper, Rope())
    f = cab.force_at_b(0, q, 20.0)
    assert cab.held_above == [1, 0]
    b = cab._point_b(0, q)
    braked = least_tension_catenary(abs(b[0]), b[1], 1.11, 1.4e6)
    assert np.linalg.norm(f) == pytest.approx(braked.tension_b, rel=1e-9)
    assert braked.tension_a > 20.0


def test_the_winch_holds_the_taut_branch_whatever_the_start():
    """Each tension above the least has a second, hanging solution: never the winch's."""
    least = least_tension_catenary(24.5, 9.5, 1.11, 1.4e6)
    hanging = span_catenary(24.5, 9.5, 1.5 * least.length, 1.11, 1.4e6)
    assert hanging.tension_a > least.tension_a
    sol = winch_catenary(24.5, 9.5, hanging.tension_a, 1.11, 1.4e6, guess=hanging)
    assert sol.length < least.length < hanging.length
    assert sol.tension_a == pytest.approx(hanging.tension_a, rel=1e-9)


def test_weightless_rope_gives_the_straight_columns(paper):
    """With no weight the patched J_a^T equals the controller's (eq. 6)."""
    q = paper.default_configuration()
    jat = paper.actuation_matrix(q).copy()
    straight = jat.copy()
    applied = np.full(paper.n_a, 300.0)
    CatenaryCables(paper, Rope(weight=0.0)).patch(q, applied, jat)
    np.testing.assert_allclose(jat, straight, atol=1e-12)


def test_catenary_columns_are_the_rope_force_at_b(paper):
    """The patched column times T is G^T F_B; its moment is r_B x F_B about the origin."""
    q = paper.default_configuration().copy()
    q[2] = 0.2
    jat = paper.actuation_matrix(q).copy()
    applied = np.zeros(paper.n_a)
    cols = np.arange(paper.n_a)[paper.cables]
    applied[cols] = (50.0, 600.0)
    cab = CatenaryCables(paper, Rope())
    cab.patch(q, applied, jat)
    for j, col in enumerate(cols):
        f = cab.force_at_b(j, q, applied[col])
        np.testing.assert_allclose(jat[:2, col] * applied[col], f, rtol=1e-12)
        # the moment by finite differences of the virtual work F . p_B(theta)
        eps = 1e-7
        qp, qm = q.copy(), q.copy()
        qp[2] += eps
        qm[2] -= eps
        moment = f @ (cab._point_b(j, qp) - cab._point_b(j, qm)) / (2 * eps)
        assert jat[2, col] * applied[col] == pytest.approx(moment, rel=1e-6)
    # at 50 N the vehicle gets about 50 - w h N (h the height of A above B at this q)
    b = cab._point_b(0, q)
    assert np.linalg.norm(cab.force_b[0]) == pytest.approx(50.0 - 1.11 * b[1], rel=1e-4)


def test_rope_and_system_are_checked(spatial):
    with pytest.raises(ConfigurationError, match="weight"):
        Rope(weight=-1.0)
    with pytest.raises(ConfigurationError, match="planar"):
        CatenaryCables(spatial, Rope())
    assert models.paper_planar().n_c == 2


def test_catenary_plant_pulls_with_the_rope(paper):
    """The plant's acceleration differs from the straight one by M^-1 (J_cat - J) f_applied."""
    from hctctrl.sim.config import SimConfig
    from hctctrl.sim.loop import build
    from hctctrl.sim.plants.lightweight import LightweightPlant

    loop = build(paper, SimConfig(duration=0.05, cable_model="catenary"))
    assert isinstance(loop.plant, LightweightPlant)
    assert isinstance(loop.plant.cables, CatenaryCables)
    straight = build(paper, SimConfig(duration=0.05)).plant
    assert straight.cables is None
    q = paper.default_configuration()
    applied = np.zeros(paper.n_a)
    applied[paper.cables] = (50.0, 400.0)
    acc = []
    for plant in (loop.plant, straight):
        plant.reset(q)
        plant.f_applied = applied
        acc.append(plant._acc(plant.q, plant.qd))
    jat = paper.actuation_matrix(q).copy()
    cat = jat.copy()
    CatenaryCables(paper, Rope()).patch(q, applied, cat)
    expected = np.linalg.solve(paper.mass_matrix(q), (cat - jat) @ applied)
    np.testing.assert_allclose(acc[0] - acc[1], expected, atol=1e-9)
    assert np.linalg.norm(expected) > 1e-3
    result = loop.run()
    assert result.summary["loop"]["path"] == "reference"  # the compiled ticks: straight cables
    assert "catenaries" in result.summary["loop"]["reason"]
    assert result.summary["models"]["cables"] == "catenary"
    assert result.summary["status"] == "completed"


def test_mujoco_refuses_the_catenary(paper):
    from hctctrl.sim.config import SimConfig
    from hctctrl.sim.loop import build

    with pytest.raises(ConfigurationError, match="MuJoCo's cables are straight"):
        build(paper, SimConfig(duration=0.05, plant="mujoco", cable_model="catenary"))
    with pytest.raises(ConfigurationError, match="cable_model"):
        SimConfig(cable_model="sagging")
