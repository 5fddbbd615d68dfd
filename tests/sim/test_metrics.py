"""Summary metrics: what counts as saturation."""

from __future__ import annotations

import numpy as np

from hctctrl import models
from hctctrl.sim.metrics import saturation


def test_cable_resting_at_minimum_tension_is_not_saturation():
    """Hand-built commands: each tick puts one actuator at one bound (paper system)."""
    system = models.paper_planar()
    lo, hi = system.actuator_bounds()
    cmd = np.tile(0.5 * (lo + hi), (6, 1))
    cmd[:, 4] = lo[4]  # cable 1 rests at its minimum tension on every tick
    cmd[1, 0] = hi[0]  # a thruster at its maximum
    cmd[2, 3] = lo[3]  # a thruster at its minimum
    cmd[3, 5] = hi[5]  # a cable at its maximum tension
    cmd[4, 7] = lo[7]  # a joint at its minimum torque
    got = saturation(system, cmd)
    assert got == {"saturated_ticks": 4, "thruster_saturated_ticks": 2,
                   "cable_at_min_tension_ticks": 6}


def test_a_third_cable_at_minimum_on_every_tick_counts_nothing():
    """The issue's case: cables at f_min for the whole run, no thruster at a limit."""
    system = models.paper_planar()
    lo, hi = system.actuator_bounds()
    cmd = np.tile(0.5 * (lo + hi), (100, 1))
    cmd[:, system.cables] = lo[system.cables]
    got = saturation(system, cmd)
    assert got["saturated_ticks"] == 0 and got["thruster_saturated_ticks"] == 0
    assert got["cable_at_min_tension_ticks"] == 100
