"""System descriptions: validation messages and TOML round trips."""

from __future__ import annotations

import copy
import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
import tomllib
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hctctrl import ModelError, load_system, models
from hctctrl.model.description import (
    REQUIRED,
    Arm,
    Cable,
    Environment,
    Joint,
    Link,
    SystemDescription,
    Thruster,
    Vehicle,
)
from hctctrl.model.system import HCTSystem
from hctctrl.model.toml_io import description_from_dict, description_to_toml, read_description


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
    with pytest.raises(ModelError, match=r"\[\[thrusters\]\] #1 \('thruster_1'\) has unknown "
                       r"key\(s\) \['colour'\]"):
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


# ------------------------------------------------------------ hardening: model files
PAPER_TOML = tomllib.loads(models.builtin_toml("paper_planar").read_text(encoding="utf-8"))


def _tables(data):
    """(label, path, table, cls) of every entry of the paper's TOML that maps to a dataclass."""
    out = [("top level", (), data, SystemDescription), ("[vehicle]", ("vehicle",), data["vehicle"],
                                                        Vehicle),
           ("[arm]", ("arm",), data["arm"], Arm),
           ("[environment]", ("environment",), data["environment"], Environment)]
    out += [(f"[[thrusters]] #{i + 1}", ("thrusters", i), t, Thruster)
            for i, t in enumerate(data["thrusters"])]
    out += [(f"[[cables]] #{i + 1}", ("cables", i), c, Cable) for i, c in enumerate(data["cables"])]
    for i, lk in enumerate(data["arm"]["links"]):
        out.append((f"[[arm.links]] #{i + 1}", ("arm", "links", i), lk, Link))
        if "joint" in lk:
            out.append((f"[arm.links.joint] of [[arm.links]] #{i + 1}",
                        ("arm", "links", i, "joint"), lk["joint"], Joint))
    return out


def _at(data, path):
    for p in path:
        data = data[p]
    return data


REQUIRED_KEYS = [
    (label, path, f.name)
    for label, path, table, cls in _tables(PAPER_TOML)
    for f in dataclasses.fields(cls)
    if f.default is REQUIRED and f.name in table
]


@pytest.mark.parametrize(("label", "path", "key"), REQUIRED_KEYS,
                         ids=[f"{lab}.{k}" for lab, _, k in REQUIRED_KEYS])
def test_missing_key_names_table_entry_and_key(label, path, key):
    data = copy.deepcopy(PAPER_TOML)
    table = _at(data, path)
    name = table.get("name") if key != "name" else None
    del table[key]
    entry = re.escape(label) + (rf" \('{name}'\)" if isinstance(name, str) else "")
    with pytest.raises(ModelError, match=rf"{entry} is missing the required key\(s\) "
                       rf"\['{key}'\]; known keys are"):
        description_from_dict(data)


@pytest.mark.parametrize(("make", "message"), [
    (lambda: Thruster("t", (0, 0), (1, 0), -1), r"thruster 't' is missing the required "
     r"field\(s\) \['f_max'\]; give f_max=\.\.\."),
    (lambda: Cable("c", (0, 0), (0, 1)), r"cable 'c' is missing the required field\(s\) "
     r"\['f_min', 'f_max'\]"),
    (lambda: Joint("j", -1), r"joint 'j' is missing the required field\(s\) \['torque_max'\]"),
    (lambda: Link(name="l", length=1, width=1, volume=0, com=(0, 0), cob=(0, 0),
                  damping=(0, 0, 0)), r"link 'l' is missing the required field\(s\) \['mass'\]"),
    (lambda: Arm((0, 0), (0,)), r"arm is missing the required field\(s\) \['links'\]"),
    (lambda: SystemDescription(name="x", dimension="planar"),
     r"the system description is missing the required field\(s\) \[.vehicle., .thrusters.\];"),
])
def test_missing_field_in_python_api_is_a_model_error(make, message):
    with pytest.raises(ModelError, match=message):
        make()


#: Values of the wrong type for a number, a vector and a name field.
NOT_A_NUMBER = st.one_of(st.text(max_size=5), st.booleans(), st.lists(st.floats(0, 1), max_size=3),
                         st.dictionaries(st.just("a"), st.integers(), min_size=1))
NOT_A_VECTOR = st.one_of(st.text(max_size=5), st.booleans(), st.floats(0, 1),
                         st.lists(st.booleans(), min_size=1, max_size=3),
                         st.lists(st.text(max_size=2), min_size=1, max_size=3),
                         st.dictionaries(st.just("a"), st.integers(), min_size=1))
NOT_A_NAME = st.one_of(st.integers(), st.floats(allow_nan=False), st.booleans(),
                       st.lists(st.integers(), max_size=2), st.just(""), st.just("   "))
FIELDS = [
    (label, path, key, value)
    for label, path, table, _ in _tables(PAPER_TOML)
    for key, value in table.items()
    if not isinstance(value, (dict,)) and key not in ("links", "thrusters", "cables")
    and not (label == "top level" and key in ("vehicle", "arm", "environment"))
]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(field=st.sampled_from(FIELDS), data=st.data())
def test_any_field_with_a_wrong_type_names_that_field(field, data):
    """Replace any key of the paper's file by a wrong-typed value: a ModelError naming the key."""
    label, path, key, good = field
    if key in ("name", "dimension", "notes"):
        bad = data.draw(NOT_A_NAME.filter(lambda v: not (key == "notes" and v in ("", "   "))))
    elif isinstance(good, list):
        bad = data.draw(NOT_A_VECTOR)
    else:
        bad = data.draw(NOT_A_NUMBER)
    doc = copy.deepcopy(PAPER_TOML)
    _at(doc, path)[key] = bad
    with pytest.raises(ModelError) as exc:
        description_from_dict(doc)
    text = str(exc.value)
    assert re.search(rf"(^|[.\s'(]){re.escape(key)}( =|\b)", text), (key, bad, text)
    if path:  # the entry is named too
        assert text.startswith(label), text


@pytest.mark.parametrize(("path", "key", "value", "message"), [
    (("vehicle",), "mass", "145", r"\[vehicle\]: vehicle 'vehicle'.mass = '145' is a string, "
     r"not a number; give a number \(without quotes\)"),
    (("vehicle",), "mass", True, r"vehicle 'vehicle'.mass = True is a boolean, not a number"),
    (("thrusters", 1), "position", "12", r"\[\[thrusters\]\] #2: thruster 'thruster_2'.position"
     r" = '12' is a string; pass a sequence of numbers"),
    (("environment",), "gravity", -9.81, r"environment.gravity = -9.81 m/s\^2 must be >= 0 "
     r"\(g acts along \+z, and z points down"),
    (("arm", "links", 1), "inertia", 0.0, r"\[\[arm.links\]\] #2: link 'link_1'.inertia = 0.0 "
     r"kg m\^2 must be positive \(the mass matrix must be invertible\)"),
    (("arm", "links", 1), "inertia", -2.0, r"link 'link_1'.inertia = -2.0 kg m\^2 must be "
     r"positive"),
    (("arm", "links", 2), "mass", 0.0, r"link 'link_2'.mass = 0.0 kg must be positive"),
    (("arm", "links", 0), "length", 0.0, r"link 'link_0'.length = 0.0 m must be positive"),
    (("arm", "links", 0), "length", -0.3, r"link 'link_0'.length = -0.3 m must be positive"),
    (("vehicle",), "volume", -1.0, r"vehicle 'vehicle'.volume = -1.0 m\^3 must be >= 0"),
    (("environment",), "water_density", -1.0, r"water_density = -1.0 kg/m\^3 must be >= 0"),
    (("thrusters", 0), "f_max", math.inf, r"thruster 'thruster_1'.f_max = inf is not finite"),
    (("thrusters", 0), "f_max", math.nan, r"thruster 'thruster_1'.f_max = nan is not finite"),
    (("vehicle",), "com", [math.nan, 0.0], r"vehicle 'vehicle'.com = .* contains NaN or inf"),
    (("thrusters", 0), "f_min", 80.0, r"f_min/f_max: lower bound 80.0 is above upper bound 75"),
    (("arm", "links", 1, "joint"), "torque_min", 200.0, r"torque_min/torque_max: lower bound"),
    (("cables", 1), "f_min", -1.0, r"cable 'cable_2'.f_min = -1.0 N is negative; a cable can "
     r"only pull"),
    (("environment",), "current", [True, False], r"environment.current = \[True, False\] "
     r"contains booleans"),
])
def test_wrong_or_impossible_value_refused_with_reason(path, key, value, message):
    doc = copy.deepcopy(PAPER_TOML)
    _at(doc, path)[key] = value
    with pytest.raises(ModelError, match=message):
        description_from_dict(doc)


def test_zero_extent_without_inertia_refused():
    d = models.paper_planar_description()
    with pytest.raises(ModelError, match=r"length = width = 0 gives a zero default inertia"):
        dataclasses.replace(d.vehicle, length=0.0, width=0.0)
    assert dataclasses.replace(d.vehicle, length=0.0, width=0.0, inertia=3.0).inertia == 3.0
    assert dataclasses.replace(d.vehicle, length=0.0).length == 0.0  # a vehicle may be flat


def test_gravity_zero_is_allowed_as_an_idealisation():
    assert Environment(gravity=0.0).gravity == 0.0


@pytest.mark.parametrize(("change", "message"), [
    ({"vehicle": "x"}, r"vehicle = 'x' is a str, not a Vehicle"),
    ({"thrusters": (1,)}, r"thrusters\[0\] = 1 is an int, not a Thruster"),
    ({"thrusters": "abc"}, r"thrusters = 'abc' is not a sequence"),
    ({"arm": 3}, r"arm = 3 is an int, not an Arm"),
    ({"environment": 3}, r"environment = 3 is an int, not an Environment"),
    ({"name": 5}, r"name = 5 is an int; give a name in quotes"),
    ({"notes": 5}, r"notes = 5 must be a string"),
    ({"dimension": 3}, r"dimension = 3 is unknown"),
])
def test_python_api_refuses_wrong_types(change, message):
    with pytest.raises(ModelError, match=message):
        _paper(**change)


def test_python_api_and_loader_give_the_same_error_class(tmp_path):
    """The same bad value from a dataclass constructor, the loader and HCTSystem."""
    d = models.paper_planar_description()
    for make in (lambda: dataclasses.replace(d.vehicle, mass="145"),
                 lambda: dataclasses.replace(d.arm.links[1], inertia=0.0),
                 lambda: Environment(gravity=-9.81)):
        with pytest.raises(ModelError):
            make()
    with pytest.raises(ModelError, match=r"description = 'x' is a str, not a SystemDescription"):
        HCTSystem("x")
    text = description_to_toml(d).replace("mass = 145.0", 'mass = "145"')
    p = tmp_path / "m.toml"
    p.write_text(text)
    with pytest.raises(ModelError, match=r"m.toml: \[vehicle\]: vehicle 'vehicle'.mass = '145'"):
        load_system(p)


def _bad_files(tmp_path):
    (tmp_path / "latin1.toml").write_bytes(b'name = "\xfcber"\n')  # Latin-1
    (tmp_path / "deep.toml").write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    (tmp_path / "deep_table.toml").write_text("x = " + "{a = " * 5000 + "1" + "}" * 5000 + "\n")
    (tmp_path / "bad.toml").write_text("name = \n")
    (tmp_path / "a_dir").mkdir()
    return {
        "non-UTF-8": (tmp_path / "latin1.toml", r"is not UTF-8 text \(byte 0xfc at offset \d+, "
                      r"line 1\); save it as UTF-8"),
        "deep nesting": (tmp_path / "deep.toml", r"nests arrays or tables too deeply"),
        "deep inline tables": (tmp_path / "deep_table.toml", r"nests arrays or tables too deeply"),
        "directory": (tmp_path / "a_dir", r"is a directory; give the path of a .toml file"),
        "missing": (tmp_path / "nope.toml", r"does not exist; give the path of a .toml file"),
        "bad TOML": (tmp_path / "bad.toml", r"is not valid TOML"),
        "device": (Path("/dev/null"), r"is not a regular file"),
    }


@pytest.mark.parametrize("case", ["non-UTF-8", "deep nesting", "deep inline tables", "directory",
                                  "missing", "bad TOML", "device"])
def test_unreadable_files_give_one_model_error(tmp_path, case):
    path, message = _bad_files(tmp_path)[case]
    with pytest.raises(ModelError, match=r"path = '.*' " + message) as exc:
        load_system(path)
    assert exc.value.__cause__ is None or isinstance(exc.value.__cause__, OSError)


def test_oversized_file_and_non_path_refused(tmp_path, monkeypatch):
    from hctctrl.model import toml_io

    p = tmp_path / "big.toml"
    p.write_text("# " + "x" * 100 + "\n")
    monkeypatch.setattr(toml_io, "MAX_FILE_BYTES", 50)
    with pytest.raises(ModelError, match=r"has 103 bytes; a system description is a few kB"):
        load_system(p)
    with pytest.raises(ModelError, match=r"path = None is a NoneType, not a file path"):
        load_system(None)
