"""The compiled ticks (hctctrl.sim.fast_loop) against the reference loop: the same logs."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl import models
from hctctrl.exceptions import ConfigurationError
from hctctrl.sim.config import HONEST_MODELS, SimConfig
from hctctrl.sim.loop import build


def _both(cfg: SimConfig, hooks=lambda: ()):
    """The run on the reference loop and with the loop's own choice (auto); ``hooks()`` new."""
    system = models.paper_planar()
    ref = build(system, SimConfig(**{**cfg.__dict__, "loop": "reference"}), label="hct").run(
        list(hooks()))
    auto = build(system, cfg, label="hct").run(list(hooks()))
    return ref, auto


def _assert_same_log(ref, auto):
    assert set(ref.log) == set(auto.log)
    for key, val in ref.log.items():
        if key != "alloc_time":  # a clock reading
            assert np.array_equal(auto.log[key], val, equal_nan=True), key
    assert np.all(np.isfinite(auto.log["alloc_time"])) and np.all(auto.log["alloc_time"] >= 0)


def test_default_run_is_compiled_and_its_log_is_the_reference_loops_bit_for_bit():
    """Default planar run (nominal, lags, ideal sensors, load cells), 3 s: log and metrics equal."""
    ref, auto = _both(SimConfig(duration=3.0, settle=1.0))
    assert auto.summary["loop"] == {"path": "fast", "reason": ""}
    assert ref.summary["loop"] == {"path": "reference", "reason": "SimConfig.loop = 'reference'"}
    assert ref.error is None and auto.error is None
    _assert_same_log(ref, auto)
    for key in ("force_rms_error_N", "position_rms_error_m", "max_force_error_N", "status"):
        assert auto.summary[key] == ref.summary[key], key


def test_the_perturbed_truth_and_the_real_actuators_are_compiled_bit_for_bit():
    """The honest truth (a slow current, drawn parameters, thruster gains) and actuators.

    Ideal sensors; the thrusters' and winches' models and the joint lags step
    in the compiled ticks with their own kernels: the log equals the reference's.
    """
    cfg = SimConfig(duration=2.0, truth="perturbed", actuator_model="real", seed=2)
    ref, auto = _both(cfg)
    assert auto.summary["loop"] == {"path": "fast", "reason": ""}
    assert ref.log["f_a_applied"][-1, 0] != ref.log["f_a_command"][-1, 0]  # not a lag's
    _assert_same_log(ref, auto)


def test_the_perturbed_truth_with_lags_is_compiled_bit_for_bit():
    """The truth's gains on the thruster lags (Gained) and its varying current."""
    ref, auto = _both(SimConfig(duration=1.5, truth="perturbed"))
    assert auto.summary["loop"] == {"path": "fast", "reason": ""}
    _assert_same_log(ref, auto)


def test_another_seed_and_force_is_still_bit_for_bit():
    """Seed 3 at 100 N, 2.5 s (another noise draw and posture)."""
    from hctctrl.sim.environment import ContactParams

    ref, auto = _both(SimConfig(duration=2.5, seed=3, contact=ContactParams(force=100.0)))
    assert auto.summary["loop"]["path"] == "fast"
    _assert_same_log(ref, auto)


def test_the_final_state_is_written_back_into_the_components():
    """After a compiled run the plant, filter, controller and allocator hold the final state."""
    system = models.paper_planar()
    cfg = SimConfig(duration=1.0)
    ref = build(system, SimConfig(duration=1.0, loop="reference"), label="hct")
    ref.run()
    auto = build(system, cfg, label="hct")
    auto.run()
    assert np.array_equal(auto.plant.q, ref.plant.q) and auto.plant.t == ref.plant.t
    assert np.array_equal(auto.estimator.kf.x, ref.estimator.kf.x)
    assert np.array_equal(auto.estimator.kf.P, ref.estimator.kf.P)
    assert auto.controller.integral == ref.controller.integral
    assert auto.controller.ticks == ref.controller.ticks
    assert np.array_equal(auto.allocator.f_prev, ref.allocator.f_prev)
    assert np.array_equal(auto.actuators.applied, ref.actuators.applied)
    for gen_a, gen_r in zip(auto.sensor_rngs, ref.sensor_rngs):
        assert gen_a.bit_generator.state == gen_r.bit_generator.state


def test_other_components_run_the_reference_loop_and_say_why():
    """The honest models (a slow current, real actuators, navigation sensors) and others."""
    system = models.paper_planar()
    for extra, why in (
            (HONEST_MODELS, "the sensors are not the ideal planar set"),
            ({"sensor_model": "navigation"}, "the sensors are not the ideal planar set"),
            ({"integrator": "semi_implicit_euler"}, "the plant's integrator is"),
            ({"substeps": 2}, "substeps = 2")):
        res = build(system, SimConfig(duration=0.05, **extra)).run()
        assert res.summary["loop"]["path"] == "reference"
        assert why in res.summary["loop"]["reason"], extra


class _Awake:
    """A user hook that runs at every tick."""

    def __init__(self):
        self.ticks = 0

    def on_start(self, loop):
        pass

    def on_tick(self, loop, k, t):
        self.ticks += 1

    def on_end(self, loop):
        pass


class _Asleep(_Awake):
    """A user hook that sleeps through the run (next_tick past the end)."""

    next_tick = 10**9


def test_a_hook_awake_during_the_ticks_runs_the_reference_loop():
    hook = _Awake()
    res = build(models.paper_planar(), SimConfig(duration=0.05)).run([hook])
    assert hook.ticks == 50
    assert res.summary["loop"]["path"] == "reference"
    assert "the hook _Awake runs at every tick" in res.summary["loop"]["reason"]


def test_a_sleeping_hook_keeps_the_compiled_ticks():
    hook = _Asleep()
    res = build(models.paper_planar(), SimConfig(duration=0.05)).run([hook])
    assert hook.ticks == 0 and res.summary["loop"]["path"] == "fast"


def test_the_guard_ends_a_compiled_run_as_it_ends_the_reference_one():
    """The guard trips (max_speed tiny): the same error, the same partial log."""
    ref, auto = _both(SimConfig(duration=1.0, max_speed=1e-4))
    assert ref.error is not None and str(auto.error) == str(ref.error)
    assert auto.summary["loop"] == {"path": "fast", "reason": ""}
    _assert_same_log(ref, auto)
    assert len(auto.log["t"]) == len(ref.log["t"]) < 1000


def test_progress_is_the_reference_loops():
    """Progress calls (every 1000 ticks) as the reference loop makes them, guard trip or not."""
    for cfg in (SimConfig(duration=2.5, max_speed=0.045), SimConfig(duration=2.5)):
        seen: list[int] = []
        build(models.paper_planar(), cfg).run(progress=seen.append)
        want: list[int] = []
        ref = build(models.paper_planar(), SimConfig(**{**cfg.__dict__, "loop": "reference"}))
        ref.run(progress=want.append)
        assert seen == want and sum(want) in (1000, 2000)


def test_a_faulted_run_is_compiled_between_the_fault_ticks_and_its_log_is_the_reference_loops():
    """A faulted run: the log and the fault reports equal bit for bit.

    A cable cut at 1 s, told 50 ms later (set_available, re-planned posture,
    set-point), and a thruster dead at 1.5 s never told.
    """
    from hctctrl.sim.faults import FaultHook, FaultSpec

    def hooks():
        return [FaultHook([FaultSpec("cable_1", 1.0, 0.05), FaultSpec("thruster_3", 1.5)])]

    ref, auto = _both(SimConfig(duration=2.5, settle=0.5), hooks)
    assert auto.summary["loop"] == {"path": "fast", "reason": ""}
    _assert_same_log(ref, auto)
    assert auto.summary["faults"] == ref.summary["faults"]
    assert [r["told"] for r in auto.summary["faults"]] == [True, False]
    assert np.all(auto.log["f_a_applied"][1001:, 4] == 0.0)  # cable_1 delivers nothing


def test_a_faulted_run_with_the_real_actuators_is_the_reference_loops():
    """The faulted run above on the perturbed truth with the thruster and winch models."""
    import json

    from hctctrl.sim.faults import FaultHook, FaultSpec

    def hooks():
        return [FaultHook([FaultSpec("cable_1", 1.0, 0.05), FaultSpec("thruster_3", 1.5)])]

    cfg = SimConfig(duration=2.0, settle=0.5, truth="perturbed", actuator_model="real")
    ref, auto = _both(cfg, hooks)
    assert auto.summary["loop"] == {"path": "fast", "reason": ""}
    _assert_same_log(ref, auto)
    # json: a NaN field (alpha_M before an infeasible posture) compares equal to itself
    assert json.dumps(auto.summary["faults"]) == json.dumps(ref.summary["faults"])
    assert np.all(auto.log["f_a_applied"][1600:, 2] == 0.0)  # thruster_3 delivers nothing


def test_allocations_the_compiled_tick_does_not_certify_take_the_general_path():
    """At 3000 N the requests leave F_q: Allocator.allocate's general path, the same log."""
    from hctctrl.sim.environment import ContactParams

    ref, auto = _both(SimConfig(duration=1.5, contact=ContactParams(force=3000.0)))
    assert auto.summary["loop"]["path"] == "fast"
    assert np.any(ref.log["status"] != 0) and not np.all(ref.log["feasible"])
    _assert_same_log(ref, auto)
    assert auto.summary["infeasible_ticks"] == ref.summary["infeasible_ticks"]


class _Mover:
    """At tick 700 starts a posture move (not compiled): the reference loop goes on."""

    next_tick = 700

    def on_start(self, loop):
        pass

    def on_tick(self, loop, k, t):
        loop.controller.move_posture(loop.controller.posture + 0.01, 0.2)
        self.next_tick = 10**9

    def on_end(self, loop):
        pass


def test_a_hook_that_leaves_a_component_not_compiled_hands_over_to_the_reference_loop():
    ref, auto = _both(SimConfig(duration=1.2), lambda: [_Mover()])
    loop = auto.summary["loop"]
    assert loop["path"] == "fast, then reference"
    assert "after tick 700 the controller is not the motion-force controller holding its " \
           "posture" in loop["reason"]
    _assert_same_log(ref, auto)


def test_a_method_replaced_on_a_component_runs_the_reference_loop():
    """A wrapped component method (a timer, a test double) must be called: no compiled ticks."""
    loop = build(models.paper_planar(), SimConfig(duration=0.05))
    calls: list[float] = []
    step = loop.plant.step

    def counted(applied, dt):
        calls.append(dt)
        return step(applied, dt)

    loop.plant.step = counted
    res = loop.run()
    assert len(calls) == 50
    assert res.summary["loop"]["path"] == "reference"
    assert "LightweightPlant.step is replaced on the instance" in res.summary["loop"]["reason"]


def test_loop_option_is_checked():
    with pytest.raises(ConfigurationError, match=r"SimConfig.loop = 'fast' is unknown; use one "
                                                 r"of \['auto', 'reference'\]"):
        SimConfig(loop="fast")
