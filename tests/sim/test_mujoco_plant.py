"""The MuJoCo plant in the closed loop (short run) and the plant selector."""

from __future__ import annotations

import pytest

from hctctrl import models
from hctctrl.exceptions import SimulationError
from sim.config import SimConfig
from sim.runner import run

pytest.importorskip("mujoco", reason="mujoco is not installed: pip install -e '.[mujoco]'")


def test_mujoco_plant_runs_the_task_and_names_itself():
    res = run(models.paper_planar(), SimConfig(duration=3.0, settle=2.5, plant="mujoco"))
    assert res.summary["status"] == "completed"
    assert res.summary["plant"] == "mujoco"
    assert res.log["force"][-1] > 100.0  # the tip presses the pad (MuJoCo's contact)


def test_lightweight_plant_is_named():
    res = run(models.paper_planar(), SimConfig(duration=0.2, settle=0.1))
    assert res.summary["plant"] == "lightweight"


def test_unknown_plant_is_refused():
    with pytest.raises(SimulationError, match="plant"):
        SimConfig(plant="bullet")
