"""Test helpers: seeded random systems and configurations, central differences."""

from __future__ import annotations

import numpy as np

from hctctrl.model.description import (
    Arm,
    Cable,
    Environment,
    Joint,
    Link,
    SystemDescription,
    Thruster,
    Vehicle,
)
from hctctrl.model.system import HCTSystem


def random_system(seed: int) -> HCTSystem:
    """A random planar system: 3-6 thrusters, 0-3 cables, 1-3 joints (fully actuated)."""
    rng = np.random.default_rng(seed)
    n_t = int(rng.integers(3, 7))
    n_c = int(rng.integers(0, 4))
    n_m = int(rng.integers(1, 4))
    thrusters = []
    for i in range(n_t):
        ang = rng.uniform(0, 2 * np.pi)
        lim = rng.uniform(20, 100)
        thrusters.append(Thruster(f"t{i}", tuple(rng.uniform(-0.5, 0.5, 2)),
                                  (np.cos(ang), np.sin(ang)), -lim, lim))
    cables = []
    for j in range(n_c):
        lo = rng.uniform(0, 30)
        cables.append(Cable(f"c{j}", (rng.uniform(-20, 20), rng.uniform(-15, -5)),
                            tuple(rng.uniform(-0.5, 0.5, 2)), lo, lo + rng.uniform(100, 1000)))
    links = []
    for k in range(n_m):
        tau = rng.uniform(20, 200)
        links.append(Link(name=f"l{k}", length=rng.uniform(0.2, 0.6), width=0.1,
                          mass=rng.uniform(3, 10), volume=rng.uniform(0.002, 0.01),
                          com=(0.2, 0.0), cob=(0.21, 0.0), damping=(-5.0, -20.0, -1.0),
                          joint=Joint(f"j{k}", -tau, tau)))
    vehicle = Vehicle(name="v", length=1.0, width=0.5, mass=100.0, volume=0.1,
                      com=(0.0, 0.02), cob=(0.0, -0.02), damping=(-50.0, -60.0, -40.0))
    desc = SystemDescription(
        name=f"random{seed}", dimension="planar", vehicle=vehicle, thrusters=tuple(thrusters),
        cables=tuple(cables), arm=Arm((0.3, 0.1), (-1.0,), tuple(links)),
        environment=Environment(1025.0, 9.81, (0.1, 0.0)),
        default_configuration=(0.0, 0.0, 0.0, *rng.uniform(-1, 1, n_m)),
    )
    return HCTSystem(desc)


H = 1e-6  # central-difference step


def central_diff(fun, q, h=H):
    cols = []
    for k in range(q.size):
        e = np.zeros_like(q)
        e[k] = h
        cols.append((fun(q + e) - fun(q - e)) / (2 * h))
    return np.stack(cols, axis=-1)


def random_q(system, rng: np.random.Generator) -> np.ndarray:
    """A random configuration around the default one."""
    q = system.default_configuration().copy()
    q[: system.n_v] += rng.uniform(-1.0, 1.0, system.n_v) * np.r_[
        np.ones(system.n_e), 0.4 * np.ones(system.n_v - system.n_e)
    ]
    q[system.n_v :] = rng.uniform(-np.pi, np.pi, system.n_m)
    return q


def random_spatial_system(seed: int, n_m: int | None = None) -> HCTSystem:
    """A random spatial system: 6-8 thrusters, 0-4 cables, 1-6 joints on random axes.

    Bodies get random COMs and COBs off their axes (so every coupling of the
    inertia is exercised), random diagonal inertias and added masses, and some
    links are rigid (no joint).
    """
    rng = np.random.default_rng(seed)
    n_t = int(rng.integers(6, 9))
    n_c = int(rng.integers(0, 5))
    n_m = int(rng.integers(1, 7)) if n_m is None else n_m
    thrusters = [
        Thruster(f"t{i}", tuple(rng.uniform(-0.5, 0.5, 3)), tuple(rng.normal(size=3)), -60, 60)
        for i in range(n_t)
    ]
    cables = [
        Cable(f"c{j}", (rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-15, -5)),
              tuple(rng.uniform(-0.5, 0.5, 3)), 10.0, 800.0)
        for j in range(n_c)
    ]

    def body(cls, name, **kw):
        return cls(name=name, length=rng.uniform(0.2, 0.6), width=rng.uniform(0.05, 0.2),
                   mass=rng.uniform(3, 10), volume=rng.uniform(0.002, 0.01),
                   com=tuple(rng.uniform(-0.1, 0.3, 3)), cob=tuple(rng.uniform(-0.1, 0.3, 3)),
                   damping=tuple(-rng.uniform(1, 30, 6)),
                   added_mass=tuple(rng.uniform(0.0, 5.0, 6)),
                   inertia=tuple(rng.uniform(0.01, 0.3, 3)), **kw)

    links = []
    k = 0
    while k < n_m:
        if links and rng.uniform() < 0.2:
            links.append(body(Link, f"rigid{len(links)}"))
            continue
        links.append(body(Link, f"l{k}", joint=Joint(f"j{k}", -100, 100,
                                                     axis=tuple(rng.normal(size=3)),
                                                     offset=float(rng.uniform(-1, 1)))))
        k += 1
    vehicle = Vehicle(name="v", length=1.2, width=0.7, mass=120.0, volume=0.12,
                      com=(0.01, -0.02, 0.05), cob=(-0.01, 0.01, -0.05),
                      damping=(-50.0, -60.0, -70.0, -20.0, -25.0, -15.0),
                      added_mass=(20.0, 60.0, 80.0, 5.0, 9.0, 7.0), inertia=(8.0, 12.0, 14.0))
    desc = SystemDescription(
        name=f"random_spatial{seed}", dimension="spatial", vehicle=vehicle,
        thrusters=tuple(thrusters), cables=tuple(cables),
        arm=Arm(tuple(rng.uniform(-0.4, 0.4, 3)), tuple(rng.uniform(-1, 1, 3)), tuple(links)),
        environment=Environment(1025.0, 9.81, tuple(rng.uniform(-0.3, 0.3, 3))),
        default_configuration=(0.0, 0.0, 10.0, *rng.uniform(-0.5, 0.5, 3),
                               *rng.uniform(-1, 1, n_m)),
    )
    return HCTSystem(desc)
