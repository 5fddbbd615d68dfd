"""The spatial closed loop: frame, task, posture search, compiled law, a short run and the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hctctrl import models
from hctctrl.capability import end_effector_force_set
from hctctrl.cli import main
from hctctrl.model.collision import check_collisions
from hctctrl.sim.components import spatial_components
from hctctrl.sim.config import SimConfig
from hctctrl.sim.controller import law_gains
from hctctrl.sim.frames import SPATIAL
from hctctrl.sim.runner import run
from hctctrl.sim.task import CircleTask, TaskParams, capable_posture


def links_in_vehicle_box(system, q):
    return list(check_collisions(system, q).with_vehicle)


def test_frame_and_circle_reference():
    """The circle lies in the horizontal plane through the start.

    Velocity and acceleration are the time derivatives of the position (central differences).
    """
    start = np.array([1.0, 2.0, 3.0])
    task = CircleTask(start, TaskParams(radius=0.5, period=10.0, t_hold=0.5, t_ramp=1.0),
                      SPATIAL)
    assert np.allclose(task.reference(0.0)[0], start)
    h = 1e-5
    for t in (0.7, 1.2, 3.0):
        ref = task._reference(t)
        d1 = (task._reference(t + h)[0] - task._reference(t - h)[0]) / (2 * h)
        d2 = (task._reference(t + h)[1] - task._reference(t - h)[1]) / (2 * h)
        assert np.allclose(ref[1], d1, atol=1e-6) and np.allclose(ref[2], d2, atol=1e-5)
        assert ref[0, 2] == 3.0 and np.hypot(*(ref[0, :2] - [0.5, 2.0])) == pytest.approx(0.5)
    assert SPATIAL.along_s(np.array([0.0, 0.0, -7.0])) == 7.0
    assert np.array_equal(SPATIAL.force_vector(2.0), [0.0, 0.0, -2.0])


def test_spatial_law_matches_its_formula(rng):
    """The compiled 3-D law against its formula in numpy.

    ``qdd = J# (a - Jdot qd) + (I - J# J) p`` and ``f_q = M qdd + n + J^T f_e^d``.
    """
    from hctctrl.sim import _compiled

    n = 9
    q, qd = rng.normal(size=n), rng.normal(size=n)
    mm = rng.normal(size=(n, n))
    mm = mm @ mm.T + n * np.eye(n)
    nonlin, x_e, jd = rng.normal(size=n), rng.normal(size=3), rng.normal(size=3)
    j_e = rng.normal(size=(3, n))
    ref = rng.normal(size=(3, 3))
    w_inv = rng.uniform(0.1, 1.0, n)
    posture, kp_vec = rng.normal(size=n), rng.uniform(0.0, 4.0, n)
    from hctctrl.sim.controller import ControllerParams

    params = ControllerParams()
    gains = law_gains(params, 150.0)
    f_meas, integral, dt = 140.0, 3.0, 1e-3
    qdd, f_q = np.empty(n), np.empty(n)
    new_int = _compiled.motion_force_law(
        q, qd, f_meas, ref, mm, nonlin, x_e, j_e, jd, gains, dt, w_inv, posture, kp_vec,
        integral, qdd, f_q)
    err = f_meas - 150.0
    assert new_int == pytest.approx(integral + err * dt)
    v = j_e @ qd
    a = ref[2] + params.kd * (ref[1] - v)
    a[:2] += params.kp * (ref[0, :2] - x_e[:2])
    a[2] += params.kf * err + params.ki * new_int
    p = kp_vec * (posture - q) - params.kd_posture * qd
    w = np.diag(w_inv)
    pinv = w @ j_e.T @ np.linalg.inv(j_e @ w @ j_e.T)
    qdd_ref = pinv @ (a - jd) + (np.eye(n) - pinv @ j_e) @ p
    assert np.allclose(qdd, qdd_ref, atol=1e-9)
    assert np.allclose(f_q, mm @ qdd_ref + nonlin + j_e.T @ np.array([0.0, 0.0, -150.0]))


def test_vehicle_box_check():
    system = models.spatial_example()
    q = system.default_configuration().copy()
    assert links_in_vehicle_box(system, q) == []
    q[7] = -2.9  # shoulder pitch folds the upper arm back over the vehicle
    assert "upper_arm" in links_in_vehicle_box(system, q)


def test_spatial_posture_holds_the_force_with_cables_only():
    """The chosen posture's F_e (checked directly) holds 150 N up with cables, not without."""
    system = models.spatial_example()
    params = TaskParams()
    q, alpha = capable_posture(system, system.default_configuration().copy(), 150.0,
                               params, frame=SPATIAL)
    lo, hi = end_effector_force_set(system, q).ray_range(SPATIAL.s)
    assert hi == pytest.approx(alpha) and lo <= 150.0 <= hi
    assert end_effector_force_set(system, q).contains(np.zeros(3))
    assert not links_in_vehicle_box(system, q)
    free = system.without_cables()
    q_f, alpha_f = capable_posture(free, free.default_configuration().copy(), 150.0,
                                   params, frame=SPATIAL)
    assert alpha_f < 150.0  # thrusters only cannot lift 150 N at any searched posture


def test_short_spatial_run_hct_against_thrusters_only():
    """HCT holds the task; every infeasible tick is in the filter's start transient.

    The default spatial filter has the disturbance state, whose prior (0.05
    (m/s^2)^2 per entry) lets the first pose samples' noise move ``a_d``: the
    sway command swings by about 100 N around 0.1-0.2 s (about 60 ticks
    infeasible on this run); none after 0.3 s.
    """
    cfg = SimConfig(duration=5.0, settle=3.0, task=TaskParams(t_hold=1.0, t_ramp=1.5))
    sysm = models.spatial_example()
    hct = run(sysm, cfg, "hct", components=spatial_components())
    s = hct.summary
    assert s["status"] == "completed"
    # the summary names the sensors the run had, the DVL and gyro of the spatial default too
    assert s["models"]["sensor_set"] == ["pose", "encoders", "force", "dvl", "gyro"]
    assert np.all(hct.log["t"][~hct.log["feasible"]] < 0.3)
    assert s["force_rms_error_N"] < 5.0 and s["position_rms_error_m"] < 0.03
    assert hct.log["x_e"].shape == (5000, 3)
    free = run(sysm.without_cables(), cfg, "cable_free", components=spatial_components())
    # the capability says it cannot lift 150 N: every tick asks for the impossible
    assert free.summary["alpha_max_start_N"] < 150.0
    assert free.summary["infeasible_ticks"] > 0.9 * 5000


def test_cli_simulate_spatial(tmp_path):
    out = tmp_path / "spatial"
    assert main(["simulate", "--model", "spatial_example", "--out", str(out), "--duration", "1.0",
                 "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    planar_keys = {"force_rms_error_N", "position_rms_error_m", "infeasible_ticks",
                   "real_time_factor", "allocation_median_us"}
    for key in ("hct", "cable_free"):
        assert planar_keys <= set(summary[key])
    for name in ("path.png", "force.png", "capability.png", "force_sets.png", "log_hct.npz"):
        assert (out / name).exists()


def test_spatial_posture_search_rejects_link_link_collisions():
    """Every posture where two links overlap is rejected, not only vehicle-box hits.

    The grid holds folded arms (joints at -pi, 0, pi); the winner is collision-free.
    """
    import itertools

    from hctctrl.sim.task import collision_free, search_posture

    system = models.spatial_example()
    params = TaskParams(joint_limit=np.pi)
    q0 = system.default_configuration().copy()
    found = search_posture(system, q0, 150.0, params, 3, SPATIAL, collision_free=collision_free)
    links_only = colliding = 0
    for pitch, *joints in itertools.product(np.linspace(-0.35, 0.35, 3),
                                            *[np.linspace(-np.pi, np.pi, 3)] * 3):
        q = q0.copy()
        q[4], q[6:] = pitch, joints
        report = check_collisions(system, q)
        colliding += not report.free
        links_only += bool(report.between_links) and not report.with_vehicle
    assert links_only > 0  # the grid has postures only the link-link check catches
    assert found.rejected_collision == colliding
    assert check_collisions(system, found.q).free


def test_short_work_class_run_completes():
    """The 12-coordinate, 18-actuator work-class example closes the loop.

    The posture search varies pitch and the first three joints; the wrist is held.
    """
    cfg = SimConfig(duration=2.0, settle=1.5, task=TaskParams(t_hold=1.0, t_ramp=0.5))
    res = run(models.work_class(), cfg, "hct", components=spatial_components())
    s = res.summary
    assert s["status"] == "completed"
    assert s["infeasible_ticks"] == 0
    assert abs(res.log["force"][-1] - 150.0) < 10.0
    assert res.log["q"].shape == (2000, 12)
    q0 = np.array(s["posture"])
    start = models.work_class().default_configuration()
    np.testing.assert_array_equal(q0[9:], start[9:])  # the wrist kept its start angles


@pytest.mark.parametrize(("n", "ne"), [(5, 2), (9, 3), (8, 4), (12, 6)])
def test_law_for_any_task_dimension(rng, n, ne):
    """One law for every n_e (the planar 2, the spatial 3, others) against the pseudo-inverse."""
    from hctctrl.sim import _compiled
    from hctctrl.sim.controller import ControllerParams

    q, qd = rng.normal(size=n), rng.normal(size=n)
    mm = rng.normal(size=(n, n))
    mm = mm @ mm.T + n * np.eye(n)
    nonlin, x_e, jd = rng.normal(size=n), rng.normal(size=ne), rng.normal(size=ne)
    j_e = rng.normal(size=(ne, n))
    ref = rng.normal(size=(3, ne))
    w_inv, posture, kp_vec = rng.uniform(0.1, 1.0, n), rng.normal(size=n), rng.uniform(0, 4, n)
    params = ControllerParams()
    qdd, f_q = np.empty(n), np.empty(n)
    new_int = _compiled.motion_force_law(q, qd, 140.0, ref, mm, nonlin, x_e, j_e, jd,
                                         law_gains(params, 150.0), 1e-3, w_inv, posture, kp_vec,
                                         3.0, qdd, f_q)
    a = ref[2] + params.kd * (ref[1] - j_e @ qd)
    a[:-1] += params.kp * (ref[0, :-1] - x_e[:-1])
    a[-1] += params.kf * (140.0 - 150.0) + params.ki * new_int
    p = kp_vec * (posture - q) - params.kd_posture * qd
    w = np.diag(w_inv)
    pinv = w @ j_e.T @ np.linalg.inv(j_e @ w @ j_e.T)
    qdd_ref = pinv @ (a - jd) + (np.eye(n) - pinv @ j_e) @ p
    assert np.allclose(qdd, qdd_ref, atol=1e-9)
    fe = np.zeros(ne)
    fe[-1] = -150.0
    assert np.allclose(f_q, mm @ qdd_ref + nonlin + j_e.T @ fe)


@pytest.mark.parametrize("ne", [1, 2, 3, 5])
def test_small_spd_solve_is_cholesky_of_the_upper_triangle(rng, ne):
    """Solves A y = r from A's upper triangle only (the lower is never read); U over it."""
    from hctctrl.sim import _compiled

    b = rng.normal(size=(ne, ne))
    a = b @ b.T + ne * np.eye(ne)
    r = rng.normal(size=ne)
    m = np.triu(a) + np.tril(np.full((ne, ne), np.nan), -1)  # NaN below: must not be read
    y = np.empty(ne)
    _compiled._solve_small_spd(m, r, y)
    np.testing.assert_allclose(y, np.linalg.solve(a, r), rtol=1e-12, atol=1e-12)
    u = np.triu(m)
    np.testing.assert_allclose(u.T @ u, a, rtol=1e-12, atol=1e-12)
