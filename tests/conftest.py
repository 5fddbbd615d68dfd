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
