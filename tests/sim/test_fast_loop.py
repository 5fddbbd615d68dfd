"""The compiled ticks (hctctrl.sim.fast_loop) against the reference loop: the same logs."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl import models
from hctctrl.exceptions import ConfigurationError
from hctctrl.sim.config import HONEST_MODELS, SimConfig
from hctctrl.sim.loop import build


def _both(cfg: SimConfig, hooks=()):
    """The run on the reference loop and with the loop's own choice (auto)."""
    system = models.paper_planar()
    ref = build(system, SimConfig(**{**cfg.__dict__, "loop": "reference"}), label="hct").run()
    auto = build(system, cfg, label="hct").run(list(hooks))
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
            (HONEST_MODELS, "the water current varies"),
            ({**HONEST_MODELS, "truth": "nominal"}, "the actuators are not first-order lags"),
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
    assert "the hook _Awake runs during the ticks" in res.summary["loop"]["reason"]


def test_a_sleeping_hook_keeps_the_compiled_ticks():
    hook = _Asleep()
    res = build(models.paper_planar(), SimConfig(duration=0.05)).run([hook])
    assert hook.ticks == 0 and res.summary["loop"]["path"] == "fast"


def test_an_event_the_ticks_do_not_handle_reruns_the_reference_loop_from_the_start():
    """The guard trips (max_speed tiny): the reference loop reruns; the same partial log."""
    cfg = SimConfig(duration=1.0, max_speed=1e-4)
    ref, auto = _both(cfg)
    assert ref.error is not None and auto.error is not None
    assert str(auto.error) == str(ref.error)
    loop = auto.summary["loop"]
    assert loop["path"] == "reference"
    assert "the compiled ticks stopped at tick" in loop["reason"]
    assert "divergence guard" in loop["reason"]
    _assert_same_log(ref, auto)
    assert len(auto.log["t"]) == len(ref.log["t"]) < 1000


def test_progress_counts_every_tick_once_after_a_rerun():
    """A rerun's progress does not count the compiled chunk twice.

    The guard trips after the first chunk: |qd| passes 0.045 between 1 s and 1.5 s.
    """
    cfg = SimConfig(duration=2.5, max_speed=0.045)
    seen: list[int] = []
    res = build(models.paper_planar(), cfg).run(progress=seen.append)
    assert "stopped at tick 1" in res.summary["loop"]["reason"]  # after 1000 ticks
    want: list[int] = []
    ref = build(models.paper_planar(), SimConfig(**{**cfg.__dict__, "loop": "reference"}))
    ref.run(progress=want.append)
    assert seen == want == [1000]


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
