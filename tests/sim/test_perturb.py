"""A specific plant error (``SimConfig.perturb``, ``--perturb``): the truth only, by its factors."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from hctctrl.cli._systems import PERTURB_NAMES
from hctctrl.exceptions import ConfigurationError
from hctctrl.model.dynamics import default_added_mass
from hctctrl.models import paper_planar
from hctctrl.sim.actuators.real import Gained
from hctctrl.sim.config import SimConfig
from hctctrl.sim.loop import build
from hctctrl.sim.truth import (
    PERTURBATIONS,
    nominal_truth,
    parse_perturbations,
    perturbed_truth,
    scaled_truth,
    truth_rng,
)


def test_the_help_names_are_the_truths():
    assert PERTURB_NAMES == tuple(PERTURBATIONS)


def test_the_truth_parameter_is_the_nominal_times_the_factor_and_the_controller_keeps_it():
    system = paper_planar()
    desc = system.description
    perturb = (("vehicle.volume", 0.96), ("vehicle.mass", 1.02), ("thruster_gain", 0.9),
               ("cable.stiffness", 0.5), ("links.mass", 1.1))
    loop = build(system, SimConfig(perturb=perturb))
    true = loop.truth.system.description
    assert true.vehicle.volume == pytest.approx(0.96 * desc.vehicle.volume, rel=1e-15)
    assert true.vehicle.mass == pytest.approx(1.02 * desc.vehicle.mass, rel=1e-15)
    for lk, lk0 in zip(true.links, desc.links):
        assert lk.mass == pytest.approx(1.1 * lk0.mass, rel=1e-15)
        assert lk.volume == lk0.volume
    for c, c0 in zip(true.cables, desc.cables):
        assert c.winch.axial_stiffness == pytest.approx(0.5 * c0.winch.axial_stiffness)
    np.testing.assert_array_equal(loop.truth.thruster_gain, np.full(system.n_t, 0.9))
    assert any(isinstance(m, Gained) for _, m in loop.actuators.parts)
    # the added mass stays the nominal geometry's (only the volume was asked for)
    added = default_added_mass(desc.vehicle, desc.environment.water_density, True)
    np.testing.assert_allclose(true.vehicle.added_mass, added, rtol=1e-15)
    # the controller, the filter's and the allocator's system: the nominal one, unchanged
    assert loop.system is system
    assert loop.system.description.vehicle.volume == desc.vehicle.volume
    assert loop.truth.summary()["perturb"] == dict(perturb)
    assert loop.truth.summary()["kind"] == "nominal"


def test_with_the_perturbed_truth_the_factors_multiply_the_draw():
    system = paper_planar()
    cfg = SimConfig(truth="perturbed", perturb=(("vehicle.volume", 0.96),))
    drawn = perturbed_truth(system, cfg.dispersion, truth_rng(cfg.seed))
    loop = build(system, cfg)
    got = loop.truth.system.description.vehicle
    assert got.volume == pytest.approx(0.96 * drawn.system.description.vehicle.volume)
    assert got.mass == drawn.system.description.vehicle.mass
    np.testing.assert_array_equal(loop.truth.thruster_gain, drawn.thruster_gain)
    assert loop.truth.kind == "perturbed" and loop.truth.parameters == drawn.parameters


def test_no_factor_is_the_truth_itself():
    truth = nominal_truth(paper_planar())
    assert scaled_truth(truth, ()) is truth


def test_a_low_volume_changes_the_cable_free_run():
    system = paper_planar().without_cables()
    cfg = SimConfig(duration=2.0, contact=dataclasses.replace(SimConfig().contact, force=150.0))
    base = build(system, cfg).run()
    low = build(system, dataclasses.replace(cfg, perturb=(("vehicle.volume", 0.96),))).run()
    assert base.log["q"].shape == low.log["q"].shape
    # 4 % of the buoyancy (about 40 N less) pulls the vehicle down: a different trajectory
    assert np.max(np.abs(base.log["q"] - low.log["q"])) > 1e-4
    assert low.summary["truth"]["perturb"] == {"vehicle.volume": 0.96}
    assert base.summary["truth"]["perturb"] == {}


@pytest.mark.parametrize(("perturb", "message"), [
    ((("vehicle.volume", float("nan")),), r"SimConfig.perturb vehicle.volume=nan: the factor "
                                          r"must be a finite number > 0"),
    ((("vehicle.volume", 0.0),), r"vehicle.volume=0: the factor must be a finite number > 0"),
    ((("vehicle.volume", -1.0),), r"vehicle.volume=-1: the factor must"),
    ((("vehicle.colour", 1.0),), r"no parameter 'vehicle.colour'; use one of vehicle.volume, "),
    ((("vehicle.mass", 1.0), ("vehicle.mass", 1.1)), r"vehicle.mass: given twice"),
    (("vehicle.mass",), r"give \(NAME, FACTOR\) pairs"),
])
def test_config_refuses_bad_factors(perturb, message):
    with pytest.raises(ConfigurationError, match=message):
        SimConfig(perturb=perturb)


@pytest.mark.parametrize(("texts", "message"), [
    (["x"], r"--perturb 'x': write NAME=FACTOR, e.g. vehicle.volume=0.96 \(NAME one of "
            r"vehicle.volume, "),
    (["=2"], r"--perturb '=2': write NAME=FACTOR"),
    (["vehicle.volume=a"], r"--perturb 'vehicle.volume=a': FACTOR must be a number"),
    (["vehicle.volume=inf"], r"--perturb vehicle.volume=inf: the factor must be a finite"),
])
def test_parse_refuses_malformed_text(texts, message):
    with pytest.raises(ConfigurationError, match=message):
        parse_perturbations(texts)


def test_parse():
    assert parse_perturbations(["vehicle.volume=0.96", " thruster_gain = 0.9"]) == (
        ("vehicle.volume", 0.96), ("thruster_gain", 0.9))


def test_simulate_records_the_factors_in_the_summary(tmp_path, capsys):
    from hctctrl.cli import main

    out = tmp_path / "o"
    assert main(["simulate", "--no-cables", "--force", "150", "--duration", "0.3", "--out",
                 str(out), "--perturb", "vehicle.volume=0.96", "--no-progress",
                 "--no-figures"]) == 0
    truth = json.loads((out / "summary.json").read_text())["cable_free"]["truth"]
    assert truth["kind"] == "nominal" and truth["perturb"] == {"vehicle.volume": 0.96}
