"""The supervisor: each transition on a scripted case, its capability estimate against an LP."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from hctctrl import models
from hctctrl.allocation import AllocationStatus
from hctctrl.exceptions import ConfigurationError
from hctctrl.sim.controller_base import ReplanningController
from hctctrl.sim.frames import PLANAR
from hctctrl.sim.supervisor import (
    LOWERED,
    NOMINAL,
    RETREAT,
    SupervisedController,
    SupervisorParams,
    supervisor_priorities,
)
from hctctrl.sim.supervisor_capability import estimate_capability

S = np.array([0.0, -1.0])


def _task_posture():
    """A posture of the paper system, cable-free, with alpha_M about 200 N along s.

    The scripted cases below are written for that capability (150 N fits, 60 N more
    weight makes it not fit); the search runs without a collision check, because the
    capsule check's best posture holds about 140 N only, and what is tested here is the
    supervisor's state machine, not the posture.
    """
    from hctctrl.sim.task import TaskParams, search_posture
    sys_ = models.paper_planar().without_cables()
    found = search_posture(sys_, sys_.default_configuration().copy(), 150.0, TaskParams(),
                           collision_free=lambda system, q: True)
    assert found.alpha_max > 180.0
    return sys_, found.q, found.alpha_max


class _Inner:
    """A scripted inner controller: records what the supervisor hands it."""

    def __init__(self, n: int) -> None:
        self.force, self.posture, self.mm = 0.0, np.zeros(n), np.eye(n)
        self.last_acc, self.refreshed, self.contact_gain = np.zeros(n), False, np.zeros(n)
        self.calls: list[tuple[float, np.ndarray]] = []
        self.observed = 0

    goal: np.ndarray | None = None  # a move in progress: it has just started

    @property
    def posture_goal(self) -> np.ndarray:
        return (self.goal if self.goal is not None else self.posture).copy()

    def set_force(self, force: float) -> None:
        self.force = float(force)

    def set_posture(self, target: np.ndarray) -> bool:
        cancelled, self.goal = self.goal is not None, None
        self.posture = np.array(target, dtype=float)
        return cancelled

    def move_posture(self, goal: np.ndarray, duration: float, dt: float = 1e-3) -> None:
        self.goal = np.array(goal, dtype=float)

    def step(self, q, qd, force, ref, dt, disturbance):
        self.calls.append((float(force), np.array(ref)))
        return np.zeros(len(q))

    def observe(self, allocation) -> None:
        self.observed += 1


class _Alloc:
    def __init__(self, n_a: int) -> None:
        self.available = np.ones(n_a, dtype=bool)


class _Answer:
    def __init__(self, feasible: bool, f_q=None, achieved=None) -> None:
        self.feasible = feasible
        self.status = AllocationStatus.OPTIMAL if feasible else AllocationStatus.LEAST_SQUARES
        self.f_q = np.zeros(5) if f_q is None else f_q
        self.achieved = self.f_q if achieved is None else achieved


def _short_along_force(sys_, q, by: float) -> _Answer:
    """An infeasible answer that misses the request by ``by`` N of force along s.

    The miss is ``by J_e^T s``: lowering the force by ``by`` would take it back.
    """
    f_q = np.array([10.0, 50.0, 5.0, 3.0, 2.0])
    return _Answer(False, f_q, f_q - by * (sys_.end_effector_jacobian(q).T @ S))


def _supervisor(force: float, **kw):
    sys_, q0, alpha = _task_posture()
    inner = _Inner(sys_.n_q)
    inner.force, inner.posture = force, q0.copy()  # it holds the posture it starts at
    sup = SupervisedController(inner, sys_, _Alloc(sys_.n_a), PLANAR, force,
                               SupervisorParams(**kw), 1e-3)
    return sys_, q0, alpha, inner, sup


def _ticks(sup, q, n, dist=None, feasible=True, answer=None, ref_at=None):
    ref = np.zeros((3, 2))
    ref[0] = sup.system.end_effector_position(q)
    for _ in range(n):
        if ref_at is not None:  # a moving task reference: position, velocity at t
            ref = ref_at(int(sup.state[0]["tick"]) * 1e-3)
        sup.step(q, np.zeros(len(q)), 0.0, ref, 1e-3, dist)
        sup.observe(answer if answer is not None else _Answer(feasible))


def _lp_alpha_max(sys_, q, h, available):
    """The largest alpha with J_a^T f = h + alpha J_e^T s, f within its bounds (scipy's LP)."""
    lo, hi = sys_.actuator_bounds()
    lo, hi = np.where(available, lo, 0.0), np.where(available, hi, 0.0)
    jat = sys_.actuation_matrix(q)
    v = sys_.end_effector_jacobian(q).T @ S
    live = np.abs(jat * (hi - lo)).sum(axis=1) > 0  # rows some actuator reaches (the face)
    a_eq = np.hstack([jat[live], -v[live, None]])
    c = np.zeros(sys_.n_a + 1)
    c[-1] = -1.0
    res = linprog(c, A_eq=a_eq, b_eq=h[live], bounds=[*zip(lo, hi), (None, None)],
                  method="highs")
    assert res.status == 0
    return float(res.x[-1])


def test_the_estimate_is_the_lp_alpha_max_with_the_disturbance_and_on_the_face():
    sys_, q0, _ = _task_posture()
    rng = np.random.default_rng(3)
    w_d = rng.normal(0.0, [10.0, 20.0, 5.0, 5.0, 2.0])
    full = np.ones(sys_.n_a, dtype=bool)
    est = estimate_capability(sys_, q0, full, w_d, S)
    assert not est.on_face and est.rank == sys_.n_q
    assert est.alpha_max == pytest.approx(_lp_alpha_max(sys_, q0, sys_.bias(q0) - w_d, full),
                                          rel=1e-6)
    no_joint_2 = full.copy()
    no_joint_2[sys_.actuator_names.index("joint_2")] = False
    face = estimate_capability(sys_, q0, no_joint_2, w_d, S)  # F_q flat: rank 4 of 5
    assert face.on_face and face.rank == sys_.n_q - 1 and np.isfinite(face.alpha_max)
    assert face.alpha_max == pytest.approx(
        _lp_alpha_max(sys_, q0, sys_.bias(q0) - w_d, no_joint_2), rel=1e-6)


def test_nominal_stays_nominal_when_the_task_fits():
    _, q0, alpha, inner, sup = _supervisor(0.5 * 150.0)
    _ticks(sup, q0, 200)
    assert sup.mode == "nominal" and sup.transitions == []
    assert inner.force == pytest.approx(75.0) and inner.observed == 200


def test_nominal_to_lowered_lowers_the_set_point_to_what_fits_with_the_margin():
    sys_, q0, _, inner, sup = _supervisor(150.0)
    w_d = np.zeros(sys_.n_q)
    w_d[1] = 60.0  # 60 N more weight than the model: less left for the task
    dist = np.linalg.solve(inner.mm, w_d)  # the filter's a_d with M = I here
    _ticks(sup, q0, int(0.5 / 1e-3) + 1, dist)  # the low-pass has seen it for tau
    target = 0.9 * estimate_capability(sys_, q0, sup.allocator.available,
                                       sup.disturbance_force, S).alpha_max
    assert target < 150.0
    _ticks(sup, q0, 3000, dist)
    assert sup.mode == "lowered"
    (tr,) = [tr for tr in sup.transitions if tr["to"] == "lowered"][:1]
    assert tr["from"] == "nominal" and "does not fit" in tr["reason"] and tr["t_s"] > 0
    assert inner.force == pytest.approx(0.9 * sup.state[0]["alpha_max"], rel=1e-6)
    assert sup.state[0]["mode"] == LOWERED


def test_lowered_back_to_nominal_when_the_capability_has_returned_for_the_hold():
    """Down at once, up on evidence: the task force back only once it has fitted for hold."""
    sys_, q0, _, inner, sup = _supervisor(150.0, tau=0.01)
    dist = np.zeros(sys_.n_q)
    dist[1] = 80.0
    _ticks(sup, q0, 500, dist)
    assert sup.mode == "lowered"
    low = float(sup.state[0]["target"])
    assert low < 0.9 * 150.0
    _ticks(sup, q0, 1500, np.zeros(sys_.n_q))  # fits again, but for less than hold (2 s)
    assert sup.mode == "lowered" and inner.force == pytest.approx(low, rel=1e-9)
    _ticks(sup, q0, 600, np.zeros(sys_.n_q))
    assert sup.mode == "nominal"
    assert [tr["to"] for tr in sup.transitions] == ["lowered", "nominal"]
    assert "fits again" in sup.transitions[-1]["reason"]
    assert 2.0 <= sup.transitions[-1]["t_s"] - 0.5 <= 2.1
    _ticks(sup, q0, 20000)  # raised again at rate_up, to the task force
    assert inner.force == pytest.approx(150.0) and sup.state[0]["mode"] == NOMINAL


def test_an_infeasible_allocator_lowers_the_set_point_further():
    sys_, q0, _, inner, sup = _supervisor(60.0, grace=0.0)
    # fits by the estimate, yet never allocated: 20 N along s missed, at most 5 % (3 N) a time
    _ticks(sup, q0, 700, answer=_short_along_force(sys_, q0, 20.0))
    assert sup.mode == "lowered"
    assert "infeasible" in sup.transitions[0]["reason"]
    assert sup.state[0]["learnt"] == pytest.approx(0.05 * 60.0)


def test_a_miss_the_force_does_not_reach_takes_nothing_off():
    """Infeasible across s (the vehicle's x): lowering the force would not help."""
    sys_, q0, _, inner, sup = _supervisor(60.0, grace=0.0)
    f_q = np.array([10.0, 50.0, 5.0, 3.0, 2.0])
    across = f_q.copy()
    across[0] -= 15.0  # 15 N of surge missed; J_e^T s has no x part (s is vertical)
    assert (sys_.end_effector_jacobian(q0).T @ S)[0] == pytest.approx(0.0, abs=1e-12)
    _ticks(sup, q0, 1000, answer=_Answer(False, f_q, across))  # two windows
    assert sup.mode == "nominal" and sup.transitions == [] and sup.state[0]["learnt"] == 0.0
    _ticks(sup, q0, 600, answer=_short_along_force(sys_, q0, 2.0))  # 2 N along s is
    assert sup.mode == "lowered" and sup.state[0]["learnt"] == pytest.approx(2.0)


def test_retreat_when_what_fits_is_too_little_backs_the_tip_away_along_the_normal():
    sys_, q0, _, inner, sup = _supervisor(150.0, tau=0.01)
    dist = np.zeros(sys_.n_q)
    dist[1] = 400.0  # far more weight than the thrusters can lift with a task
    _ticks(sup, q0, 900, dist)  # too little fits, for less than dwell (1 s): lowered
    assert sup.mode == "lowered" and sup.state[0]["target"] < 0.1 * 150.0
    _ticks(sup, q0, 200, dist)
    assert sup.mode == "retreat" and sup.state[0]["mode"] == RETREAT
    assert "contact given up" in sup.transitions[-1]["reason"]
    assert "for 1 s" in sup.transitions[-1]["reason"]
    assert inner.force == 0.0
    n0 = len(inner.calls)
    _ticks(sup, q0, 2500, dist)  # the retreat's 2 s and a little more
    f_virtual, ref = inner.calls[-1]
    tip = sys_.end_effector_position(q0)
    # the reference moved retreat_distance along -s (down, z grows), and the force loop
    # reads the spring that pulls the tip there
    assert ref[0, 1] - tip[1] == pytest.approx(0.3)
    assert f_virtual == pytest.approx(2000.0 * 0.3)
    assert len(inner.calls) - n0 == 2500
    sup.set_force(100.0)  # a re-plan's set-point does not end the retreat
    assert inner.force == 0.0 and sup.mode == "retreat"


def test_retreat_when_the_estimated_attitude_leaves_the_commanded_one():
    sys_, q0, _, inner, sup = _supervisor(50.0)
    _ticks(sup, q0, 60)
    tilted = q0.copy()
    tilted[2] += 0.25
    inner.posture = tilted.copy()  # a commanded pitch change (a re-plan) is no reason
    _ticks(sup, tilted, 60)
    assert sup.mode == "nominal"
    _ticks(sup, tilted + np.array([0.0, 0.0, 0.31, 0.0, 0.0]), 60)  # 0.31 rad off it is
    assert sup.mode == "retreat"
    assert "0.31 rad off the commanded one" in sup.transitions[-1]["reason"]


def test_a_fault_re_plan_caps_the_set_point_and_the_layer_is_a_replanning_controller():
    _, q0, _, inner, sup = _supervisor(50.0)
    assert isinstance(sup, ReplanningController)
    sup.set_force(30.0)
    assert inner.force == 30.0 and sup.force == 30.0
    _ticks(sup, q0, 200)
    assert inner.force == 30.0  # not raised above what was asked


def test_priorities_put_attitude_then_depth_first():
    sys_ = models.paper_planar()
    p = supervisor_priorities(sys_, PLANAR, SupervisorParams())
    names = dict(zip(sys_.coordinate_names, p))
    assert names["pitch"] == 100.0 * names["z"]
    assert names["z"] > names["joint_1"] == names["joint_2"] > names["x"]


@pytest.mark.parametrize("kw, match", [({"every": 0.0}, "every"), ({"margin": 1.0}, "margin"),
                                       ({"tilt_limit": float("nan")}, "tilt_limit"),
                                       ({"priorities": (1.0, 1.0, 1.0)}, "priorities")])
def test_bad_parameters_are_refused_by_name(kw, match):
    with pytest.raises(ConfigurationError, match=match):
        SupervisorParams(**kw)


def test_on_a_degenerate_fq_only_a_miss_inside_its_span_lowers_the_set_point():
    """joint_2 lost: every request's joint_2 torque is given up; that alone is no reason."""
    sys_, q0, _, _, sup = _supervisor(60.0, grace=0.0)
    j2 = sys_.actuator_names.index("joint_2")
    sup.allocator.available[j2] = False
    row = sys_.coordinate_names.index("joint_2")
    f_q = np.array([10.0, 50.0, 5.0, 3.0, 2.0])
    outside = f_q.copy()
    outside[row] = 0.0  # the answer misses only the joint_2 torque no actuator gives
    _ticks(sup, q0, 700, answer=_Answer(False, f_q, outside))
    assert sup.state[0]["rank"] == sys_.n_q - 1
    assert sup.mode == "nominal" and sup.transitions == []
    inside = outside - 5.0 * (sys_.end_effector_jacobian(q0).T @ S)  # and 5 N along s
    inside[row] = 0.0
    _ticks(sup, q0, 700, answer=_Answer(False, f_q, inside))
    assert sup.mode == "lowered" and "infeasible" in sup.transitions[0]["reason"]


def test_a_lost_actuator_lowers_the_set_point_at_once_and_says_which():
    """A fault is a step in capability: the set-point takes the new target, no ramp."""
    sys_, q0, _, inner, sup = _supervisor(150.0)
    _ticks(sup, q0, 100)
    sup.allocator.available[sys_.actuator_names.index("thruster_4")] = False
    target = sup.reassess(q0, ["thruster_4"])
    expected = 0.9 * estimate_capability(sys_, q0, sup.allocator.available,
                                         sup.disturbance_force, S).alpha_max
    assert target == pytest.approx(expected, rel=1e-9) and target < 150.0
    assert inner.force == pytest.approx(target)  # before any further tick
    tr = sup.transitions[-1]
    assert tr["to"] == "lowered" and tr["reason"].startswith("thruster_4 lost: ")


def test_a_lost_actuator_that_leaves_no_force_retreats():
    sys_, q0, _, inner, sup = _supervisor(150.0)
    _ticks(sup, q0, 100)
    sup.allocator.available[sys_.actuator_names.index("thruster_1")] = False
    assert sup.reassess(q0, ["thruster_1"]) == 0.0
    assert sup.mode == "retreat" and inner.force == 0.0
    assert "no force along s fits" in sup.transitions[-1]["reason"]


def test_a_lost_joint_motor_runs_on_with_the_estimate_on_the_face():
    """The honest loop with joint_2 lost at 1 s (told 50 ms later) runs to the end."""
    from hctctrl.sim.config import SimConfig
    from hctctrl.sim.faults import FaultHook, FaultSpec
    from hctctrl.sim.runner import run

    cfg = SimConfig(duration=2.0, truth="perturbed", actuator_model="real",
                    sensor_model="navigation", supervisor=SupervisorParams())
    res = run(models.paper_planar(), cfg, "j",
              hooks=[FaultHook([FaultSpec("joint_2", 1.0, 0.05)])])
    assert res.summary["status"] == "completed"
    t, alpha = res.log["t"], res.log["alpha_estimate"]
    assert np.all(np.isfinite(alpha[t > 1.1]))  # the face's estimate, not nan
    assert res.summary["supervisor"]["mode"] != "retreat"
    assert res.summary["faults"][0]["told_by"] == "report"


def test_a_retreat_stops_a_posture_move_where_it_is_not_at_its_goal():
    """A jump of the posture target to a move's goal swings the vehicle: the retreat holds."""
    sys_, q0, _, inner, sup = _supervisor(150.0, tau=0.01)
    goal = q0.copy()
    goal[3:] += 1.5  # a re-planned arm posture 1.5 rad away, the move just begun
    sup.move_posture(goal, 4.0)
    held = inner.posture.copy()
    dist = np.zeros(sys_.n_q)
    dist[1] = 400.0
    _ticks(sup, q0, 1100, dist)
    assert sup.mode == "retreat"
    np.testing.assert_array_equal(inner.posture, held)
    np.testing.assert_array_equal(inner.posture_goal, held)  # the move cancelled


def test_the_supervisor_priorities_keep_the_pitch_moment_when_heave_does_not_fit():
    """Attitude before depth: a request the vertical thrusters cannot meet gives up heave.

    The request is one the cable-free volume run made at its start posture: 239 N of heave
    (192 N is all there is with no pitch moment) and 30 N m of pitch. With attitude and
    depth weighted alike the least-squares answer gave the whole pitch moment up.
    """
    from hctctrl.allocation import Allocator

    sys_ = models.paper_planar().without_cables()
    q = np.array([25.0, 10.0, -0.35, 1.0, -2.0])
    alloc = Allocator(sys_, priority=supervisor_priorities(sys_, PLANAR, SupervisorParams()))
    f_q = np.array([-32.0, -239.0, 30.0, -24.0, -67.0])
    res = alloc.allocate(q, f_q)
    assert not res.feasible
    pitch, z = sys_.coordinate_names.index("pitch"), sys_.coordinate_names.index("z")
    assert res.achieved[pitch] == pytest.approx(f_q[pitch], rel=0.05)
    assert abs(res.achieved[z]) < abs(f_q[z]) - 50.0  # the heave is what gives


def _retreated(**kw):
    """A supervisor that has given up contact: 400 N more weight than the model for dwell."""
    sys_, q0, alpha, inner, sup = _supervisor(150.0, tau=0.01, **kw)
    dist = np.zeros(sys_.n_q)
    dist[1] = 400.0
    _ticks(sup, q0, 1100, dist)
    assert sup.mode == "retreat"
    return sys_, q0, inner, sup


def test_lowered_then_retreat_when_what_fits_falls_further():
    sys_, q0, _, inner, sup = _supervisor(150.0, tau=0.01)
    dist = np.zeros(sys_.n_q)
    dist[1] = 80.0
    _ticks(sup, q0, 500, dist)
    assert sup.mode == "lowered" and 0.0 < inner.force < 150.0
    dist[1] = 400.0
    _ticks(sup, q0, 1200, dist)
    assert [tr["to"] for tr in sup.transitions] == ["lowered", "retreat"]
    assert sup.transitions[-1]["from"] == "lowered" and inner.force == 0.0


def test_lowered_further_when_the_allocator_stays_infeasible_at_the_lowered_set_point():
    sys_, q0, _, inner, sup = _supervisor(150.0, tau=0.01, grace=0.0)
    dist = np.zeros(sys_.n_q)
    dist[1] = 80.0
    _ticks(sup, q0, 500, dist)
    assert sup.mode == "lowered"
    first = float(sup.state[0]["target"])
    # two windows infeasible at that set-point, 20 N along s missed: 7.5 N off each
    _ticks(sup, q0, 1100, dist, answer=_short_along_force(sys_, q0, 20.0))
    learnt = [tr for tr in sup.transitions if "infeasible" in tr["reason"]]
    assert len(learnt) == 2 and all(tr["from"] == "lowered" for tr in learnt)
    assert float(sup.state[0]["target"]) == pytest.approx(first - 2 * 0.05 * 150.0, abs=0.5)


def test_a_retreat_ends_when_its_rule_has_held_and_contact_resumes_from_zero():
    """Back to lowered after retreat_time + recover with the attitude held and enough fitting."""
    sys_, q0, inner, sup = _retreated()
    t_retreat = sup.transitions[-1]["t_s"]
    calm = np.zeros(sys_.n_q)
    _ticks(sup, q0, 6500, calm)  # the back-away's 2 s, then 4.5 s of the 5 s rule
    assert sup.mode == "retreat"
    _ticks(sup, q0, 800, calm)
    (back,) = [tr for tr in sup.transitions if tr["from"] == "retreat"]
    assert back["to"] == "lowered" and "contact resumed" in back["reason"]
    # the back-away's 2 s (and the hold's 2 s of estimates to forget the retreat's), then 5 s
    assert 7.0 <= back["t_s"] - t_retreat <= 7.2
    assert sup.state[0]["recover"] == pytest.approx(10.0)  # the next retreat waits twice
    # the return: the reference goes back to the task's (here the start) on the spring,
    # the back-away reversed over retreat_time (2 s)
    def until(t_s):  # tick up to t_s [s]
        _ticks(sup, q0, int(round(t_s / 1e-3)) - int(sup.state[0]["tick"]), calm)

    until(back["t_s"] + 1.9)
    f_read, ref = inner.calls[-1]
    tip = sys_.end_effector_position(q0)
    assert 0.0 < ref[0, 1] - tip[1] < 0.01 and f_read > 0.0  # nearly back, on the spring
    assert inner.force == 0.0
    until(back["t_s"] + 2.0 + 3.0)  # back on the surface: the set-point rises at rate_up
    f_read, ref = inner.calls[-1]
    np.testing.assert_allclose(ref[0], tip, atol=1e-12)
    assert f_read == 0.0  # the force loop reads the sensor again (0 in this script)
    assert inner.force == pytest.approx(10.0 * 3.0, abs=1.0)


def test_no_return_while_the_attitude_is_off():
    sys_, q0, inner, sup = _retreated()
    off = q0.copy()
    off[2] += 0.2  # more than half the tilt limit off the commanded pitch
    _ticks(sup, off, 12000, np.zeros(sys_.n_q))
    assert sup.mode == "retreat" and inner.force == 0.0


def test_a_retreat_holds_along_the_surface_and_follows_it_along_the_normal():
    """The task's path is not chased (the arm is not swung after it); the moving surface is."""
    sys_, q0, _, inner, sup = _supervisor(150.0, tau=0.01)
    tip = sys_.end_effector_position(q0)

    def moving(t):  # the task goes on: 0.1 m/s along the surface, 0.05 m/s along z
        ref = np.zeros((3, 2))
        ref[0] = tip + np.array([0.1 * t, 0.05 * t])
        ref[1] = [0.1, 0.05]
        return ref

    dist = np.zeros(sys_.n_q)
    dist[1] = 400.0
    _ticks(sup, q0, 1100, dist, ref_at=moving)
    assert sup.mode == "retreat"
    t0 = float(sup.state[0]["retreat_t0"])
    _ticks(sup, q0, 3000, dist, ref_at=moving)
    t = int(sup.state[0]["tick"] - 1) * 1e-3
    _, ref = inner.calls[-1]
    # x held where the task's reference was at the retreat; z 0.3 m off the moving surface
    np.testing.assert_allclose(ref[0], [tip[0] + 0.1 * t0, tip[1] + 0.05 * t + 0.3],
                               atol=1e-9)
    np.testing.assert_allclose(ref[1], [0.0, 0.05], atol=1e-9)


def test_a_vehicle_that_leans_on_the_surface_keeps_the_force_that_holds_it():
    """alpha_m > 0: no smaller force holds the vehicle; the set-point stays above it."""
    sys_, q0, _, inner, sup = _supervisor(30.0, tau=0.01)
    inner.mm = sys_.mass_matrix(q0)  # the disturbance's generalized force is M a_d
    dist = np.zeros(sys_.n_q)
    dist[1] = -0.5  # buoyant: the surface must push the vehicle down (alpha_m about 47 N)
    _ticks(sup, q0, 800, dist)  # up to the floor at rate_down (100 N/s), not rate_up
    est = estimate_capability(sys_, q0, np.ones(sys_.n_a, dtype=bool),
                              sup.disturbance_force, S)
    assert est.alpha_min > 30.0
    assert sup.mode == "lowered"
    assert sup.state[0]["target"] == pytest.approx(est.alpha_min + 0.1 * est.alpha_max,
                                                   rel=1e-3)
    assert inner.force > est.alpha_min
    assert "leans on the surface" in sup.transitions[-1]["reason"]


def test_a_leaning_vehicle_is_not_retreated_when_little_fits_above_its_floor():
    """(1 - margin) alpha_M below alpha_m: the middle of the range, not a retreat."""
    sys_, q0, _, inner, sup = _supervisor(150.0, tau=0.01)
    inner.mm = sys_.mass_matrix(q0)
    sup.state[0]["learnt"] = 250.0  # what fits, less what the allocator took off, < alpha_m
    dist = np.zeros(sys_.n_q)
    dist[1] = -0.5
    _ticks(sup, q0, 2500, dist)  # past the grace time and the dwell
    est = estimate_capability(sys_, q0, np.ones(sys_.n_a, dtype=bool),
                              sup.disturbance_force, S)
    assert (1 - 0.1) * est.alpha_max - 250.0 < est.alpha_min
    assert sup.mode == "lowered"
    assert sup.state[0]["target"] == pytest.approx(0.5 * (est.alpha_min + est.alpha_max),
                                                   rel=1e-3)


def _built(force: float, supervisor: SupervisorParams | None):
    from hctctrl.sim.config import SimConfig
    from hctctrl.sim.environment import ContactParams
    from hctctrl.sim.loop import build

    cfg = SimConfig(duration=1.0, contact=ContactParams(force=force), supervisor=supervisor)
    return build(models.paper_planar().without_cables(), cfg, label="cable_free")


def test_a_start_the_task_force_does_not_fit_starts_at_the_granted_set_point():
    """250 N cable-free does not fit: the run starts at what the supervisor grants, consistent.

    The supervisor's first estimate lowers the set-point; the run starts there: in
    ``lowered`` with the transition at 0 s, the controller's set-point, the pad pressed
    to it and the actuators holding it (a feasible allocation), instead of in contact at
    the task force the actuators cannot hold.
    """
    loop = _built(250.0, SupervisorParams(start_granted=True))
    sup = loop.controller
    granted = sup.force
    alpha = estimate_capability(loop.system, loop.q0, loop.allocator.available, None,
                                S).alpha_max
    assert granted == pytest.approx(0.9 * alpha) and granted < 250.0
    assert sup.mode == "lowered" and sup.task_force == 250.0
    first = sup.transitions[0]
    assert first["t_s"] == 0.0 and first["to"] == "lowered"
    assert "does not fit at the start" in first["reason"] and "pad pressed" in first["reason"]
    st = loop.plant.state()
    assert float(st.contact @ S) == pytest.approx(granted, rel=1e-9)  # the pad at it
    # the actuators hold the granted force: its static request is feasible at the start
    q = st.q
    f_static = loop.system.bias(q) + loop.system.end_effector_jacobian(q).T @ (granted * S)
    assert loop.allocator.allocate(q, f_static).feasible
    assert loop.estimator.force == pytest.approx(granted)


def test_a_start_the_task_force_fits_is_unchanged():
    """100 N fits cable-free: the start is the task's; 250 N by default starts at 250 N."""
    loop = _built(100.0, SupervisorParams(start_granted=True))
    assert loop.controller.force == 100.0 and loop.controller.mode == "nominal"
    assert not loop.controller.transitions
    assert float(loop.plant.state().contact @ S) == pytest.approx(100.0, rel=1e-9)
    # the loop hands the supervisor the posture re-planner's request
    from hctctrl.sim.posture_replan import PostureReplanner

    planner = next(h for h in loop.controller_hooks if isinstance(h, PostureReplanner))
    assert loop.controller.posture_short.func == planner.request
    for sup in (None, SupervisorParams()):
        bare = _built(250.0, sup)
        assert bare.controller.force == 250.0
        assert float(bare.plant.state().contact @ S) == pytest.approx(250.0, rel=1e-9)


def test_an_allocator_infeasible_at_the_set_point_asks_for_a_posture_that_carries_it():
    """Windows infeasible on most ticks after the grace ask for a re-plan, each window.

    The miss is along the vehicle's x, which the force does not reach: nothing is taken
    off the set-point, and before this rule nothing else happened either.
    """
    sys_, q0, _, inner, sup = _supervisor(150.0)
    asked: list[float] = []
    sup.posture_short = asked.append
    f_q = np.array([10.0, 50.0, 5.0, 3.0, 2.0])
    across = _Answer(False, f_q, f_q - np.array([40.0, 0.0, 0.0, 0.0, 0.0]))
    _ticks(sup, q0, 900, answer=across)  # the grace: not read
    assert asked == []
    _ticks(sup, q0, 1200, answer=across)
    assert asked == pytest.approx([1.0, 1.5, 2.0])
    assert sup.force == 150.0  # a miss across s takes nothing off
    _ticks(sup, q0, 1000)  # feasible again: no more asks
    assert asked == pytest.approx([1.0, 1.5, 2.0])


def test_the_re_planner_re_plans_on_request_at_most_once_a_blend():
    """PostureReplanner.request re-plans at once, then not again within ``blend`` seconds."""
    from hctctrl.sim.posture_replan import PostureReplanner, ReplanParams

    done: list[tuple[float, str]] = []

    class _Planner(PostureReplanner):
        def replan(self, loop, t, cause="scheduled"):
            done.append((t, cause))
            self._last = t

    class _Loop:
        controller = _Inner(5)

    loop = _Loop()
    planner = _Planner(ReplanParams(blend=4.0, on_infeasible=True))
    assert planner.request(loop, 1.0) is None  # not started: inactive
    planner._active = True
    for t in (2.0, 3.0, 5.9, 6.0, 7.0):
        planner.request(loop, t)
    assert done == [(2.0, "infeasible"), (6.0, "infeasible")]
    loop.controller.move_posture(np.ones(5), 4.0)  # a move in progress: not asked
    planner.request(loop, 10.0)
    assert done == [(2.0, "infeasible"), (6.0, "infeasible")]
    off = _Planner(ReplanParams(on_infeasible=False))
    off._active = True
    loop.controller.set_posture(np.ones(5))
    off.request(loop, 20.0)
    assert done == [(2.0, "infeasible"), (6.0, "infeasible")]
