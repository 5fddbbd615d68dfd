"""Spatial dynamics (eq. 2 in full) against formulations the model does not use.

* M against the Hessian in qd of a kinetic energy built from finite differences
  of the numpy kinematics (body rotations and point positions), per body:
  COM mass, rotational inertia, added mass at the COB in body axes;
* C against the Christoffel symbols of finite differences of M;
* Q against the gradient of the potential; D against a hand-written drag;
* properties: M symmetric positive definite, Mdot - 2C skew-symmetric, energy
  conserved by RK4 on the conservative system;
* the paper's planar system embedded in 3-D gives the planar matrices;
* Pinocchio (rigid bodies) when the ``pinocchio`` extra is installed.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_systems import random_q, random_spatial_system

from hctctrl import models
from hctctrl.model.description import Environment, Joint, SystemDescription
from hctctrl.model.dynamics import default_added_mass, rotational_inertia
from hctctrl.model.system import HCTSystem

SEEDS = (1, 2, 3, 4, 7)


@pytest.fixture(scope="module")
def chains():
    return [models.spatial_example()] + [random_spatial_system(s) for s in SEEDS]


def _vee(m):
    return np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / 2.0


def kinetic_energy_fd(system: HCTSystem, q: np.ndarray, qd: np.ndarray, h: float = 1e-6) -> float:
    """T(q, qd) from central differences of the numpy kinematics, body by body."""
    ch = system.chain
    d = system.description
    rho = d.environment.water_density
    o0, r0, _ = ch.frames(q)
    op, rp, _ = ch.frames(q + h * qd)
    om, rm, _ = ch.frames(q - h * qd)
    t = 0.0
    for b, body in enumerate([d.vehicle, *d.arm.links]):
        rot = r0[b]
        omega = _vee(rot.T @ (rp[b] - rm[b]) / (2 * h))  # body-frame angular velocity

        def vel(point, b=b):
            pp = op[b] + rp[b] @ np.asarray(point)
            pm = om[b] + rm[b] @ np.asarray(point)
            return (pp - pm) / (2 * h)

        v_com = vel(body.com)
        nu_cob = r0[b].T @ vel(body.cob)
        inertia = np.array(rotational_inertia(body))
        added = np.array(default_added_mass(body, rho, planar=False))
        t += 0.5 * body.mass * v_com @ v_com + 0.5 * omega @ (inertia * omega)
        t += 0.5 * (added[:3] @ nu_cob**2 + added[3:] @ omega**2)
        assert np.allclose(o0[b], 0.5 * (op[b] + om[b]), atol=1e-6)
    return t


def mass_from_energy(system: HCTSystem, q: np.ndarray) -> np.ndarray:
    """M_ij = T(e_i + e_j) - T(e_i) - T(e_j): the Hessian of a quadratic T in qd."""
    n = system.n_q
    eye = np.eye(n)
    ti = [kinetic_energy_fd(system, q, eye[i]) for i in range(n)]
    m = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            m[i, j] = kinetic_energy_fd(system, q, eye[i] + eye[j]) - ti[i] - ti[j]
    return m


def dmass_fd(system: HCTSystem, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """dM/dq (n, n, n), ``[i, j, k] = dM_ij / dq_k``, central differences."""
    n = system.n_q
    out = np.empty((n, n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = h
        out[:, :, k] = (system.mass_matrix(q + e) - system.mass_matrix(q - e)) / (2 * h)
    return out


def christoffel(dm: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k."""
    return 0.5 * (np.einsum("ijk,k->ij", dm, qd) + np.einsum("ikj,k->ij", dm, qd)
                  - np.einsum("jki,k->ij", dm, qd))


def _velocity(system, rng):
    qd = rng.normal(size=system.n_q)
    qd[3:6] *= 0.5
    return qd


def test_mass_matrix_is_hessian_of_kinetic_energy(chains, rng):
    for system in chains:
        for _ in range(2):
            q = random_q(system, rng)
            mm = system.mass_matrix(q)
            ref = mass_from_energy(system, q)
            assert np.allclose(mm, ref, rtol=1e-6, atol=1e-6 * np.abs(ref).max()), system.name


def test_coriolis_is_christoffel_of_mass_matrix(chains, rng):
    for system in chains:
        q = random_q(system, rng)
        qd = _velocity(system, rng)
        cm = system.coriolis_matrix(q, qd)
        ref = christoffel(dmass_fd(system, q), qd)
        scale = np.abs(ref).max()
        assert np.allclose(cm, ref, atol=1e-6 * scale), system.name
        cqd = system.dynamics.coriolis_term(q, qd, relative=False)
        assert np.allclose(cqd, cm @ qd, atol=1e-9 * scale)


def test_mdot_minus_2c_is_skew(chains, rng):
    h = 1e-6
    for system in chains:
        q = random_q(system, rng)
        qd = _velocity(system, rng)
        mdot = (system.mass_matrix(q + h * qd) - system.mass_matrix(q - h * qd)) / (2 * h)
        n = mdot - 2.0 * system.coriolis_matrix(q, qd)
        assert np.allclose(n + n.T, 0.0, atol=1e-6 * np.abs(n).max()), system.name


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), which=st.integers(0, len(SEEDS)))
def test_mass_matrix_symmetric_positive_definite(seed, which):
    system = models.spatial_example() if which == 0 else random_spatial_system(SEEDS[which - 1])
    q = random_q(system, np.random.default_rng(seed))
    mm = system.mass_matrix(q)
    assert np.allclose(mm, mm.T, atol=1e-12 * np.abs(mm).max())
    assert np.linalg.eigvalsh(mm).min() > 0.0


def test_restoring_is_gradient_of_potential(chains, rng):
    for system in chains:
        q = random_q(system, rng)
        h = 1e-6
        num = np.array([(system.potential_energy(q + h * e) - system.potential_energy(q - h * e))
                        / (2 * h) for e in np.eye(system.n_q)])
        assert np.allclose(system.restoring(q), num, atol=1e-5), system.name


def test_damping_is_drag_on_relative_velocity_without_added_mass(rng):
    """With no added mass, D is the quadratic drag of each COB's velocity relative to the water.

    Reference: the body-frame COB velocity from finite differences of the numpy
    kinematics, the drag force and moment, mapped by the virtual work of that
    point and of the body rotation.
    """
    base = random_spatial_system(3)
    d = base.description
    bodies = [dataclasses.replace(b, added_mass=(0.0,) * 6) for b in [d.vehicle, *d.arm.links]]
    arm = dataclasses.replace(d.arm, links=tuple(bodies[1:]))
    system = HCTSystem(dataclasses.replace(d, vehicle=bodies[0], arm=arm))
    current = np.array(d.environment.current)
    ch, hh = system.chain, 1e-6
    for _ in range(3):
        q = random_q(system, rng)
        qd = _velocity(system, rng)
        o0, r0, _ = ch.frames(q)
        ref = np.zeros(system.n_q)
        for b, body in enumerate(bodies):
            def point(x, b=b, body=body):
                o, r, _ = ch.frames(x)
                return o[b] + r[b] @ np.asarray(body.cob)

            jac = np.stack([(point(q + hh * e) - point(q - hh * e)) / (2 * hh)
                            for e in np.eye(system.n_q)], axis=1)
            jw = np.stack([_vee(r0[b].T @ (ch.frames(q + hh * e)[1][b]
                                           - ch.frames(q - hh * e)[1][b]) / (2 * hh))
                           for e in np.eye(system.n_q)], axis=1)  # body omega per qd
            u = r0[b].T @ (jac @ qd - current)
            w = jw @ qd
            damp = np.array(body.damping)
            f_world = r0[b] @ (damp[:3] * np.abs(u) * u)
            ref -= jac.T @ f_world + jw.T @ (damp[3:] * np.abs(w) * w)
        assert np.allclose(system.damping(q, qd), ref, atol=1e-6 * np.abs(ref).max())


def conservative(system: HCTSystem) -> HCTSystem:
    """No drag, no current, no gravity or buoyancy: only the kinetic energy remains."""
    d = system.description

    def still(b):
        return dataclasses.replace(b, damping=(0.0,) * 6)

    arm = dataclasses.replace(d.arm, links=tuple(still(b) for b in d.arm.links))
    env = Environment(d.environment.water_density, 0.0, (0.0, 0.0, 0.0))
    return HCTSystem(dataclasses.replace(d, vehicle=still(d.vehicle), arm=arm, environment=env))


def _rk4_energy_drift(system: HCTSystem, q: np.ndarray, qd: np.ndarray, dt: float,
                      t_end: float) -> float:
    dyn = system.dynamics

    def f(x):
        qq, vv = x[: system.n_q], x[system.n_q :]
        acc = np.linalg.solve(dyn.mass_matrix(qq), -dyn.bias(qq, vv, np.zeros(system.n_q)))
        return np.concatenate([vv, acc])

    def energy(x):
        qq, vv = x[: system.n_q], x[system.n_q :]
        return 0.5 * vv @ dyn.mass_matrix(qq) @ vv

    x = np.concatenate([q, qd])
    e0 = energy(x)
    worst = 0.0
    for k in range(int(round(t_end / dt))):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        if k % 100 == 99:
            worst = max(worst, abs(energy(x) - e0) / e0)
    return max(worst, abs(energy(x) - e0) / e0)


def test_energy_conserved_rk4_10s_at_1ms(spatial):
    """Spec: <= 1e-6 relative energy drift over 10 s with RK4 at 1 ms."""
    system = conservative(spatial)
    q = system.default_configuration().copy()
    qd = np.array([0.3, -0.2, 0.1, 0.2, -0.1, 0.3, 0.8, -0.6, 1.0])
    assert np.abs(system.damping(q, qd)).max() == 0.0
    assert np.abs(system.restoring(q)).max() == 0.0
    drift = _rk4_energy_drift(system, q, qd, 1e-3, 10.0)
    assert drift <= 1e-6, drift


def test_energy_conserved_random_chain():
    system = conservative(random_spatial_system(4))
    rng = np.random.default_rng(5)
    q = random_q(system, rng)
    q[3:6] = rng.uniform(-0.3, 0.3, 3)
    qd = 0.3 * rng.normal(size=system.n_q)
    assert _rk4_energy_drift(system, q, qd, 1e-3, 2.0) <= 1e-6


def test_bias_is_sum_of_terms(chains, rng):
    for system in chains:
        q = random_q(system, rng)
        qd = _velocity(system, rng)
        qdd = rng.normal(size=system.n_q)
        mm, cqd, dd, qq = system.dynamics_terms(q, qd)
        h = system.bias(q, qd, qdd)
        assert np.allclose(h, mm @ qdd + cqd + dd + qq, atol=1e-9 * np.abs(h).max())
        # the static bias is the qd = qdd = 0 case
        assert np.allclose(system.bias(q), system.bias(q, np.zeros(system.n_q), None))


def test_no_current_no_motion_no_damping(rng):
    system = random_spatial_system(2)
    d = system.description
    still = HCTSystem(dataclasses.replace(
        d, environment=dataclasses.replace(d.environment, current=(0.0, 0.0, 0.0))))
    q = random_q(still, rng)
    assert np.abs(still.damping(q, np.zeros(still.n_q))).max() == 0.0


def test_current_gives_munk_moment_at_rest():
    """A vehicle at rest in a current feels the Munk yaw moment ``(A_v - A_u) u_r v_r``.

    Fossen's ``C_A(nu_r) nu_r`` at ``nu_r = (u_r, v_r, 0, 0, 0, 0)``: the angular
    part of ``nu_r x* (M_A nu_r)`` is ``(u_r, v_r, 0) x (A_u u_r, A_v v_r, 0)``.
    The arm's links get no added mass and no drag, the vehicle no drag and its
    COB at the origin, so this moment is all of the ``C qd`` term at rest.
    """
    d = models.spatial_example_description()
    veh = dataclasses.replace(d.vehicle, cob=(0.0, 0.0, 0.0), damping=(0.0,) * 6,
                              added_mass=(20.0, 300.0, 400.0, 0.0, 0.0, 0.0))
    links = tuple(dataclasses.replace(lk, added_mass=(0.0,) * 6, damping=(0.0,) * 6)
                  for lk in d.arm.links)
    env = dataclasses.replace(d.environment, current=(0.4, 0.0, 0.0))
    system = HCTSystem(dataclasses.replace(d, vehicle=veh, arm=dataclasses.replace(
        d.arm, links=links), environment=env))
    q = system.default_configuration().copy()
    q[5] = 0.3  # yawed: the current has body components (0.4 cos, -0.4 sin, 0)
    zero = np.zeros(system.n_q)
    assert np.abs(system.damping(q, zero)).max() == 0.0
    d_rest = system.dynamics_terms(q, zero)[1]
    assert np.allclose(system.bias(q) - system.restoring(q), d_rest, atol=1e-12)
    u, v = -0.4 * np.cos(0.3), 0.4 * np.sin(0.3)  # body velocity relative to the water
    assert d_rest[5] == pytest.approx((300.0 - 20.0) * u * v, rel=1e-9)
    assert np.allclose(d_rest[:5], 0.0, atol=1e-12)


def embed_planar(desc: SystemDescription) -> SystemDescription:
    """The planar description as a spatial one moving in the x-z plane."""

    def pt(v):
        return (v[0], 0.0, v[1])

    def body(b, **kw):
        dx, dz, dm = b.damping
        return dataclasses.replace(
            b, com=pt(b.com), cob=pt(b.cob), damping=(dx, dz, dz, dm, dm, dm),
            added_mass=None if b.added_mass is None else
            (b.added_mass[0], b.added_mass[1], b.added_mass[1], 0.0, b.added_mass[2],
             b.added_mass[2]), inertia=None, **kw)

    links = []
    for lk in desc.arm.links:
        joint = None if lk.joint is None else Joint(
            lk.joint.name, lk.joint.torque_min, lk.joint.torque_max, axis=(0.0, 1.0, 0.0),
            offset=lk.joint.offset)
        links.append(body(lk, joint=joint))
    thr = tuple(dataclasses.replace(t, position=pt(t.position), direction=pt(t.direction))
                for t in desc.thrusters)
    cab = tuple(dataclasses.replace(c, anchor=pt(c.anchor), attachment=pt(c.attachment))
                for c in desc.cables)
    arm = dataclasses.replace(desc.arm, mount_position=pt(desc.arm.mount_position),
                              mount_orientation=(0.0, desc.arm.mount_orientation[0], 0.0),
                              links=tuple(links))
    env = dataclasses.replace(desc.environment, current=pt(desc.environment.current))
    return dataclasses.replace(desc, dimension="spatial", vehicle=body(desc.vehicle),
                               thrusters=thr, cables=cab, arm=arm, environment=env,
                               default_configuration=None)


PLANE = [0, 2, 4, 6, 7]  # x, z, pitch, q1, q2 in the spatial q


def _lift(qp):
    q = np.zeros(8)
    q[PLANE] = qp
    return q


@pytest.mark.parametrize("added", ["default", "none"])
def test_paper_system_embedded_in_3d_gives_planar_matrices(rng, added):
    """x-z motions of the embedded paper system (current on): the planar M, C, D, Q, bias.

    The two models are written independently (planar: point Jacobians and
    Christoffel symbols of M in generalized coordinates; spatial: recursive
    Newton-Euler in body coordinates); ``none`` also removes the added mass.
    """
    desc = models.paper_planar_description()
    if added == "none":
        zero = (0.0, 0.0, 0.0)
        links = tuple(dataclasses.replace(lk, added_mass=zero) for lk in desc.arm.links)
        desc = dataclasses.replace(desc, vehicle=dataclasses.replace(desc.vehicle,
                                                                     added_mass=zero),
                                   arm=dataclasses.replace(desc.arm, links=links))
    planar = HCTSystem(desc)
    spatial = HCTSystem(embed_planar(desc))
    for _ in range(5):
        qp = random_q(planar, rng)
        qdp = rng.normal(size=5)
        qddp = rng.normal(size=5)
        q, qd, qdd = _lift(qp), _lift(qdp), _lift(qddp)
        ms = spatial.mass_matrix(q)
        assert np.allclose(ms[np.ix_(PLANE, PLANE)], planar.mass_matrix(qp), atol=1e-9)
        out = [1, 3, 5]  # y, roll, yaw: no coupling to x-z motions
        assert np.allclose(ms[np.ix_(out, PLANE)], 0.0, atol=1e-9)
        for fs, fp in [
            (spatial.coriolis_matrix(q, qd)[np.ix_(PLANE, PLANE)],
             planar.coriolis_matrix(qp, qdp)),
            (spatial.damping(q, qd)[PLANE], planar.damping(qp, qdp)),
            (spatial.dynamics_terms(q, qd)[1][PLANE], planar.dynamics_terms(qp, qdp)[1]),
            (spatial.bias(q)[PLANE], planar.bias(qp)),
            (spatial.restoring(q)[PLANE], planar.restoring(qp)),
            (spatial.bias(q, qd, qdd), _lift(planar.bias(qp, qdp, qddp))),
            (spatial.actuation_matrix(q)[PLANE], planar.actuation_matrix(qp)),
        ]:
            assert np.allclose(fs, fp, atol=1e-8 * max(1.0, np.abs(fp).max()))


@pytest.mark.parametrize("which", [0, *SEEDS])
def test_against_pinocchio_rigid_bodies(which, rng):
    pytest.importorskip("pinocchio", reason="Pinocchio cross-check: install the [pinocchio] extra")
    from hctctrl.model.pinocchio_model import pinocchio_model, rigid_part

    base = models.spatial_example() if which == 0 else random_spatial_system(which)
    system = rigid_part(base)
    pm = pinocchio_model(system)
    pin, model, perm = pm.pin, pm.model, pm.perm
    data = model.createData()
    # pinocchio's q: (x, y, z, yaw, pitch, roll, joints); ours (x, y, z, roll, pitch, yaw, ...)
    for _ in range(3):
        q = random_q(system, rng)
        qd = _velocity(system, rng)
        qdd = rng.normal(size=system.n_q)
        mp = pin.crba(model, data, q[perm])
        mp = np.triu(mp) + np.triu(mp, 1).T
        m_ours = np.empty_like(mp)
        m_ours[np.ix_(perm, perm)] = mp
        assert np.allclose(system.mass_matrix(q), m_ours, rtol=1e-9, atol=1e-9)
        tau = np.empty(system.n_q)
        tau[perm] = pin.rnea(model, data, q[perm], qd[perm], qdd[perm])
        assert np.allclose(system.bias(q, qd, qdd), tau, rtol=1e-9, atol=1e-8)


def test_pinocchio_model_refuses_planar(paper):
    from hctctrl.exceptions import ModelError
    from hctctrl.model.pinocchio_model import pinocchio_model

    with pytest.raises(ModelError, match="needs a spatial system"):
        pinocchio_model(paper)


def test_compiled_rk4_step_matches_python_rk4(spatial, rng):
    """The evaluator's one-call RK4 step equals RK4 written out on the model's M and bias."""
    ev = spatial.dynamics_evaluator()
    dyn = spatial.dynamics
    q = random_q(spatial, rng)
    qd = _velocity(spatial, rng)
    tau = rng.normal(size=spatial.n_q) * 20.0
    dt = 1e-3

    def acc(x, v):
        return np.linalg.solve(dyn.mass_matrix(x), tau - dyn.bias(x, v, np.zeros(spatial.n_q)))

    k1 = acc(q, qd)
    k2 = acc(q + 0.5 * dt * qd, qd + 0.5 * dt * k1)
    v2 = qd + 0.5 * dt * k1
    k3 = acc(q + 0.5 * dt * v2, qd + 0.5 * dt * k2)
    v3 = qd + 0.5 * dt * k2
    k4 = acc(q + dt * v3, qd + dt * k3)
    v4 = qd + dt * k3
    q_ref = q + dt / 6 * (qd + 2 * v2 + 2 * v3 + v4)
    qd_ref = qd + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    q1, qd1 = ev.rk4_step(q, qd, tau, dt)
    assert np.allclose(q1, q_ref, atol=1e-13) and np.allclose(qd1, qd_ref, atol=1e-10)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_compiled_spatial_kernels_restricted_to_the_plane_are_the_planar_ones(seed):
    """The evaluator and the RK4 step on the embedded paper system equal the planar ones.

    The planar kernel (closed-form Lagrangian in complex numbers) and the
    spatial one (CRBA and Newton-Euler in body coordinates) share only the
    generic RK4 and the Cholesky solve; on x-z states, in a current, they must
    give the same M, C qd + D + Q, tip, J_e, Jdot_e qd, step and ``qdd``.
    """
    rng = np.random.default_rng(seed)
    desc = models.paper_planar_description()
    planar, spatial = HCTSystem(desc), HCTSystem(embed_planar(desc))
    ev_p, ev_s = planar.dynamics_evaluator(), spatial.dynamics_evaluator()
    assert (ev_p.n_e, ev_s.n_e) == (2, 3)
    cur = 0.4 * rng.standard_normal(2)
    ev_p.current = tuple(cur)
    ev_s.current = (cur[0], 0.0, cur[1])
    xz = [0, 2]
    for _ in range(5):
        qp, qdp = random_q(planar, rng), rng.normal(size=5)
        q, qd = _lift(qp), _lift(qdp)
        mm_p, n_p, x_p, j_p, jd_p = ev_p.evaluate(qp, qdp)
        mm_s, n_s, x_s, j_s, jd_s = ev_s.evaluate(q, qd)
        scale = max(1.0, np.abs(n_p).max())
        assert np.allclose(mm_s[np.ix_(PLANE, PLANE)], mm_p, rtol=1e-10, atol=1e-9)
        assert np.allclose(n_s[PLANE], n_p, rtol=1e-10, atol=1e-9 * scale)
        assert np.allclose(n_s[[1, 3, 5]], 0.0, atol=1e-9 * scale)  # no force out of the plane
        assert np.allclose(x_s[xz], x_p, atol=1e-12) and abs(x_s[1]) < 1e-12
        assert np.allclose(j_s[np.ix_(xz, PLANE)], j_p, atol=1e-12)
        assert np.allclose(jd_s[xz], jd_p, atol=1e-10)
        tau_p = 30.0 * rng.normal(size=5)
        q1p, qd1p = ev_p.rk4_step(qp, qdp, tau_p, 1e-3)
        q1, qd1 = ev_s.rk4_step(q, qd, _lift(tau_p), 1e-3)
        assert np.allclose(q1[PLANE], q1p, rtol=0, atol=1e-13)
        assert np.allclose(qd1[PLANE], qd1p, rtol=0, atol=1e-10)
        assert np.allclose(qd1[[1, 3, 5]], 0.0, atol=1e-10)
        f_a = rng.uniform(*planar.actuator_bounds())
        f_e = rng.uniform(-100, 100, 2)
        a_p = ev_p.acceleration((mm_p, n_p, x_p, j_p, jd_p), planar.actuation_matrix(qp), f_a,
                                f_e)
        a_s = ev_s.acceleration((mm_s, n_s, x_s, j_s, jd_s), spatial.actuation_matrix(q), f_a,
                                np.array([f_e[0], 0.0, f_e[1]]))
        assert np.allclose(a_s[PLANE], a_p, rtol=1e-9, atol=1e-9)
