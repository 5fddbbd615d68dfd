"""Energy drift of each integrator on the conservative paper system."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hctctrl import models
from hctctrl.model.system import HCTSystem
from hctctrl.sim.integrator import DEFAULT_INTEGRATOR, INTEGRATORS, semi_implicit_euler


def _conservative() -> HCTSystem:
    """The paper system with drag, current, gravity and buoyancy off (no cables, no actuation)."""
    d = models.paper_planar_description(cables=False)

    def undamped(body):
        return dataclasses.replace(body, damping=tuple(0.0 for _ in body.damping))

    env = dataclasses.replace(d.environment, current=(0.0, 0.0), gravity=0.0)
    arm = dataclasses.replace(d.arm, links=tuple(undamped(lk) for lk in d.arm.links))
    return HCTSystem(dataclasses.replace(d, vehicle=undamped(d.vehicle), arm=arm, environment=env))


def _relative_drift(name: str, duration: float = 100.0, dt: float = 1e-3) -> float:
    system = _conservative()
    ev = system.dynamics_evaluator()
    jat, f_a, f_e = np.zeros((system.n_q, 1)), np.zeros(1), np.zeros(2)

    def acc(q, qd):
        return ev.acceleration(ev.evaluate(q, qd), jat, f_a, f_e)

    def energy(q, qd):  # gravity is off: kinetic energy only
        return 0.5 * qd @ system.mass_matrix(q) @ qd

    q = system.default_configuration().copy()
    qd = np.array([0.3, -0.2, 0.5, 1.0, -1.5])
    e0 = energy(q, qd)
    tau = np.zeros(system.n_q)
    for _ in range(int(round(duration / dt))):
        if name == "rk4":  # the plant's step: the model's compiled RK4
            q, qd = ev.rk4_step(q, qd, tau, dt)
        else:
            q, qd = semi_implicit_euler(acc, q, qd, dt)
    assert np.linalg.norm(qd[2:]) > 0.1  # it kept turning
    return (energy(q, qd) - e0) / e0


def test_default_integrator_keeps_energy_within_a_tenth_of_a_percent():
    """Default integrator (the plant's compiled ``rk4_step``), 1 ms, 100 s: |dE / E| <= 0.1 %."""
    assert DEFAULT_INTEGRATOR == "rk4"
    assert abs(_relative_drift(DEFAULT_INTEGRATOR)) <= 1e-3


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_energy_drift_of_each_integrator(name):
    """Measured drift over 20 s at 1 ms: RK4 ~1e-12, semi-implicit Euler a few percent.

    The semi-implicit Euler bound documents why it is not the default: it is
    not symplectic when M depends on q (the measured gain is about 1.5 % in
    20 s, 7 % in 100 s).
    """
    drift = _relative_drift(name, duration=20.0)
    if name == "rk4":
        assert abs(drift) <= 1e-9
    else:
        assert 1e-3 < abs(drift) < 0.2


@pytest.mark.parametrize("name", ["paper_planar", "spatial_example"])
def test_compiled_rk4_step_is_rk4_written_out(rng, name):
    """The one compiled RK4 (any chain type) equals RK4 written out on ``evaluate``'s terms.

    In a current, with a random held input: the four stages' accelerations
    ``M^-1 (tau - (C qd + D + Q))`` and the classical weights, in numpy.
    """
    system = getattr(models, name)()
    ev = system.dynamics_evaluator()
    ev.current = tuple(0.2 * rng.standard_normal(len(ev.current)))
    n, dt = system.n_q, 1e-3
    for _ in range(3):
        q = system.default_configuration() + 0.2 * rng.standard_normal(n)
        qd = rng.standard_normal(n)
        tau = 50.0 * rng.standard_normal(n)

        def acc(x, v, tau=tau):
            mm, nonlin, *_ = ev.evaluate(x, v)
            return np.linalg.solve(mm, tau - nonlin)

        k1 = acc(q, qd)
        v2 = qd + 0.5 * dt * k1
        k2 = acc(q + 0.5 * dt * qd, v2)
        v3 = qd + 0.5 * dt * k2
        k3 = acc(q + 0.5 * dt * v2, v3)
        v4 = qd + dt * k3
        k4 = acc(q + dt * v3, v4)
        q1, qd1 = ev.rk4_step(q, qd, tau, dt)
        assert np.allclose(q1, q + dt / 6 * (qd + 2 * v2 + 2 * v3 + v4), rtol=0, atol=1e-13)
        assert np.allclose(qd1, qd + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), rtol=0, atol=1e-10)
        assert not np.allclose(q1, q + dt * qd, rtol=0, atol=1e-9)  # it moved beyond Euler


@pytest.mark.parametrize("name", ["paper_planar", "spatial_example"])
def test_rk4_step_from_the_start_terms_is_rk4_step_exactly(rng, name):
    """``rk4_step_from(..., evaluate(q, qd))`` (the plant's path) gives rk4_step's bits."""
    from hctctrl import models

    system = getattr(models, name)()
    ev = system.dynamics_evaluator()
    ev.current = tuple(0.3 * rng.standard_normal(len(ev.current)))
    for _ in range(5):
        q = system.default_configuration() + 0.2 * rng.standard_normal(system.n_q)
        qd = rng.standard_normal(system.n_q)
        tau = 50.0 * rng.standard_normal(system.n_q)
        expect = ev.rk4_step(q, qd, tau, 1e-3)
        got = ev.rk4_step_from(q, qd, tau, 1e-3, ev.evaluate(q, qd))
        assert np.array_equal(got[0], expect[0]) and np.array_equal(got[1], expect[1])
        stale = ev.rk4_step_from(q, qd, tau, 1e-3, ev.evaluate(q, 2 * qd))  # it reads them
        assert not np.array_equal(stale[1], expect[1])
