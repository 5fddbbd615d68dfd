"""Shared fixtures; tests needing an optional dependency skip when it is missing.

Hypothesis: locally every run draws new examples (and replays the failures it
has stored in ``.hypothesis/``); under CI (``CI`` set, as in ``.ci/run``) the
``ci`` profile derandomises the draws, so a CI verdict is reproducible. A
failure found locally is a bug to fix, not a reason to change the profile.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import settings

from hctctrl import models

settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    settings.load_profile("ci")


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
