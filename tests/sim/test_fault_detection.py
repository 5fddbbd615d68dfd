"""The loop's own fault detection: a cable that stops pulling is found from its load cell."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl import models
from hctctrl.sim.config import SimConfig
from hctctrl.sim.fault_detection import CableMonitor, LoadCellParams
from hctctrl.sim.faults import FaultHook, FaultSpec
from hctctrl.sim.loop import build


def _run(spec: str, duration: float = 2.0):
    loop = build(models.paper_planar(), SimConfig(duration=duration, settle=0.5))
    res = loop.run([FaultHook([FaultSpec.parse(spec)])])
    return loop, res


def test_a_never_reported_break_is_detected_within_the_stated_delay():
    loop, res = _run("cable_1@1")
    (rep,) = res.summary["faults"]
    hold = LoadCellParams().hold
    assert rep["told"] and rep["told_by"] == "load cell"
    assert 0.0 < rep["detection_delay_s"] <= hold + 2 * loop.config.dt
    assert rep["told_at_s"] == rep["detected_at_s"]
    i = loop.system.actuator_names.index("cable_1")
    assert not loop.allocator.available[i]  # the allocator was told
    after = res.log["t"] > rep["detected_at_s"] + 1e-9
    assert np.all(res.log["f_a_command"][after, i] == 0.0)  # and commands nothing on it
    assert rep["posture_status"] in ("capable", "hover_only", "none")  # it re-planned


def test_the_monitor_beats_a_slow_report_and_the_report_keeps_its_source():
    _, slow = _run("cable_1@1:0.5")
    (rep,) = slow.summary["faults"]
    assert rep["told_by"] == "load cell" and rep["told_at_s"] < 1.2
    _, fast = _run("thruster_1@1:0.05")  # a thruster: no load cell, the report tells
    (rep,) = fast.summary["faults"]
    assert rep["told_by"] == "report" and rep["detected_at_s"] is None
    assert rep["told_at_s"] == pytest.approx(1.05)


def test_no_detection_in_a_run_without_faults():
    res = build(models.paper_planar(), SimConfig(duration=1.5, settle=0.5)).run()
    assert res.summary["detections"] == []


def test_the_monitor_sees_only_measurements():
    """A cable pulled by the plant at the allocator's minimum is never taken as lost."""
    loop = build(models.paper_planar(), SimConfig(duration=0.3, settle=0.1))
    assert any(isinstance(h, CableMonitor) for h in loop.controller_hooks)
    assert not any(isinstance(h, CableMonitor) for h in build(
        models.paper_planar(cables=False), SimConfig(duration=0.1)).controller_hooks)


def _scripted_monitor(command: float, ticks: int):
    """A monitor on the paper system's cables, cable_2 reading 0 N for ``ticks`` ticks.

    The loop is a stand-in holding what the monitor reads: the applied forces,
    the allocation's command and the allocator's actuators; ``declare`` records
    when a cable would be told lost instead of telling an allocator.
    """
    from types import SimpleNamespace

    system = models.paper_planar()
    names = list(system.actuator_names)
    i = names.index("cable_2")
    applied, f_a = np.zeros(system.n_a), np.zeros(system.n_a)
    applied[names.index("cable_1")] = f_a[names.index("cable_1")] = 200.0
    f_a[i] = command
    loop = SimpleNamespace(system=system, config=SimpleNamespace(dt=1e-3, seed=0),
                           actuators=SimpleNamespace(applied=applied),
                           allocation=SimpleNamespace(f_a=f_a),
                           allocator=SimpleNamespace(available=np.ones(system.n_a, bool)))
    mon = CableMonitor(LoadCellParams(noise=0.0))
    told: list[float] = []
    mon.declare = lambda lp, t, reading: told.append(t)  # type: ignore[method-assign]
    mon.on_start(loop)
    for k in range(ticks):
        mon.on_tick(loop, k, k * 1e-3)
    return told


def test_a_slack_cable_the_allocator_lets_go_is_not_taken_for_a_break():
    """Commanded at its least tension (20 N), a cable reading 0 N for 0.2 s is slack, not cut.

    An infeasible tick's least-squares answer drops a healthy cable to its least
    tension; the winch pays out, overshoots and leaves it slack for about 0.1 s
    (longer than the hold): the first rule declared it lost.
    """
    lower = models.paper_planar().actuator_bounds().lower
    assert lower[models.paper_planar().actuator_names.index("cable_2")] == 20.0
    assert _scripted_monitor(20.0, 200) == []
    # just above the least tension by less than the threshold: still let go
    assert _scripted_monitor(20.0 + 0.9 * LoadCellParams().threshold, 200) == []


def test_a_cable_the_allocator_relies_on_is_found_cut_after_the_hold():
    """Commanded 200 N and reading 0 N: declared lost once the hold has passed."""
    hold = LoadCellParams().hold
    told = _scripted_monitor(200.0, 200)
    assert told and told[0] == pytest.approx(hold - 1e-3, abs=1.5e-3)
    assert _scripted_monitor(200.0, int(round(hold / 1e-3)) - 1) == []  # not before it
