"""Faults in the loop: parsing, the broken actuator delivers nothing, re-planning when told."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from hctctrl import models
from hctctrl.exceptions import ConfigurationError, SimulationError
from hctctrl.sim.config import SimConfig
from hctctrl.sim.faults import FaultHook, FaultSpec
from hctctrl.sim.loop import build
from hctctrl.sim.runner import run

HONEST = {"truth": "perturbed", "actuator_model": "real", "sensor_model": "navigation"}


def test_parse():
    assert FaultSpec.parse("cable_1@20:0.05") == FaultSpec("cable_1", 20.0, 0.05)
    assert FaultSpec.parse("thruster_3@30") == FaultSpec("thruster_3", 30.0, None)
    for bad in ("cable_1", "cable_1@x", "cable_1@-1", "cable_1@2:nan", "@3"):
        with pytest.raises(ConfigurationError, match="fault"):
            FaultSpec.parse(bad)


@pytest.fixture(scope="module")
def told_and_untold():
    """Without the load cells' detection (``load_cells=None``): told by the report or never."""
    system = models.paper_planar()
    cfg = SimConfig(duration=4.0, load_cells=None)
    told = run(system, cfg, "told", hooks=[FaultHook([FaultSpec("cable_1", 1.0, 0.05)])])
    untold = run(system, cfg, "untold", hooks=[FaultHook([FaultSpec("cable_1", 1.0)])])
    return system, told, untold


def test_broken_cable_delivers_nothing_and_the_allocator_is_told(told_and_untold):
    system, told, untold = told_and_untold
    i = system.actuator_names.index("cable_1")
    t = told.log["t"]
    assert np.all(told.log["f_a_applied"][t > 1.0, i] == 0.0)
    assert np.all(told.log["f_a_applied"][t < 0.99, i] > 0.0)
    # told after 50 ms: the allocator commands no tension on it any more
    assert np.all(told.log["f_a_command"][t > 1.06, i] == 0.0)
    assert np.any(untold.log["f_a_command"][t > 1.06, i] > 0.0)
    rep = told.summary["faults"][0]
    assert rep["actuator"] == "cable_1" and rep["told"] and rep["told_at_s"] == pytest.approx(1.05)
    assert rep["alpha_max_after_N"] < rep["alpha_max_before_N"]
    assert not untold.summary["faults"][0]["told"]


def test_both_runs_survive(told_and_untold):
    _, told, untold = told_and_untold
    assert told.summary["status"] == "completed" and untold.summary["status"] == "completed"


def test_unknown_actuator_is_refused():
    with pytest.raises(SimulationError, match="no such actuator"):
        run(models.paper_planar(), SimConfig(duration=0.01), "x",
            hooks=[FaultHook([FaultSpec("winch_9", 0.0, 0.0)])])


@pytest.fixture(scope="module")
def fault_in_a_move():
    """A fault during a re-plan move (seed 4, the honest loop).

    The re-planner starts a 4 s posture move at 1.5 s; cable_1 breaks at 4.0 s
    (told at 4.05 s), while the move is still going; the run ends at 4.5 s.
    """
    loop = build(models.paper_planar(), SimConfig(duration=4.5, seed=4, **HONEST), label="hct")
    result = loop.run([FaultHook([FaultSpec("cable_1", 4.0, 0.05)])])
    return loop, result


def test_a_fault_during_a_replan_move_cancels_it_and_holds_its_own_posture(fault_in_a_move):
    loop, result = fault_in_a_move
    plan = result.summary["posture_replans"][0]
    blend = loop.config.replan.blend
    assert plan["moved"] and plan["t_s"] < 4.05 < plan["t_s"] + blend  # the move is running
    rep = result.summary["faults"][0]
    # the fault's posture is what the controller holds at the end; before, the move went on
    # and overwrote it on the next tick (at 4.5 s the target was still on its way)
    held = np.array(loop.controller.posture)[2:]
    assert held == pytest.approx(np.array(rep["posture_after"])[2:], abs=1e-12)
    assert loop.controller.posture_goal[2:] == pytest.approx(held, abs=1e-12)
    assert rep["posture_move_cancelled"] is True
    assert rep["cancelled_move_goal"] == pytest.approx(plan["posture"])
    assert result.summary["status"] == "completed"


def test_capability_before_a_fault_is_at_the_posture_of_the_fault(fault_in_a_move):
    """alpha_M before = an LP over the actuators at the estimate of the break tick, not q0's."""
    loop, result = fault_in_a_move
    rep = result.summary["faults"][0]
    t = result.log["t"]
    k = int(np.argmax(t + loop.config.dt >= 4.0 - 1e-12))  # the tick whose hook breaks it
    q = result.log["q_est"][k]
    assert rep["posture_before"] == pytest.approx(q, abs=1e-12)
    system = loop.system
    lo, hi = system.actuator_bounds()
    jat, je = system.actuation_matrix(q), system.end_effector_jacobian(q)
    s = np.array([0.0, -1.0])
    # max alpha: J_a^T f_a - alpha J_e^T s = h(q), f_a in its box (all actuators: not told yet)
    cost = np.zeros(system.n_a + 1)
    cost[-1] = -1.0
    lp = linprog(cost, A_eq=np.hstack([jat, -(je.T @ s)[:, None]]), b_eq=system.bias(q),
                 bounds=[*zip(lo, hi), (None, None)], method="highs")
    assert lp.status == 0
    assert rep["alpha_max_before_N"] == pytest.approx(lp.x[-1], rel=1e-6)
    # the posture had moved: the start posture's alpha_M (what was reported) is off
    # (500.5 N at the break tick against 550.7 N at the start posture, seed 4)
    assert abs(rep["alpha_max_before_N"] - loop.alpha0) > 25.0


def test_a_lost_joint_motor_is_a_state_not_an_error():
    """F_q without a joint motor is flat: the re-plan skips the flat postures, the run goes on."""
    from hctctrl import models
    from hctctrl.sim.config import SimConfig
    from hctctrl.sim.faults import FaultHook, FaultSpec
    from hctctrl.sim.loop import build

    loop = build(models.paper_planar(), SimConfig(duration=2.0, settle=0.5))
    res = loop.run([FaultHook([FaultSpec.parse("joint_2@1:0.05")])])
    assert res.summary["status"] == "completed" and res.log["t"][-1] > 1.99
    (rep,) = res.summary["faults"]
    assert rep["told"] and rep["posture_flat_points"] > 0
    # no posture holds anything without joint_2's motor: the set-point goes to zero
    assert rep["posture_status"] == "none" and rep["force_setpoint_after_N"] == 0.0
    assert res.summary["verdict"] != "task_met"


def test_a_slack_start_is_not_taken_for_a_break(fault_in_a_move):
    """No load-cell detection before the reported break, whatever the cables did at the start.

    (cable_1's break at 4.0 s is reported at 4.05 s, before the load cells' 0.1 s hold.)
    With the arm's posture clear of the hull (capsule check) seed 4's winches no longer
    leave cable_2 slack at the start (its least tension in the first second is 120 N;
    seeds 0-7 all stay above 48 N): the run checks only that nothing is detected.
    """
    _, result = fault_in_a_move
    assert result.summary["detections"] == []
    assert result.summary["faults"][0]["told_by"] == "report"
