"""Limits are attributes like the names (``actuator_bounds`` beside ``actuator_names``)."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl.models import bluerov2_heavy_alpha, paper_planar


@pytest.mark.parametrize("build", [paper_planar, bluerov2_heavy_alpha])
def test_bounds_are_attributes_and_the_call_is_an_alias(build):
    system = build()
    lower, upper = system.actuator_bounds  # an attribute, as system.actuator_names
    assert len(lower) == len(upper) == len(system.actuator_names) == system.n_a
    assert system.actuator_bounds.lower is lower and system.actuator_bounds.upper is upper
    alias = system.actuator_bounds()  # the earlier method form: the same pair
    assert alias[0] is lower and alias[1] is upper
    jl, ju = system.joint_limits
    assert len(jl) == len(ju) == system.n_m
    assert system.joint_limits()[0] is jl
    with pytest.raises(ValueError, match="read-only"):
        lower[0] = 1.0
    want_upper = [t.f_max for t in system.description.thrusters] + \
        [c.f_max for c in system.description.cables] + \
        [j.torque_max for j in system.description.joints]
    np.testing.assert_array_equal(upper, want_upper)
