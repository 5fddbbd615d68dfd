"""Realistic actuator models: thrust map, dead band, slew, lag; winch tension loop; gains."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hctctrl import models
from hctctrl.model import HCTSystem, ThrusterDynamics, WinchDynamics
from hctctrl.sim.actuators.joint_motor import JointMotorParams
from hctctrl.sim.actuators.real import Gained, real_bank
from hctctrl.sim.actuators.thruster import ThrusterModel
from hctctrl.sim.actuators.winch import WinchModel, WinchParams
from hctctrl.sim.plants.base import PlantState


def _state(q, qd=None, t=0.0):
    q = np.asarray(q, dtype=float)
    qd = np.zeros_like(q) if qd is None else np.asarray(qd, dtype=float)
    return PlantState(t, q, qd, np.zeros(2), np.zeros(2), np.zeros(2))


def _run(model, command, seconds, dt=1e-3, state=None):
    state = state if state is not None else _state(np.zeros(5))
    out = []
    for _k in range(int(round(seconds / dt))):
        out.append(model.step(np.asarray(command, dtype=float), dt, state).copy())
    return np.array(out)


def test_thruster_static_map_is_asymmetric_and_inverted_by_the_driver():
    """Full reverse gives -75 N, forward 75 N needs only sqrt(0.8) of full speed."""
    lo, hi = np.full(2, -75.0), np.full(2, 75.0)
    th = ThrusterModel(lo, hi, [ThrusterDynamics()] * 2)
    assert th.k_rev == pytest.approx([75.0, 75.0]) and th.k_fwd == pytest.approx([93.75] * 2)
    assert th.speed_for(np.array([75.0, -75.0])) == pytest.approx([math.sqrt(0.8), -1.0])
    th.reset(np.zeros(2))
    out = _run(th, [40.0, -40.0], 2.0)
    assert out[-1] == pytest.approx([40.0, -40.0], rel=1e-6)  # settled: the map is exact


def test_thruster_dead_band_slew_and_lag():
    p = ThrusterDynamics()
    lo, hi = np.full(1, -75.0), np.full(1, 75.0)
    th = ThrusterModel(lo, hi, [p])
    th.reset(np.zeros(1))
    # dead band: 6.25 % of the command is (0.0625)^2 * 93.75 = 0.366 N of thrust
    assert _run(th, [0.3], 1.0)[-1, 0] == 0.0
    assert _run(th, [0.5], 2.0)[-1, 0] == pytest.approx(0.5, rel=1e-6)
    # slew: from rest to full forward, the speed command moves at most 4 per second
    th.reset(np.zeros(1))
    _run(th, [75.0], 0.1)
    assert th.u_slew[0] == pytest.approx(0.4, abs=1e-9)
    # lag: with the slew limit out of the way, 63 % of the speed step after tau
    fast = ThrusterModel(lo, hi, [dataclasses.replace(p, slew_rate=1e9)])
    fast.reset(np.zeros(1))
    _run(fast, [75.0], p.time_constant)
    assert fast.speed[0] / math.sqrt(0.8) == pytest.approx(1 - math.exp(-1), abs=2e-3)


def test_gained_model_scales_the_thrust():
    th = ThrusterModel(np.full(2, -75.0), np.full(2, 75.0), [ThrusterDynamics()] * 2)
    g = Gained(th, np.array([1.1, 0.9]))
    assert g.reset(np.array([50.0, -50.0])) == pytest.approx([55.0, -45.0])


def _winch(ea=1.4e6, substeps=4, **kw):
    """The paper's system with every cable's winch set to ``WinchDynamics(ea, **kw)``."""
    desc = models.paper_planar().description
    winch = WinchDynamics(axial_stiffness=ea, **kw)
    cables = tuple(dataclasses.replace(c, winch=winch) for c in desc.cables)
    system = HCTSystem(dataclasses.replace(desc, cables=cables))
    return system, WinchModel(system, WinchParams(substeps=substeps))


def test_winch_starts_at_the_commanded_tension_and_tracks_a_step():
    system, w = _winch()
    q = np.array([25.0, 10.0, -0.175, 0.25, 0.0])
    st = _state(q)
    w.reset(np.array([200.0, 200.0]))
    first = w.step(np.array([200.0, 200.0]), 1e-3, st)
    assert first == pytest.approx([200.0, 200.0], abs=1e-6)
    out = _run(w, [600.0, 300.0], 1.0, state=st)
    assert out[-1] == pytest.approx([600.0, 300.0], rel=0.01)
    # finite bandwidth: not there after 10 ms; within 2 % for good after about 0.3 s
    assert abs(out[9, 0] - 600.0) > 100.0
    outside = np.nonzero(np.abs(out[:, 0] - 600.0) > 12.0)[0]
    assert 0.05 < (outside[-1] + 1) * 1e-3 < 0.5
    assert np.all(out >= 0.0)


def test_winch_natural_frequency_matches_the_hand_formula():
    """P-only loop (no D, no I, no friction): omega_n = sqrt(EA r^2 (1 + K_p) / (L0 J))."""
    system, w = _winch(kd=0.0, ki=0.0, friction=0.0, substeps=20)
    q = np.array([25.0, 10.0, -0.175, 0.25, 0.0])
    st = _state(q)
    w.reset(np.array([300.0, 300.0]))
    w.step(np.array([300.0, 300.0]), 1e-4, st)
    l0 = w.free[0]
    out = _run(w, [350.0, 300.0], 0.5, dt=1e-4, state=st)[:, 0] - 350.0
    crossings = np.where(np.diff(np.sign(out)) != 0)[0]
    period = 2 * np.mean(np.diff(crossings)) * 1e-4
    p = system.description.cables[0].winch
    expect = math.sqrt(p.axial_stiffness * p.drum_radius**2 * (1 + p.kp) / (l0 * p.inertia))
    assert 2 * math.pi / period == pytest.approx(expect, rel=0.02)


def test_winch_pays_out_as_the_vehicle_moves_away_and_never_pushes():
    system, w = _winch()
    q = np.array([25.0, 10.0, -0.175, 0.25, 0.0])
    w.reset(np.array([300.0, 300.0]))
    dt = 1e-3
    errs = []
    for k in range(2000):  # the vehicle moves +x at 0.2 m/s: cable 1 lengthens, cable 2 shortens
        qk = q + np.array([0.2 * k * dt, 0, 0, 0, 0])
        out = w.step(np.array([300.0, 300.0]), dt, _state(qk, [0.2, 0, 0, 0, 0]))
        errs.append(out.copy() - 300.0)
    errs = np.array(errs)
    assert np.max(np.abs(errs[1000:])) < 5.0  # tracks once the winch has caught up
    w2 = _winch()[1]
    w2.reset(np.array([50.0, 50.0]))
    out = _run(w2, [-500.0, 0.0], 1.0, state=_state(q))
    assert np.all(out >= 0.0)


def test_real_bank_on_the_paper_system():
    system = models.paper_planar()
    bank = real_bank(system, WinchParams(), JointMotorParams())
    lo, hi = system.actuator_bounds()
    f0 = np.clip(np.zeros(system.n_a) + 30.0, lo, hi)
    bank.reset(f0)
    st = _state(np.array([25.0, 10.0, -0.175, 0.25, 0.0]))
    for _ in range(3000):
        out = bank.step(f0, 1e-3, st)
    assert out == pytest.approx(f0, rel=1e-3)
    free = real_bank(system.without_cables(), WinchParams(), JointMotorParams())
    assert len(free.parts) == 2


def test_winch_cable_lengths_match_the_models_geometry_and_their_rate():
    """The compiled lengths equal HCTSystem.cable_directions'; the rate is d/dt of the length."""
    system, w = _winch()
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = np.array([25.0, 10.0, -0.175, 0.25, 0.0]) + rng.normal(0, [1.0, 1.0, 0.3, 0.3, 0.3])
        qd = rng.normal(0, 0.5, 5)
        length, rate = w.lengths(q, qd)
        _, expect = system.cable_directions(q)
        assert length == pytest.approx(expect, rel=1e-12)
        h = 1e-6
        ahead, _ = w.lengths(q + h * qd, qd)
        behind, _ = w.lengths(q - h * qd, qd)
        assert rate == pytest.approx((ahead - behind) / (2 * h), rel=1e-6, abs=1e-9)


def test_actuator_dynamics_come_from_the_description_per_actuator():
    """A thruster and a cable with their own dynamics: the bank's models read them, per entry."""
    desc = models.paper_planar().description
    th = list(desc.thrusters)
    th[2] = dataclasses.replace(th[2], dynamics=ThrusterDynamics(reverse_ratio=0.5,
                                                                 time_constant=0.3))
    cb = list(desc.cables)
    cb[1] = dataclasses.replace(cb[1], winch=WinchDynamics(axial_stiffness=2.0e6))
    system = HCTSystem(dataclasses.replace(desc, thrusters=tuple(th), cables=tuple(cb)))
    bank = real_bank(system, WinchParams(), JointMotorParams())
    thrusters = dict((sl.start, m) for sl, m in bank.parts)[system.thrusters.start]
    assert thrusters.tau == pytest.approx([0.1, 0.1, 0.3, 0.1])
    # full reverse is the allowed -75 N; forward 75 N is (75 / (75 / 0.5)) = 0.5 of K_f
    assert thrusters.k_rev[2] == pytest.approx(75.0) and thrusters.k_fwd[2] == pytest.approx(150.0)
    winches = dict((sl.start, m) for sl, m in bank.parts)[system.cables.start]
    assert winches.ea == pytest.approx([1.4e6, 2.0e6])


def test_winch_stiffness_sets_the_stretch():
    """At a held tension the paid-out length is L EA / (EA + T): a stiffer rope stretches less."""
    q = np.array([25.0, 10.0, -0.175, 0.25, 0.0])
    stretch = []
    for ea in (1.0e6, 4.0e6):
        _, w = _winch(ea=ea)
        w.reset(np.array([500.0, 500.0]))
        w.step(np.array([500.0, 500.0]), 1e-3, _state(q))
        length, _ = w.lengths(q, np.zeros(5))
        stretch.append(length[0] - w.free[0])
        assert length[0] - w.free[0] == pytest.approx(length[0] * 500.0 / (ea + 500.0), rel=1e-3)
    assert stretch[0] == pytest.approx(4.0 * stretch[1], rel=0.01)


def test_actuator_models_keep_constants_in_model_and_what_a_step_writes_in_data():
    """A step writes only ``data`` (and the output); the same model and data give the same step."""
    system, w = _winch()
    th = ThrusterModel(np.full(3, -75.0), np.full(3, 75.0), [ThrusterDynamics()] * 3)
    rng = np.random.default_rng(4)
    state = _state(system.default_configuration(), rng.normal(0.0, 0.05, system.n_q))
    for act, n in ((w, system.n_c), (th, 3)):
        act.reset(np.full(n, 200.0 if act is w else 20.0))
        act.step(np.full(n, 300.0 if act is w else 30.0), 1e-3, state)
        model, data = act.model.copy(), act.data.copy()
        cmd = rng.uniform(0.0, 400.0, n) if act is w else rng.uniform(-80.0, 80.0, n)
        first = act.step(cmd, 1e-3, state).copy()
        assert act.model.tobytes() == model.tobytes()  # constants: never written by a step
        assert act.data.tobytes() != data.tobytes()  # the step's state moved
        act.data[:] = data  # back to the data before the step: the same step again
        assert act.step(cmd, 1e-3, state).tobytes() == first.tobytes()
    assert w.model["ea"] == pytest.approx([1.4e6] * system.n_c)
    assert list(w.data.dtype.names) == ["free", "omega", "integ", "tension", "length", "rate"]
    assert th.model["k_fwd"] == pytest.approx([93.75] * 3)
    assert list(th.data.dtype.names) == ["u_slew", "speed", "alpha"]
