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


def _supervisor(force: float, **kw):
    sys_, q0, alpha = _task_posture()
    inner = _Inner(sys_.n_q)
    inner.force, inner.posture = force, q0.copy()  # it holds the posture it starts at
    sup = SupervisedController(inner, sys_, _Alloc(sys_.n_a), PLANAR, force,
                               SupervisorParams(**kw), 1e-3)
    return sys_, q0, alpha, inner, sup


def _ticks(sup, q, n, dist=None, feasible=True, answer=None):
    ref = np.zeros((3, 2))
    ref[0] = sup.system.end_effector_position(q)
    for _ in range(n):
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


def test_lowered_back_to_nominal_when_the_capability_returns():
    sys_, q0, _, inner, sup = _supervisor(150.0, tau=0.01)
    dist = np.zeros(sys_.n_q)
    dist[1] = 80.0
    _ticks(sup, q0, 500, dist)
    assert sup.mode == "lowered"
    _ticks(sup, q0, 500, np.zeros(sys_.n_q))
    assert sup.mode == "nominal"
    assert [tr["to"] for tr in sup.transitions] == ["lowered", "nominal"]
    assert "fits again" in sup.transitions[-1]["reason"]
    _ticks(sup, q0, 20000)  # raised again at rate_up, to the task force
    assert inner.force == pytest.approx(150.0) and sup.state[0]["mode"] == NOMINAL


def test_an_infeasible_allocator_lowers_the_set_point_further():
    _, q0, _, inner, sup = _supervisor(60.0, grace=0.0)
    _ticks(sup, q0, 700, feasible=False)  # fits by the estimate, yet never allocated
    assert sup.mode == "lowered"
    assert "infeasible" in sup.transitions[0]["reason"]
    assert sup.state[0]["learnt"] == pytest.approx(0.05 * 60.0)


def test_retreat_when_what_fits_is_too_little_backs_the_tip_away_along_the_normal():
    sys_, q0, _, inner, sup = _supervisor(150.0, tau=0.01)
    dist = np.zeros(sys_.n_q)
    dist[1] = 400.0  # far more weight than the thrusters can lift with a task
    _ticks(sup, q0, 100, dist)
    assert sup.mode == "retreat" and sup.state[0]["mode"] == RETREAT
    assert "contact given up" in sup.transitions[-1]["reason"]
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
    inside = outside.copy()
    inside[1] -= 5.0  # and 5 N of the vertical force too: the set-point asks too much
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
    _ticks(sup, q0, 100, dist)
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
