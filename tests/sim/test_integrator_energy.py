"""Energy drift of each integrator on the conservative paper system (issue 10 item 7)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hctctrl import models
from hctctrl.model.system import HCTSystem
from sim.integrator import DEFAULT_INTEGRATOR, INTEGRATORS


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
    step = INTEGRATORS[name]
    for _ in range(int(round(duration / dt))):
        q, qd = step(acc, q, qd, dt)
    assert np.linalg.norm(qd[2:]) > 0.1  # it kept turning
    return (energy(q, qd) - e0) / e0


def test_default_integrator_keeps_energy_within_a_tenth_of_a_percent():
    """Default integrator, default step (1 ms), 100 s: |dE / E| <= 0.1 %."""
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
