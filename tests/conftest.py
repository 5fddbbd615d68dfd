"""Shared fixtures; tests needing an optional dependency skip when it is missing."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl import models


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20151001)


@pytest.fixture(scope="session")
def paper():
    return models.paper_planar(cables=True)


@pytest.fixture(scope="session")
def paper_free():
    return models.paper_planar(cables=False)


@pytest.fixture(scope="session")
def spatial():
    return models.spatial_example()


def random_q(system, rng: np.random.Generator) -> np.ndarray:
    """A random configuration around the default one."""
    q = system.default_configuration().copy()
    q[: system.n_v] += rng.uniform(-1.0, 1.0, system.n_v) * np.r_[
        np.ones(system.n_e), 0.4 * np.ones(system.n_v - system.n_e)
    ]
    q[system.n_v :] = rng.uniform(-np.pi, np.pi, system.n_m)
    return q
