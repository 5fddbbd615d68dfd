"""System descriptions: validation messages and TOML round trips."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hctctrl import ModelError, load_system, models
from hctctrl.model.description import Cable, Joint, Link, SystemDescription, Thruster
from hctctrl.model.system import HCTSystem
from hctctrl.model.toml_io import description_to_toml, read_description


def test_model_error_is_value_error():
    assert issubclass(ModelError, ValueError)


def test_non_finite_number():
    with pytest.raises(ModelError, match=r"thruster 't'.f_max = inf is not finite"):
        Thruster("t", (0, 0), (1, 0), -1, float("inf"))


def test_lower_above_upper():
    with pytest.raises(ModelError, match=r"thruster 't'.f_min/f_max: lower bound 80.0 is above"):
        Thruster("t", (0, 0), (1, 0), 80, 75)
    with pytest.raises(ModelError, match=r"joint 'j'.torque_min/torque_max"):
        Joint("j", 5, -5)


def test_negative_cable_tension():
    with pytest.raises(ModelError, match=r"cable 'c'.f_min = -1.0 N is negative; a cable can "):
        Cable("c", (0, 0), (0, 0.5), -1, 10)


def test_zero_direction_refused_and_non_unit_normalised():
    with pytest.raises(ModelError, match=r"thruster 't'.direction = \[0.0, 0.0\] has zero length"):
        Thruster("t", (0, 0), (0, 0), -1, 1)
    t = Thruster("t", (0, 0), (3, 4), -1, 1)
    assert t.direction == pytest.approx((0.6, 0.8))


def _paper(**changes):
    return dataclasses.replace(models.paper_planar_description(), **changes)


def test_wrong_dimension_vector():
    d = models.paper_planar_description()
    bad = (*d.thrusters[:-1], Thruster("thruster_4", (0, 0, 0), (0, 1, 0), -1, 1))
    with pytest.raises(ModelError, match=r"thruster 'thruster_4'.position = .* has 3 components; "
                       r"a planar system needs 2"):
        _paper(thrusters=bad)


def test_duplicate_actuator_names():
    d = models.paper_planar_description()
    with pytest.raises(ModelError, match=r"actuator name 'thruster_1' is used twice"):
        _paper(thrusters=(*d.thrusters, d.thrusters[0]))


def test_anchor_coinciding_with_attachment():
    d = models.paper_planar_description()
    q0 = d.default_configuration
    cab = Cable("cable_3", (q0[0] + 0.5, q0[1] - 0.5), (0.5, -0.5), 20, 100)
    with pytest.raises(ModelError, match=r"cable 'cable_3' has zero length .* anchor coincides"):
        HCTSystem(_paper(cables=(*d.cables, cab)))


def test_positive_damping_refused():
    d = models.paper_planar_description()
    with pytest.raises(ModelError, match=r"damping = .* has a positive entry; quadratic drag"):
        dataclasses.replace(d.vehicle, damping=(1.0, -1.0, -1.0))


def test_spatial_joint_needs_axis():
    d = models.spatial_example_description()
    links = list(d.arm.links)
    links[0] = dataclasses.replace(links[0], joint=Joint("shoulder_yaw", -1, 1))
    with pytest.raises(ModelError, match=r"joint 'shoulder_yaw'.axis is missing"):
        dataclasses.replace(d, arm=dataclasses.replace(d.arm, links=tuple(links)))


def test_bad_default_configuration_length():
    with pytest.raises(ModelError, match=r"default_configuration has 3 entries; this system has "
                       r"n_q = 5"):
        _paper(default_configuration=(0, 0, 0))


def test_unknown_dimension():
    with pytest.raises(ModelError, match=r"dimension = 'cubic' is unknown"):
        _paper(dimension="cubic")


def test_unknown_toml_key(tmp_path):
    text = description_to_toml(models.paper_planar_description()).replace(
        "[[thrusters]]\n", "[[thrusters]]\ncolour = \"red\"\n", 1
    )
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ModelError, match=r"\[\[thrusters\]\] #0 has unknown key\(s\) \['colour'\]"):
        load_system(p)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(ModelError, match="does not exist"):
        load_system(tmp_path / "nope.toml")
    p = tmp_path / "x.toml"
    p.write_text("name = ")
    with pytest.raises(ModelError, match="is not valid TOML"):
        load_system(p)


@pytest.mark.parametrize("factory", [models.paper_planar_description,
                                     models.spatial_example_description])
def test_toml_round_trip(factory, tmp_path):
    d = factory()
    p = tmp_path / "sys.toml"
    HCTSystem(d).to_toml(p)
    assert read_description(p) == d


@pytest.mark.parametrize("name", ["paper_planar", "spatial_example"])
def test_shipped_toml_matches_python_model(name):
    shipped = load_system(models.builtin_toml(name))
    built = models.BUILTIN[name]()
    assert shipped.description == built.description
    q = built.default_configuration()
    assert np.array_equal(shipped.actuation_matrix(q), built.actuation_matrix(q))


def test_bad_q_at_public_edge(paper):
    with pytest.raises(ModelError, match=r"q must have length 5, got length 3"):
        paper.actuation_matrix([0, 0, 0])
    with pytest.raises(ModelError, match=r"q = .* contains NaN or inf"):
        paper.bias([0, 0, np.nan, 0, 0])
    with pytest.raises(ModelError, match=r"qd must have length 5"):
        paper.bias(paper.default_configuration(), qd=[1, 2])


def test_spatial_inertia_needs_three_numbers():
    d = models.spatial_example_description()
    with pytest.raises(ModelError, match=r"inertia = 2.0: a spatial body needs three numbers"):
        dataclasses.replace(d, vehicle=dataclasses.replace(d.vehicle, inertia=2.0))
    p = models.paper_planar_description()
    with pytest.raises(ModelError, match=r"a planar body needs one number"):
        dataclasses.replace(p, vehicle=dataclasses.replace(p.vehicle, inertia=(1.0, 2.0, 3.0)))
    with pytest.raises(ModelError, match=r"must be positive"):
        dataclasses.replace(d.vehicle, inertia=(1.0, -2.0, 3.0))


def test_returned_bounds_are_read_only(paper):
    lo, _ = paper.actuator_bounds()
    with pytest.raises(ValueError):
        lo[0] = 1.0


def test_link_without_joint_is_rigid():
    d = models.paper_planar_description()
    assert d.arm.links[0].joint is None
    assert [j.name for j in d.arm.joints] == ["joint_1", "joint_2"]
    assert isinstance(d.arm.links[0], Link)
    assert isinstance(d, SystemDescription)
