"""The honest closed loop: perturbed truth, real actuators and sensors, disturbance filter."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl import models
from hctctrl.exceptions import ConfigurationError
from hctctrl.sim.config import SimConfig
from hctctrl.sim.runner import run

HONEST = {"truth": "perturbed", "actuator_model": "real", "sensor_model": "navigation"}


@pytest.fixture(scope="module")
def honest_run():
    cfg = SimConfig(duration=12.0, seed=3, **HONEST)
    return run(models.paper_planar(), cfg, "hct")


def test_honest_run_holds_the_task(honest_run):
    s = honest_run.summary
    assert s["status"] == "completed"
    assert s["force_rms_error_N"] < 5.0 and s["position_rms_error_m"] < 0.03
    assert s["truth"]["kind"] == "perturbed" and s["truth"]["parameters"]
    sensor_set = s["models"].pop("sensor_set")
    assert s["models"] == {"actuators": "real", "sensors": "navigation", "integrator": "rk4",
                           "cables": "straight"}
    assert {"usbl", "dvl", "imu", "depth", "encoders", "force"} <= set(sensor_set)


def test_the_plant_is_not_the_controllers_model(honest_run):
    """The controller's estimate is not the truth, and the truth differs from the nominal model."""
    log = honest_run.log
    err = np.abs(log["q_est"][:, :2] - log["q"][:, :2])
    assert np.max(err) > 1e-3  # the USBL is centimetric
    params = honest_run.summary["truth"]["parameters"]
    assert params["vehicle.volume"] != models.paper_planar().description.vehicle.volume


def test_unknown_model_names_are_refused():
    with pytest.raises(ConfigurationError, match="truth = 'exact' is unknown"):
        SimConfig(truth="exact")
    with pytest.raises(ConfigurationError, match="actuator_model"):
        SimConfig(actuator_model="ideal")


def test_the_replanning_grid_is_built_once_per_system_and_start_posture(monkeypatch):
    """Two runs of one nominal system share the re-planner's grid, built once.

    Other seeds, the same grid, offsets and collision mask as those built
    afresh; each run has its own copies.
    """
    from hctctrl.sim import posture_replan
    from hctctrl.sim.loop import build
    from hctctrl.sim.posture_replan import PostureReplanner

    def replanner(seed):
        loop = build(models.paper_planar(), SimConfig(duration=0.01, seed=seed, **HONEST))
        (hook,) = [h for h in loop.controller_hooks if isinstance(h, PostureReplanner)]
        hook.on_start(loop)
        return hook

    monkeypatch.setattr(posture_replan, "_GRIDS", {})
    fresh = replanner(1)
    assert len(posture_replan._GRIDS) == 1
    again = replanner(2)
    monkeypatch.setattr(posture_replan, "_GRIDS", {})
    other = replanner(2)
    for name in ("_grid", "_offsets", "_free"):
        a, b, c = getattr(fresh, name), getattr(again, name), getattr(other, name)
        np.testing.assert_array_equal(a, b, err_msg=name)
        np.testing.assert_array_equal(a, c, err_msg=name)
        assert a is not b and a.flags.writeable
    assert fresh._free.dtype == bool and len(fresh._grid) == len(fresh._offsets) > 1
