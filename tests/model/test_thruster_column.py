"""Thrusters given by their body-frame wrench column (a TAM row set, a factor table)."""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest

from hctctrl import HCTSystem, ModelError, models
from hctctrl.model.description import Thruster
from hctctrl.model.toml_io import description_from_dict, description_to_toml

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


def _by_column(system: HCTSystem) -> HCTSystem:
    """The same system with every thruster given by its column, computed here by hand."""
    d = system.description
    out = []
    for t in d.thrusters:
        r, u = np.array(t.position), np.array(t.direction)
        if system.planar:
            col = (u[0], u[1], r[1] * u[0] - r[0] * u[1])  # M_y = r_z F_x - r_x F_z
        else:
            col = (*u, *np.cross(r, u))
        out.append(dataclasses.replace(t, position=None, direction=None, column=col))
    return HCTSystem(dataclasses.replace(d, thrusters=tuple(out)))


@pytest.fixture(scope="module", params=["paper_planar", "spatial_example"])
def pair(request):
    system = getattr(models, request.param)()
    return system, _by_column(system)


def test_column_thrusters_give_the_same_matrices(pair, rng):
    line, col = pair
    np.testing.assert_allclose(col.thruster_matrix(), line.thruster_matrix(), atol=1e-15)
    for _ in range(4):
        q = line.default_configuration() + rng.normal(0.0, 0.2, line.n_q)
        np.testing.assert_allclose(col.actuation_matrix(q), line.actuation_matrix(q),
                                   atol=1e-14)


def test_toml_round_trip_keeps_the_column(pair):
    _, col = pair
    text = description_to_toml(col.description)
    assert "column = [" in text and "direction" not in text
    assert description_from_dict(tomllib.loads(text)) == col.description


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"column": (1, 0, 0, 0, 0, 0), "position": (0, 0, 0)},
     r"thruster 't' gives both column and position/direction"),
    ({}, r"thruster 't' is missing position and direction; give position and direction .* "
         r"or column"),
    ({"position": (0, 0, 0)}, r"thruster 't' is missing direction"),
    ({"column": (0, 0, 0, 0, 0, 0)}, r"thruster 't'.column = \[0.0, .*\] is all zero"),
    ({"column": (1, "a", 0, 0, 0, 0)}, r"thruster 't'.column"),
])
def test_bad_thruster_forms_are_refused(kwargs, message):
    with pytest.raises(ModelError, match=message):
        Thruster(name="t", f_min=-1.0, f_max=1.0, **kwargs)


def test_column_of_the_wrong_size_names_the_field():
    d = models.spatial_example().description
    bad = dataclasses.replace(d.thrusters[0], position=None, direction=None,
                              column=(1.0, 0.0, 0.0))
    with pytest.raises(ModelError, match=r"thruster 'surge_left'.column = \[1.0, 0.0, 0.0\] has 3 "
                                         r"components; a spatial system needs 6"):
        dataclasses.replace(d, thrusters=(bad, *d.thrusters[1:]))


def test_toml_refuses_column_and_direction_together():
    data = tomllib.loads(description_to_toml(models.spatial_example().description))
    data["thrusters"][0]["column"] = [1, 0, 0, 0, 0, 0]
    with pytest.raises(ModelError, match=r"\[\[thrusters\]\] #1: thruster "
                                         r"'surge_left' gives both column and position"):
        description_from_dict(data)


def test_mujoco_applies_the_same_generalized_force(pair, rng):
    """MuJoCo pushes a column thruster as it pushes the same thruster on its line of action.

    The column form is a site at the origin with gear = column, the line form a
    site at its position with gear = direction: the same generalized force.
    """
    mujoco = pytest.importorskip("mujoco")
    from hctctrl.sim.mjcf import to_mjcf

    line, col = pair
    forces = []
    ctrl = rng.uniform(-1.0, 1.0, line.n_a) * 10.0
    for system in (line, col):
        model = mujoco.MjModel.from_xml_string(to_mjcf(system))
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        data.ctrl[:] = np.clip(ctrl, model.actuator_ctrlrange[:, 0],
                               model.actuator_ctrlrange[:, 1])
        mujoco.mj_forward(model, data)
        forces.append(data.qfrc_actuator.copy())
    np.testing.assert_allclose(forces[1], forces[0], atol=1e-9)
