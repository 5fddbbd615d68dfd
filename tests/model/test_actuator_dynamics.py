"""Thruster and winch dynamics in the system description: defaults, validation, TOML."""

from __future__ import annotations

import dataclasses
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hctctrl import models
from hctctrl.exceptions import ModelError
from hctctrl.model import ThrusterDynamics, WinchDynamics
from hctctrl.model.toml_io import description_from_dict, description_to_toml

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


def _with(thruster: ThrusterDynamics, winch: WinchDynamics, i: int = 1):
    desc = models.paper_planar().description
    th = list(desc.thrusters)
    th[i] = dataclasses.replace(th[i], dynamics=thruster)
    cb = list(desc.cables)
    cb[i % len(cb)] = dataclasses.replace(cb[i % len(cb)], winch=winch)
    return dataclasses.replace(desc, thrusters=tuple(th), cables=tuple(cb))


def test_defaults_are_the_typical_values_and_are_not_written():
    """Every built-in actuator gets the documented typical hardware; default tables stay out."""
    desc = models.paper_planar().description
    assert all(t.dynamics == ThrusterDynamics() for t in desc.thrusters)
    assert all(c.winch == WinchDynamics() for c in desc.cables)
    assert ThrusterDynamics().reverse_ratio == 0.8 and WinchDynamics().axial_stiffness == 1.4e6
    text = description_to_toml(desc)
    assert "[thrusters.dynamics]" not in text and "[cables.winch]" not in text
    assert description_from_dict(tomllib.loads(text)) == desc


positive = st.floats(1e-3, 1e3, allow_nan=False)


@settings(max_examples=25, deadline=None)
@given(r=positive, dead=st.floats(0.0, 0.9), slew=positive, tau=positive, ea=st.floats(1e3, 1e9),
       radius=positive, inertia=positive, gains=st.tuples(*[st.floats(0.0, 100.0)] * 4),
       factor=positive, i=st.integers(0, 3))
def test_toml_round_trip_of_any_valid_dynamics(r, dead, slew, tau, ea, radius, inertia, gains,
                                               factor, i):
    th = ThrusterDynamics(r, dead, slew, tau)
    wi = WinchDynamics(ea, radius, inertia, *gains, torque_factor=factor)
    desc = _with(th, wi, i)
    back = description_from_dict(tomllib.loads(description_to_toml(desc)))
    assert back == desc
    assert back.thrusters[i].dynamics == th and back.cables[i % 2].winch == wi


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"reverse_ratio": 0.0}, r"thruster dynamics.reverse_ratio = 0.0 must be positive"),
    ({"dead_band": 1.0}, r"dead_band = 1.0 must be below 1 \(a fraction of full speed"),
    ({"dead_band": -0.1}, r"dead_band = -0.1 must be >= 0"),
    ({"slew_rate": -4.0}, r"slew_rate = -4.0 1/s must be positive"),
    ({"time_constant": float("nan")}, r"time_constant = nan"),
])
def test_bad_thruster_dynamics_are_refused(kwargs, match):
    with pytest.raises(ModelError, match=match):
        ThrusterDynamics(**kwargs)


def test_bad_winch_dynamics_are_refused_from_python_and_from_toml():
    with pytest.raises(ModelError, match=r"winch.inertia = -1.0 kg m\^2 must be positive"):
        WinchDynamics(inertia=-1.0)
    with pytest.raises(ModelError, match=r"winch.kp = -1.0 must be >= 0"):
        WinchDynamics(kp=-1.0)
    data = tomllib.loads(description_to_toml(_with(ThrusterDynamics(), WinchDynamics(2e6))))
    data["cables"][1]["winch"]["axial_stiffness"] = 0.0
    with pytest.raises(ModelError, match=r"\[cables.winch\] of \[\[cables\]\] #2 \('cable_2'\): "
                       r".*axial_stiffness = 0.0 N must be positive"):
        description_from_dict(data)
    data["cables"][1]["winch"] = {"stiffness": 1e6}
    with pytest.raises(ModelError, match=r"unknown key\(s\) \['stiffness'\]; known keys are "
                       r"\['axial_stiffness'"):
        description_from_dict(data)


def test_a_dict_is_not_dynamics():
    th = models.paper_planar().description.thrusters[0]
    with pytest.raises(ModelError, match=r"thruster 'thruster_1'.dynamics = .* not a "
                       r"ThrusterDynamics"):
        dataclasses.replace(th, dynamics={"reverse_ratio": 0.8})
