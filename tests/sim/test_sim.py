"""The closed-loop simulator: integrators, plant, contact, Kalman filter, a short run."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hctctrl import models
from hctctrl.allocation import Allocator
from hctctrl.cli import main
from hctctrl.exceptions import SimulationError
from hctctrl.sim.actuators.lag import ActuatorParams, lag_bank
from hctctrl.sim.environment import ContactParams, CurrentParams, MovingContact
from hctctrl.sim.estimator import EstimatorParams, StateEstimator
from hctctrl.sim.frames import PLANAR
from hctctrl.sim.integrator import semi_implicit_euler
from hctctrl.sim.plants.base import PlantState
from hctctrl.sim.plants.lightweight import LightweightPlant
from hctctrl.sim.runner import SimConfig, run
from hctctrl.sim.sensors.ideal import SensorParams, ideal_sensors
from hctctrl.sim.task import CircleTask, TaskParams


def _oscillator_error(step, dt, t_end=2.0, w=3.0):
    def acc(q, qd):
        return -w * w * q

    q, qd = np.array([1.0]), np.array([0.0])
    for _ in range(int(round(t_end / dt))):
        q, qd = step(acc, q, qd, dt)
    return abs(q[0] - np.cos(w * t_end))


def test_semi_implicit_euler_order_of_accuracy():
    """Halving dt halves the error of q(t) = cos(w t): first order.

    RK4's order is tested on the model's compiled step (tests/sim/test_integrator_energy.py).
    """
    e1 = _oscillator_error(semi_implicit_euler, 2e-3)
    e2 = _oscillator_error(semi_implicit_euler, 1e-3)
    assert np.log2(e1 / e2) == pytest.approx(1.0, abs=0.2)


def test_plant_at_rest_holding_the_static_bias_stays_at_rest():
    system = models.paper_planar()
    q0 = np.array([25.0, 10.0, -0.175, 0.25, 0.0])
    f_a = Allocator(system).allocate(q0, system.bias(q0)).f_a
    bank = lag_bank(system, ActuatorParams())
    bank.reset(f_a)
    task = CircleTask(system.end_effector_position(q0) - np.array([0.0, 5.0]), TaskParams())
    contact = MovingContact(ContactParams(force=0.0, stiffness=1.0, damping=0.0), task.z_ref)
    assert Allocator(system).allocate(q0, system.bias(q0)).feasible
    plant = LightweightPlant(system, contact, CurrentParams())
    plant.reset(q0)
    for _ in range(2000):
        plant.step(bank.step(f_a, 1e-3, plant.state()), 1e-3)
    assert np.max(np.abs(plant.q - q0)) < 1e-8
    assert np.max(np.abs(plant.qd)) < 1e-8


def test_contact_force_matches_its_formula():
    task = CircleTask(np.array([0.0, 5.0]), TaskParams())
    p = ContactParams(stiffness=2000.0, damping=200.0, force=150.0)
    c = MovingContact(p, task.z_ref)
    t = 10.0
    z, zd = task.z_ref(t)
    x_e = np.array([0.3, z - 0.01])  # 1 cm higher than the reference: pressed in more
    v_e = np.array([0.0, zd + 0.02])
    expect = 2000.0 * (z + 150.0 / 2000.0 - x_e[1]) + 200.0 * (zd - v_e[1])
    assert c.force(t, x_e, v_e) == pytest.approx(expect)
    assert c.force(t, np.array([0.0, z + 1.0]), v_e) == 0.0  # off the pad: no pull


def test_kalman_filter_error_shrinks(rng):
    """A seeded noisy run of a moving system: the estimate converges from a 5 cm error."""
    n, dt = 5, 1e-3
    truth = np.array([25.0, 10.0, 0.1, 0.3, -0.2])
    est = StateEstimator(n, dt, truth + np.r_[0.05, -0.05, 0.02, 0.0, 0.0], 150.0,
                         EstimatorParams())
    pose, enc, force = ideal_sensors(SensorParams(), 2, PLANAR)
    vel = np.array([0.1, -0.05, 0.01, 0.02, 0.0])
    contact = PLANAR.force_vector(150.0)
    first = None
    for k in range(3000):
        truth = truth + dt * vel
        st = PlantState(k * dt, truth, vel, np.zeros(2), np.zeros(2), contact)
        est.predict(np.zeros(n))
        if k % 20 == 0:
            est.update(("pose",), pose.measure(st, rng))
        if k % 4 == 0:
            est.update(("encoders", "force"), np.r_[enc.measure(st, rng), force.measure(st, rng)])
        if k == 20:
            first = np.linalg.norm(est.q[:2] - truth[:2])
    final = np.linalg.norm(est.q[:2] - truth[:2])
    assert final < 0.2 * 0.0707 and final < first
    assert abs(est.force - 150.0) < 2.0
    assert np.linalg.norm(est.qd[:2] - vel[:2]) < 0.05


def test_actuators_lag_and_cables_never_push():
    system = models.paper_planar()
    bank = lag_bank(system, ActuatorParams())
    bank.reset(np.zeros(8))
    cmd = np.array([75.0, 0, 0, 0, -500.0, 500.0, 0, 0])
    f = bank.step(cmd, 0.05, PlantState(0.0, np.zeros(5), np.zeros(5), np.zeros(2), np.zeros(2),
                                        np.zeros(2)))
    assert f[0] == pytest.approx(75.0 * (1 - np.exp(-1.0)))
    assert f[4] == 0.0  # a cable commanded to push stays slack
    assert f[5] == pytest.approx(500.0 * (1 - np.exp(-0.5)))


def test_short_closed_loop_run_meets_loose_thresholds():
    """Three seconds of the circle with cables: force and path errors small, no infeasibility."""
    cfg = SimConfig(duration=5.0, settle=2.0, task=TaskParams(t_hold=1.0, t_ramp=2.0))
    res = run(models.paper_planar(), cfg, "hct")
    s = res.summary
    assert s["status"] == "completed"
    assert s["force_rms_error_N"] < 10.0
    assert s["position_rms_error_m"] < 0.05
    assert s["infeasible_ticks"] == 0
    assert res.log["t"].size == 5000


def test_divergence_stops_cleanly_with_a_partial_log():
    cfg = SimConfig(duration=3.0, max_speed=1e-6)
    res = run(models.paper_planar(), cfg, "hct")
    assert res.summary["status"].startswith("diverged: runaway velocity")
    assert isinstance(res.error, SimulationError)
    assert 0 < res.log["t"].size < 3000


def test_cli_simulate_writes_summary_and_figures(tmp_path):
    out = tmp_path / "run"
    rec = tmp_path / "rec.npz"
    assert main(["simulate", "--out", str(out), "--duration", "1.5", "--no-progress",
                 "--record", str(rec)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    for key in ("hct", "cable_free"):
        for field in ("force_rms_error_N", "position_rms_error_m", "max_force_error_N",
                      "infeasible_ticks", "saturated_ticks", "real_time_factor",
                      "allocation_median_us"):
            assert field in summary[key]
    for name in ("path.png", "force.png", "actuators_hct.png", "capability.png",
                 "log_hct.npz", "log_cable_free.npz"):
        assert (out / name).exists()
    data = np.load(rec)
    assert data["hct_J_aT"].shape == (1500, 5, 8)
    assert data["cable_free_J_aT"].shape == (1500, 5, 6)


_NO_COMPILE_IN_LOOP = """
import json
import sys
from hctctrl import models
from hctctrl.allocation import _compiled as alloc_kernels
from hctctrl.allocation import _tick as tick_kernels
from hctctrl.model import _compiled as model_kernels
from hctctrl.model import _compiled_dynamics as dynamics_kernels
from hctctrl.sim import _compiled as sim_kernels
from hctctrl.sim import _kalman as kalman_kernels
from hctctrl.sim import runner
from hctctrl.sim.actuators import _kernels as actuator_kernels

kernels = {f"{m.__name__}.{n}": getattr(m, n)
           for m in (model_kernels, dynamics_kernels, alloc_kernels, tick_kernels, sim_kernels,
                     kalman_kernels, actuator_kernels)
           for n in dir(m) if hasattr(getattr(m, n), "signatures")}
seen = {}

class Probe:
    def on_start(self, loop):  # every component is built; the first tick comes next
        seen.update({k: len(f.signatures) for k, f in kernels.items()})

    def on_tick(self, loop, k, t):
        pass

    def on_end(self, loop):
        pass

system = models.paper_planar() if sys.argv[1] == "hct" else models.paper_planar().without_cables()
honest = {"truth": "perturbed", "actuator_model": "real", "sensor_model": "navigation"}
runner.run(system, runner.SimConfig(duration=1.0, **(honest if sys.argv[2] == "honest" else {})),
           hooks=[Probe()])
print(json.dumps({k: [seen[k], len(f.signatures)] for k, f in kernels.items()}))
"""


@pytest.mark.parametrize("models_", ["ideal", "honest"])
@pytest.mark.parametrize("label", ["hct", "cable_free"])
def test_no_kernel_compiles_inside_the_timed_loop(label, models_):
    """A fresh interpreter: every kernel the loop calls was compiled (or loaded) before it.

    ``honest``: the models ``hctctrl simulate`` runs (perturbed truth, real
    actuators, navigation sensors), with the winch and Kalman kernels.
    """
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _NO_COMPILE_IN_LOOP, label, models_], check=True,
                         capture_output=True, text=True).stdout
    counts = json.loads(out.strip().splitlines()[-1])
    assert len(counts) >= 8
    grew = {k: v for k, v in counts.items() if v[1] != v[0]}
    assert not grew, f"compiled inside the loop (before, after): {grew}"
    used = [k for k in counts
            if k.endswith(("._tick.tick_at", "._compiled_dynamics.terms", ".motion_force_law"))]
    assert len(used) == 3 and all(counts[k][0] >= 1 for k in used)  # compiled before the loop
