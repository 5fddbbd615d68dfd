"""alpha_M along an executed path: each prediction equals the capability at the logged state.

Cross-checks: the H-polytope of :func:`end_effector_force_set` (hyperplane
shifting, another code path than the batch of ``capability_along_path``), a
linear program (scipy's HiGHS) on the true system, and the bias of
:class:`hctctrl.model.dynamics.Dynamics` (not the compiled evaluator the
module uses).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import linprog

from hctctrl.capability import capability_along_path, end_effector_force_set
from hctctrl.exceptions import CapabilityError, SimulationError
from hctctrl.model.system import HCTSystem
from hctctrl.models import paper_planar
from hctctrl.sim.executed_capability import executed_capability, true_bounds
from hctctrl.sim.truth import Dispersion, nominal_truth, perturbed_truth, truth_rng

S = np.array([0.0, -1.0])


@pytest.fixture(scope="module")
def system() -> HCTSystem:
    return paper_planar()


def _log(system: HCTSystem, n: int = 400, dt: float = 0.05, qd=None, seed: int = 3):
    """A log of configurations wandering around the sweep's capable posture (seeded)."""
    rng = np.random.default_rng(seed)
    q0 = np.array([25.0, 10.0, -0.175, 0.5, -0.5])  # capable_posture's choice for 150 N
    t = np.arange(n) * dt
    q = q0 + 0.02 * np.cumsum(rng.standard_normal((n, system.n_q)), axis=0) * np.sqrt(dt)
    q[:, 2] = q0[2]  # the pitch held (the seed's truth cannot hover far from it)
    q[:, 0] += 0.3 * np.sin(t / 5)
    v = np.zeros((n, system.n_q)) if qd is None else np.broadcast_to(qd, (n, system.n_q))
    return {"t": t, "q": q, "qd": np.array(v)}, q0


def _lp_alpha_max(system: HCTSystem, q, h, lo, hi) -> float:
    """The largest alpha with J_a^T f_a = h + alpha J_e^T s, lo <= f_a <= hi (HiGHS)."""
    jat = system.actuation_matrix(q)
    v = system.end_effector_jacobian(q).T @ S
    n_a = jat.shape[1]
    c = np.zeros(n_a + 1)
    c[-1] = -1.0
    a_eq = np.hstack([jat, -v[:, None]])
    res = linprog(c, A_eq=a_eq, b_eq=h, bounds=[*zip(lo, hi), (None, None)], method="highs")
    assert res.status == 0, res.message
    return float(res.x[-1])


def test_nominal_truth_at_rest_equals_the_capability_at_each_logged_configuration(system):
    log, q0 = _log(system)
    cap = executed_capability(system, nominal_truth(system), log, q0, 1.0, t_from=5.0,
                              samples=30)
    assert cap.t.size == 30 and cap.t[0] >= 5.0
    k = np.searchsorted(log["t"], cap.t)
    assert np.array_equal(cap.q, log["q"][k])
    for i in (0, 11, 29):
        expect = end_effector_force_set(system, cap.q[i]).ray_range(S)[1]
        assert cap.nominal_static[i] == pytest.approx(expect, rel=1e-9)
        # the nominal truth, at rest: the same system, bias and bounds
        assert cap.truth_static[i] == pytest.approx(expect, rel=1e-9)
    assert cap.smallest()["nominal_static"] == pytest.approx(np.nanmin(cap.nominal_static))


def test_truth_static_is_the_true_systems_capability_with_its_gains_and_current(system):
    truth = perturbed_truth(system, Dispersion(), truth_rng(0))
    assert truth.current.varies and not np.allclose(truth.thruster_gain, 1.0)
    log, q0 = _log(system)
    cap = executed_capability(system, truth, log, q0, 1.0, t_from=2.0, samples=12)
    lo, hi = true_bounds(truth)
    th = truth.system.thrusters
    assert np.allclose(hi[th], truth.thruster_gain * system.actuator_bounds()[1][th])
    desc = truth.system.description
    for i in (0, 5, 11):
        # the true system with the current of that instant, through Dynamics
        water = dataclasses.replace(desc.environment, current=truth.current.at(cap.t[i]))
        at_t = HCTSystem(dataclasses.replace(desc, environment=water))
        expect = _lp_alpha_max(at_t, cap.q[i], at_t.bias(cap.q[i]), lo, hi)
        assert cap.truth_static[i] == pytest.approx(expect, rel=1e-7, abs=1e-6)
    # and it is not the nominal prediction (the point of the comparison)
    assert np.max(np.abs(cap.truth_static - cap.nominal_static)) > 1.0


def test_truth_dynamic_uses_the_executed_velocity(system):
    truth = nominal_truth(system)
    qd = np.array([0.3, -0.1, 0.05, 0.1, -0.2])
    log, q0 = _log(system, qd=qd)
    log["q"][:] = log["q"][0]  # a frozen configuration with a velocity: exact comparison
    cap = executed_capability(system, truth, log, q0, 1.0, t_from=2.0, samples=5)
    lo, hi = system.actuator_bounds()
    q = cap.q[2]
    expect = _lp_alpha_max(system, q, system.bias(q, qd), lo, hi)
    assert cap.truth_dynamic[2] == pytest.approx(expect, rel=1e-7, abs=1e-6)
    assert abs(cap.truth_dynamic[2] - cap.truth_static[2]) > 1.0  # drag at 0.3 m/s counts


def test_truth_dynamic_counts_the_windows_acceleration(system):
    truth = nominal_truth(system)
    log, q0 = _log(system)
    log["q"][:] = log["q"][0]
    acc = np.array([0.02, 0.05, 0.0, 0.0, 0.0])
    log["qd"] = np.outer(log["t"] - log["t"][200], acc)  # accelerating through t[200]
    cap = executed_capability(system, truth, log, q0, 1.0, t_from=log["t"][200],
                              samples=1, window=0.5)
    q = cap.q[0]
    mm = system.dynamics_terms(q, np.zeros(system.n_q))[0]
    # the mean bias over the window: M acc plus the mean drag of the ramped velocity
    ts = log["t"][195:206] - log["t"][200]
    drag = np.mean([system.bias(q, acc * tau) for tau in ts], axis=0)
    expect = _lp_alpha_max(system, q, mm @ acc + drag, *system.actuator_bounds())
    assert cap.truth_dynamic[0] == pytest.approx(expect, rel=1e-3)


def test_planned_path_is_the_posture_translated_around_the_circle(system):
    log, q0 = _log(system)
    cap = executed_capability(system, nominal_truth(system), log, q0, 1.0, t_from=0.0,
                              planned_points=8)
    # a quarter of the way round: the vehicle 1 m back and 1 m along +z (world x-z circle)
    q = q0.copy()
    q[0] -= 1.0
    q[1] += 1.0
    expect = capability_along_path(system, [q], S, explain=False).alpha_max[0]
    assert cap.planned[2] == pytest.approx(expect, rel=1e-9)


def test_errors_name_the_argument(system):
    log, q0 = _log(system)
    with pytest.raises(SimulationError, match=r"before t_from = 99 s"):
        executed_capability(system, nominal_truth(system), log, q0, 1.0, t_from=99.0)
    with pytest.raises(SimulationError, match=r"window = 0"):
        executed_capability(system, nominal_truth(system), log, q0, 1.0, 0.0, window=0)


def test_capability_along_path_bias_and_bounds(system):
    q = np.stack([system.default_configuration()] * 2)
    plain = capability_along_path(system, q, S, explain=False)
    h = np.stack([system.bias(qi) for qi in q])
    lo, hi = system.actuator_bounds()
    same = capability_along_path(system, q, S, explain=True, bias=h, bounds=(lo, hi))
    assert np.allclose(same.alpha_max, plain.alpha_max, rtol=1e-12)
    wide = capability_along_path(system, q, S, explain=False, bias=h, bounds=(lo, 2 * hi))
    assert wide.alpha_max[0] == pytest.approx(_lp_alpha_max(system, q[0], h[0], lo, 2 * hi),
                                              rel=1e-7)
    with pytest.raises(CapabilityError, match=r"bias must have shape \(2, 5\)"):
        capability_along_path(system, q, S, bias=h[:1])
    with pytest.raises(CapabilityError, match=r"lower 1 > upper 0 for actuator thruster_1"):
        bad = lo.copy()
        bad[0] = 1.0
        capability_along_path(system, q, S, bounds=(bad, np.where(np.arange(8) == 0, 0, hi)))
    with pytest.raises(CapabilityError, match=r"give a pair \(lower, upper\)"):
        capability_along_path(system, q, S, bounds=lo)

