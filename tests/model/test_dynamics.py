"""Model dynamics (eq. 2): M, C, D, Q and the compiled evaluator against independent checks."""

from __future__ import annotations

import numpy as np
import pytest
from random_systems import central_diff, random_q, random_system

from hctctrl import ModelError, models


def _neutral_undamped():
    """The paper system made neutrally buoyant (COB = COM, rho V = m), no drag, no current."""
    import dataclasses

    d = models.paper_planar_description(cables=False)
    rho = d.environment.water_density

    def fix(body):
        return dataclasses.replace(
            body, volume=body.mass / rho, cob=body.com, damping=tuple(0.0 for _ in body.damping)
        )

    arm = dataclasses.replace(d.arm, links=tuple(fix(lk) for lk in d.arm.links))
    env = dataclasses.replace(d.environment, current=(0.0, 0.0))
    from hctctrl.model.system import HCTSystem

    return HCTSystem(dataclasses.replace(d, vehicle=fix(d.vehicle), arm=arm, environment=env))



def test_mass_matrix_symmetric_positive_definite(paper, rng):
    for _ in range(20):
        m = paper.mass_matrix(random_q(paper, rng))
        assert np.allclose(m, m.T, atol=1e-12)
        assert np.min(np.linalg.eigvalsh(m)) > 0.0


def test_mass_matrix_derivative_and_skew_symmetry(paper, rng):
    """dM/dt (central differences of M) - 2 C(q, qd) is skew-symmetric."""
    for _ in range(10):
        q = random_q(paper, rng)
        qd = rng.standard_normal(paper.n_q)
        h = 1e-6
        mdot = (paper.mass_matrix(q + h * qd) - paper.mass_matrix(q - h * qd)) / (2 * h)
        n = mdot - 2.0 * paper.coriolis_matrix(q, qd)
        assert np.max(np.abs(n + n.T)) <= 1e-5 * max(1.0, np.max(np.abs(mdot)))


def test_undamped_unforced_neutral_system_conserves_energy():
    """Kinetic + potential energy stays constant under fine RK4 integration of eq. (2)."""
    sysm = _neutral_undamped()
    q = sysm.default_configuration().copy()
    qd = np.array([0.3, -0.2, 0.5, 1.0, -1.5])

    def acc(q, qd):
        m, cqd, d, r = sysm.dynamics_terms(q, qd)
        return np.linalg.solve(m, -(cqd + d + r))

    def energy(q, qd):
        return 0.5 * qd @ sysm.mass_matrix(q) @ qd + sysm.potential_energy(q)

    e0 = energy(q, qd)
    dt = 1e-3
    for _ in range(2000):
        k1q, k1v = qd, acc(q, qd)
        k2q, k2v = qd + 0.5 * dt * k1v, acc(q + 0.5 * dt * k1q, qd + 0.5 * dt * k1v)
        k3q, k3v = qd + 0.5 * dt * k2v, acc(q + 0.5 * dt * k2q, qd + 0.5 * dt * k2v)
        k4q, k4v = qd + dt * k3v, acc(q + dt * k3q, qd + dt * k3v)
        q = q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        qd = qd + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    assert abs(energy(q, qd) - e0) <= 1e-8 * max(1.0, abs(e0)) + 1e-9
    assert np.linalg.norm(qd) > 0.1  # it did move


def test_energy_is_not_conserved_with_drag(paper):
    """Control: with Table IV drag and no current the same test loses energy."""
    import dataclasses

    from hctctrl.model.system import HCTSystem

    d = models.paper_planar_description(cables=False)
    sysm = HCTSystem(dataclasses.replace(
        d, environment=dataclasses.replace(d.environment, current=(0.0, 0.0))))
    q, qd = sysm.default_configuration().copy(), np.array([0.3, -0.2, 0.5, 1.0, -1.5])
    e0 = 0.5 * qd @ sysm.mass_matrix(q) @ qd + sysm.potential_energy(q)
    for _ in range(200):
        m, cqd, dd, r = sysm.dynamics_terms(q, qd)
        qd = qd + 1e-3 * np.linalg.solve(m, -(cqd + dd + r))
        q = q + 1e-3 * qd
    e1 = 0.5 * qd @ sysm.mass_matrix(q) @ qd + sysm.potential_energy(q)
    assert e1 < e0


@pytest.mark.parametrize("cables", [True, False])
def test_vertical_static_bias_is_net_buoyancy(cables, rng):
    """With zero current, h_z = B - W of Table IV at every configuration.

    (1024 * 0.178684 - 178.96) * 9.81 = 39.3618 N, the issue's "39.37 N".
    """
    net = (1024.0 * (0.1534 + 0.013609 + 0.007128 + 0.004547)
           - (145.0 + 17.82 + 9.86 + 6.28)) * 9.81
    import dataclasses

    from hctctrl.model.system import HCTSystem

    d = models.paper_planar_description(cables)
    sysm = HCTSystem(dataclasses.replace(
        d, environment=dataclasses.replace(d.environment, current=(0.0, 0.0))))
    for _ in range(20):
        h = sysm.bias(random_q(sysm, rng))
        assert h[1] == pytest.approx(net, abs=1e-9)
        assert h[1] == pytest.approx(39.37, abs=0.01)
        assert h[0] == pytest.approx(0.0, abs=1e-9)


def test_spatial_vertical_static_bias_is_net_buoyancy(spatial, rng):
    import dataclasses

    from hctctrl.model.system import HCTSystem

    d = spatial.description
    sysm = HCTSystem(dataclasses.replace(
        d, environment=dataclasses.replace(d.environment, current=(0.0, 0.0, 0.0))))
    bodies = [d.vehicle, *d.arm.links]
    net = sum(d.environment.water_density * b.volume - b.mass for b in bodies) * 9.81
    for _ in range(10):
        h = sysm.bias(random_q(sysm, rng))
        assert h[2] == pytest.approx(net, abs=1e-9)
        assert np.allclose(h[:2], 0.0, atol=1e-9)


def test_restoring_is_gradient_of_potential(paper, rng):
    q = random_q(paper, rng)
    num = central_diff(lambda x: np.array(paper.potential_energy(x)), q)
    assert np.allclose(paper.restoring(q), num, atol=1e-5)


def test_current_drag_pushes_downstream(paper):
    """At rest in a +x current, the drag part of the bias is -x on the vehicle (h_x < 0)."""
    q = paper.default_configuration()
    assert paper.bias(q)[0] < 0.0
    assert paper.damping(q, np.zeros(5))[0] < 0.0


def test_bias_with_velocity_and_acceleration(paper, rng):
    q = random_q(paper, rng)
    qd, qdd = rng.standard_normal(5), rng.standard_normal(5)
    m, cqd, d, r = paper.dynamics_terms(q, qd)
    assert np.allclose(paper.bias(q, qd, qdd), m @ qdd + cqd + d + r)


def _without_current(system):
    import dataclasses

    from hctctrl.model.system import HCTSystem

    d = system.description
    zero = tuple(0.0 for _ in d.environment.current)
    return HCTSystem(dataclasses.replace(
        d, environment=dataclasses.replace(d.environment, current=zero)))


def test_coriolis_matrix_is_the_coriolis_term_without_current(paper, rng):
    still = _without_current(paper)
    for _ in range(5):
        q, qd = random_q(still, rng), rng.standard_normal(5)
        assert np.allclose(still.coriolis_matrix(q, qd) @ qd, still.dynamics_terms(q, qd)[1])


def test_planar_static_bias_is_the_compiled_terms_at_rest(paper, rng):
    """At rest in the current the planar pass's closed form (Munk moment, drag, Q) is the kernels'.

    The compiled planar kernel has no at-rest case: it evaluates the general
    terms at ``qd = 0``; the static bias and the bias at a small velocity both
    tend to it.
    """
    assert np.any(paper.description.environment.current)
    ev = paper.dynamics_evaluator()
    for _ in range(5):
        q = random_q(paper, rng)
        ref = ev.evaluate(q, np.zeros(5))[1]
        scale = np.abs(ref).max()
        assert np.allclose(paper.bias(q), ref, atol=1e-9 * scale)
        near = paper.bias(q, 1e-7 * rng.standard_normal(5), np.zeros(5))
        assert np.allclose(near, ref, atol=1e-5 * scale)
        # the current's Munk moment is in it: more than drag and restoring
        munk = ref - paper.restoring(q) - paper.damping(q, np.zeros(5))
        assert np.abs(munk).max() > 1e-3


def _neutral_drifting(current):
    """Neutrally buoyant, drag-free paper system in a uniform current."""
    import dataclasses

    from hctctrl.model.system import HCTSystem

    base = _neutral_undamped().description
    return HCTSystem(dataclasses.replace(
        base, environment=dataclasses.replace(base.environment, current=current)))


def test_a_system_drifting_with_the_current_feels_no_fluid_force(rng):
    """Fossen's relative velocity: moving with the water (qd = (zeta, 0...)) means no force.

    With the added mass on the absolute velocity (the old model) the Coriolis
    term would not vanish; both evaluators are checked.
    """
    current = (0.4, -0.15)
    sysm = _neutral_drifting(current)
    ev = sysm.dynamics_evaluator()
    qd = np.array([current[0], current[1], 0.0, 0.0, 0.0])
    for _ in range(5):
        q = random_q(sysm, rng)
        m, cqd, d, r = sysm.dynamics_terms(q, qd)
        assert np.allclose(cqd + d + r, 0.0, atol=1e-10)
        assert np.allclose(ev.evaluate(q, qd)[1], 0.0, atol=1e-10)
        # at rest in the same water there is a Munk moment
        assert np.abs(sysm.dynamics_terms(q, np.zeros(5))[1]).max() > 1e-3


def test_static_munk_moment_matches_fossens_formula(rng):
    """At rest in a current, each body's pitch row gets (A_x - A_z) u_r w_r (Fossen C_A(nu_r) nu_r).

    Checked three ways: the hand formula body by body, the Christoffel model's
    ``C qd`` at qd = 0 and ``bias(q)`` (static bias, drag and restoring off).
    """
    from hctctrl.model.dynamics import default_added_mass

    current = (0.5, 0.1)
    sysm = _neutral_drifting(current)
    d = sysm.description
    bodies = [d.vehicle, *d.arm.links]
    added = np.array([default_added_mass(b, d.environment.water_density, True) for b in bodies])
    for _ in range(5):
        q = random_q(sysm, rng)
        mount = d.arm.mount_orientation[0]
        angles = np.array([q[2], q[2] + mount, q[2] + mount + q[3], q[2] + mount + q[3] + q[4]])
        c, s = np.cos(angles), np.sin(angles)
        u = -(c * current[0] - s * current[1])  # R^T (0 - zeta), R = [[c, s], [-s, c]]
        w = -(s * current[0] + c * current[1])
        per_body = (added[:, 0] - added[:, 1]) * u * w
        # generalized: the vehicle's pitch moves every body angle, joint k moves the bodies after it
        expect = np.zeros(5)
        expect[2] = per_body.sum()
        expect[3] = per_body[2:].sum()
        expect[4] = per_body[3:].sum()
        assert np.allclose(sysm.dynamics_terms(q, np.zeros(5))[1], expect, atol=1e-10)
        assert np.allclose(sysm.bias(q), expect, atol=1e-10)
        assert np.abs(expect).max() > 0.1


def test_fast_evaluator_matches_christoffel_model(paper, rng):
    """The Hessian-free evaluator (Munk moment included) equals M, C qd + D + Q, x_e, J_e."""
    ev = paper.dynamics_evaluator()
    for _ in range(20):
        q = random_q(paper, rng)
        qd = rng.standard_normal(5)
        mm, nonlin, xe, je, jdqd = ev.evaluate(q, qd)
        m2, cqd, d, r = paper.dynamics_terms(q, qd)
        assert np.allclose(mm, m2, atol=1e-10)
        assert np.allclose(nonlin, cqd + d + r, atol=1e-9)
        assert np.allclose(xe, paper.end_effector_position(q))
        assert np.allclose(je, paper.end_effector_jacobian(q))
        h = 1e-6
        jdot = (paper.end_effector_jacobian(q + h * qd) - paper.end_effector_jacobian(q - h * qd))
        assert np.allclose(jdqd, jdot / (2 * h) @ qd, atol=1e-6)


@pytest.mark.parametrize("seed", range(6))
def test_fast_evaluator_on_random_chains(seed):
    """Compiled evaluator, 1-3 joint chains in a current: the terms of the Christoffel model."""
    system = random_system(seed)
    rng = np.random.default_rng(seed)
    ev = system.dynamics_evaluator()
    for _ in range(5):
        q = np.array(system.default_configuration()) + 0.3 * rng.standard_normal(system.n_q)
        qd = rng.standard_normal(system.n_q)
        mm, nonlin, xe, je, _ = ev.evaluate(q, qd)
        m2, cqd, d, r = system.dynamics_terms(q, qd)
        assert np.allclose(mm, m2, atol=1e-10)
        assert np.allclose(nonlin, cqd + d + r, atol=1e-9)
        assert np.allclose(je, system.end_effector_jacobian(q))
    ev.current = (0.0, 0.0)  # the settable current reaches the drag
    still = system.dynamics_evaluator()
    q, qd = np.array(system.default_configuration()), np.zeros(system.n_q)
    assert not np.allclose(ev.evaluate(q, qd)[1], still.evaluate(q, qd)[1])


def test_compiled_forward_dynamics_solves_eq2(paper, rng):
    """``acceleration`` (Cholesky in compiled code) against numpy's dense solve of eq. (2)."""
    ev = paper.dynamics_evaluator()
    lo, hi = paper.actuator_bounds()
    for _ in range(10):
        q, qd = random_q(paper, rng), rng.standard_normal(5)
        f_a, f_e = rng.uniform(lo, hi), rng.uniform(-200, 200, 2)
        terms = ev.evaluate(q, qd)
        mm, nonlin, _, j_e, _ = terms
        jat = paper.actuation_matrix(q)
        expected = np.linalg.solve(mm, jat @ f_a - nonlin - j_e.T @ f_e)
        assert np.allclose(ev.acceleration(terms, jat, f_a, f_e), expected, rtol=1e-10, atol=1e-12)
    bad = (-np.eye(5), *terms[1:])
    with pytest.raises(ModelError, match="mass matrix is not positive definite"):
        ev.acceleration(bad, jat, f_a, f_e)



@pytest.mark.parametrize("name", ["paper_planar", "spatial_example"])
def test_evaluator_record_gives_the_named_tuples_numbers(name):
    """The kernels on the struct (the evaluator's path) and on the named tuple: equal bits.

    The struct shares the tuple's arrays: a new current written into the
    tuple is what the next evaluation reads.
    """
    system = getattr(models, name)()
    ev = system.dynamics_evaluator()
    rng = np.random.default_rng(3)
    n_e = 3 if name == "spatial_example" else 2
    for _ in range(3):
        ev.current = tuple(0.3 * rng.standard_normal(n_e))
        q = system.default_configuration() + 0.2 * rng.standard_normal(system.n_q)
        qd = rng.standard_normal(system.n_q)
        got = ev.evaluate(q, qd)
        nq = system.n_q
        want = (np.empty((nq, nq)), np.empty(nq), np.empty(n_e), np.empty((n_e, nq)),
                np.empty(n_e))
        ev._kernel(ev.chain_data, q, qd, True, *want)
        for a, b in zip(got, want):
            assert np.array_equal(a, b)
    still = ev.evaluate(q, qd)
    ev.current = tuple(np.zeros(n_e))
    assert not np.array_equal(ev.evaluate(q, qd)[1], still[1])  # the record sees the write
