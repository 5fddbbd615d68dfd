"""The link-hull clearance channels and the summary's ``clearance`` entry."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl.model.collision import link_clearance
from hctctrl.sim.clearance import ClearanceMonitor, clearance_summary
from hctctrl.sim.config import SimConfig
from hctctrl.sim.loop import build


def test_clearance_channel_equals_the_check_at_each_sample(paper):
    """Every 20 ms the channel is link_clearance's minimum at the logged q, held between."""
    loop = build(paper, SimConfig(duration=0.1, seed=3))
    assert isinstance(loop.controller_hooks[0], ClearanceMonitor)
    result = loop.run()
    log, summary = result.log, result.summary
    c, c_est = log["clearance"], log["clearance_est"]
    assert len(c) == len(log["t"]) == 100
    for k in range(0, 100, 20):
        assert c[k] == pytest.approx(link_clearance(paper, log["q"][k]).minimum, abs=1e-12)
        assert c_est[k] == pytest.approx(link_clearance(paper, log["q_est"][k]).minimum,
                                         abs=1e-12)
        np.testing.assert_array_equal(c[k:k + 20], c[k])
    assert summary["clearance"]["min_m"] == pytest.approx(float(np.min(c)))
    assert summary["clearance"]["min_m"] > 0.0  # the searched posture is clear of the hull
    assert summary["clearance"]["in_hull_s"] == 0.0


def test_live_and_afterwards_give_the_same_channel_and_keep_the_compiled_ticks(paper):
    """Asleep (without a supervisor) the monitor leaves the ticks to the fast loop.

    Written live it gives the same samples.
    """
    asleep = build(paper, SimConfig(duration=0.1, seed=3))
    assert not asleep.controller_hooks[0].live
    a = asleep.run()
    live = build(paper, SimConfig(duration=0.1, seed=3))
    live.controller_hooks[0] = ClearanceMonitor(live=True)
    b = live.run()
    assert a.summary["loop"]["path"] == "fast", a.summary["loop"]
    np.testing.assert_array_equal(a.log["q"], b.log["q"])
    np.testing.assert_array_equal(a.log["clearance"], b.log["clearance"])
    np.testing.assert_array_equal(a.log["clearance_est"], b.log["clearance_est"])


def test_clearance_summary_counts_the_time_in_the_hull():
    t = np.arange(10) * 0.01
    c = np.array([0.1, 0.05, -0.02, -0.08, -0.01, 0.0, 0.02, 0.03, 0.04, 0.05])
    out = clearance_summary({"t": t, "clearance": c, "clearance_est": c + 0.01})
    assert out is not None
    assert out["min_m"] == pytest.approx(-0.08) and out["at_s"] == pytest.approx(0.03)
    assert out["in_hull_s"] == pytest.approx(0.03)
    assert out["min_est_m"] == pytest.approx(-0.07)
    assert clearance_summary({"t": t}) is None


def test_with_the_supervisor_the_channels_are_written_after_the_ticks_as_live(paper):
    """The supervised loop's monitor sleeps too; written live it gives the same channels."""
    from hctctrl.sim.supervisor import SupervisorParams

    config = SimConfig(duration=0.1, seed=5, supervisor=SupervisorParams())
    asleep = build(paper, config)
    assert not asleep.controller_hooks[0].live
    a = asleep.run()
    live = build(paper, config)
    live.controller_hooks[0] = ClearanceMonitor(live=True)
    b = live.run()
    for name in ("q", "q_est", "force", "clearance", "clearance_est"):
        np.testing.assert_array_equal(a.log[name], b.log[name], err_msg=name)
    assert np.all(np.isfinite(a.log["clearance"]))
