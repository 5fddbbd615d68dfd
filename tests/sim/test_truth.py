"""Truth versus nominal: documented dispersions, reproducible draws, the nominal model untouched."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hctctrl.sim.truth import Dispersion, SlowCurrent, nominal_truth, perturbed_truth


def _zero() -> Dispersion:
    names = ("volume", "mass", "com", "cob", "added_mass", "drag", "anchor", "thruster_gain",
             "current_offset", "current_offset_vertical", "current_swing", "current_turn_deg")
    return dataclasses.replace(Dispersion(), **{n: 0.0 for n in names})


def test_zero_dispersion_reproduces_the_nominal_model(paper, rng):
    truth = perturbed_truth(paper, _zero(), np.random.default_rng(1))
    q = paper.default_configuration()
    qd = rng.standard_normal(paper.n_q)
    assert np.allclose(truth.system.mass_matrix(q), paper.mass_matrix(q))
    assert np.allclose(truth.system.bias(q, qd, qd), paper.bias(q, qd, qd))
    assert np.allclose(truth.system.actuation_matrix(q), paper.actuation_matrix(q))
    assert np.allclose(truth.thruster_gain, 1.0)
    assert not truth.current.varies


def test_draw_is_reproducible_and_leaves_the_nominal_system_alone(paper):
    before = paper.bias(paper.default_configuration())
    a = perturbed_truth(paper, Dispersion(), np.random.default_rng(7))
    b = perturbed_truth(paper, Dispersion(), np.random.default_rng(7))
    c = perturbed_truth(paper, Dispersion(), np.random.default_rng(8))
    assert a.parameters == b.parameters and a.parameters != c.parameters
    assert np.array_equal(paper.bias(paper.default_configuration()), before)
    assert a.system.description.vehicle.volume != paper.description.vehicle.volume
    assert a.summary()["kind"] == "perturbed" and "vehicle.volume" in a.summary()["parameters"]


def test_dispersions_have_the_documented_spread(paper):
    """200 draws: the sample standard deviations match the table, and nothing exceeds 3 sigma."""
    disp = Dispersion()
    draws = [perturbed_truth(paper, disp, np.random.default_rng(s)) for s in range(200)]
    d = paper.description
    vol = np.array([t.system.description.vehicle.volume for t in draws]) / d.vehicle.volume - 1
    com = np.array([t.system.description.vehicle.com[0] for t in draws]) - d.vehicle.com[0]
    anchor = np.array([t.system.description.cables[0].anchor[0] for t in draws])
    gain = np.array([t.thruster_gain[2] for t in draws]) - 1
    drag = np.array([t.system.description.arm.links[1].damping[1] for t in draws])
    drag = drag / d.arm.links[1].damping[1] - 1
    for x, sigma in ((vol, disp.volume), (com, disp.com), (anchor, disp.anchor),
                     (gain, disp.thruster_gain), (drag, disp.drag)):
        assert np.std(x) == pytest.approx(sigma, rel=0.15)
        assert np.max(np.abs(x)) <= disp.clip * sigma + 1e-12
    cur = np.array([t.current.mean for t in draws]) - np.array(d.environment.current)
    assert np.std(cur[:, 0]) == pytest.approx(disp.current_offset, rel=0.15)
    assert np.std(cur[:, 1]) == pytest.approx(disp.current_offset_vertical, rel=0.15)


def test_slow_current_varies_in_magnitude_and_heading():
    cur = SlowCurrent((0.3, 0.01), swing=0.2, swing_period=100.0, turn=math.radians(40),
                      turn_period=200.0, turn_phase=0.5)
    t = np.linspace(0, 400, 4001)
    v = np.array([cur.at(x) for x in t])
    assert v[:, 0].max() <= 0.36 + 1e-12
    assert v[:, 0].min() >= 0.24 * math.cos(math.radians(40)) - 1e-12
    assert v[:, 0].max() - v[:, 0].min() > 0.05
    assert np.all(v[:, 1] == 0.01)  # the vertical part does not swing
    assert np.max(np.abs(np.diff(v[:, 0]))) < 2e-3  # slowly: under 2 mm/s per 0.1 s


def test_nominal_truth_is_the_model(paper):
    truth = nominal_truth(paper)
    assert truth.system is paper and truth.kind == "nominal"
    assert truth.current.at(12.0) == tuple(paper.description.environment.current)


def test_cable_free_draw_shares_everything_but_the_cables(paper):
    """Same seed: the HCT truth and its cable-free truth have the same bodies, gains, current."""
    from hctctrl.sim.truth import truth_rng

    a = perturbed_truth(paper, Dispersion(), truth_rng(3))
    b = perturbed_truth(paper.without_cables(), Dispersion(), truth_rng(3))
    shared = {k: v for k, v in a.parameters.items() if not k.startswith("cable")}
    assert shared == b.parameters
    assert np.array_equal(a.thruster_gain, b.thruster_gain) and a.current == b.current
