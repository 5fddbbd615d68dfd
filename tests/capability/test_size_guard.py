"""Hyperplane shifting's size guard and the zero-direction ray."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from hctctrl import CapabilityError, HPolytope, hyperplane_shifting
from hctctrl.capability.hyperplane_shifting import (
    MAX_COMBINATIONS,
    _combination_batches,
    shifting_size,
)
from hctctrl.exceptions import CapabilityTooLarge


def test_size_counts_the_combinations_actually_built(rng):
    a = rng.standard_normal((5, 12))
    size = shifting_size(a, -np.ones(12), np.ones(12))
    assert size.combinations == math.comb(12, 4)
    assert hyperplane_shifting(a, -np.ones(12), np.ones(12)).n_facets == size.facets


def test_size_follows_the_reduction(paper):
    """Joint rows are 1-D factors and unavailable actuators add no generator."""
    jat = paper.actuation_matrix(paper.default_configuration())
    lo, hi = paper.actuator_bounds()
    size = shifting_size(jat, lo, hi)
    assert (size.block_rows, size.block_columns) == (3, 6)  # vehicle rows, thrusters + cables
    assert size.combinations == math.comb(6, 2)
    lo2, hi2 = lo.copy(), hi.copy()
    lo2[0] = hi2[0] = 0.0
    assert shifting_size(jat, lo2, hi2).combinations == math.comb(5, 2)


def test_6x60_refused_at_once_with_reason_and_fix(rng):
    a = rng.standard_normal((6, 60))
    with pytest.raises(CapabilityTooLarge, match=r"6 x 60 matrix needs C\(60, 5\) = 5,461,512 "
                       r"column combinations .* above max_combinations = 2,000,000; use fewer "
                       r"actuators .* max_combinations="):
        hyperplane_shifting(a, -np.ones(60), np.ones(60))
    assert issubclass(CapabilityTooLarge, CapabilityError)
    assert shifting_size(a).refusal(MAX_COMBINATIONS) is not None
    assert shifting_size(a).refusal(None) is None


def test_override_lifts_or_lowers_the_limit(rng):
    a = rng.standard_normal((4, 10))
    with pytest.raises(CapabilityTooLarge, match=r"C\(10, 3\) = 120"):
        hyperplane_shifting(a, -np.ones(10), np.ones(10), max_combinations=119)
    assert hyperplane_shifting(a, -np.ones(10), np.ones(10), max_combinations=120).n_facets == 240
    for bad in (0, -1, 2.5, True, "10"):
        with pytest.raises(CapabilityError, match="max_combinations = .* must be a positive"):
            hyperplane_shifting(a, -np.ones(10), np.ones(10), max_combinations=bad)


def test_batched_combinations_equal_itertools():
    from itertools import combinations

    got = np.concatenate(list(_combination_batches(40, 4)))  # C(40, 4) = 91390 > one batch
    assert got.shape == (math.comb(40, 4), 4)
    assert np.array_equal(got, np.array(list(combinations(range(40), 4))))


def test_batched_facets_equal_single_batch(rng, monkeypatch):
    """A set larger than one batch has the same facets as with one big batch."""
    hs = sys.modules["hctctrl.capability.hyperplane_shifting"]  # the package shadows the name
    a = rng.standard_normal((5, 14))
    one = hyperplane_shifting(a, -np.ones(14), np.ones(14))
    monkeypatch.setattr(hs, "BATCH", 37)
    monkeypatch.setattr(hs, "_SUPPORT_ELEMENTS", 50)
    many = hyperplane_shifting(a, -np.ones(14), np.ones(14))
    key = np.lexsort(np.round(one.normals, 9).T)
    key2 = np.lexsort(np.round(many.normals, 9).T)
    assert np.allclose(one.normals[key], many.normals[key2])
    assert np.allclose(one.offsets[key], many.offsets[key2])


def test_empty_matrix_refused():
    with pytest.raises(CapabilityError, match=r"A has shape \(0, 3\)"):
        hyperplane_shifting(np.zeros((0, 3)), np.zeros(3), np.ones(3))


@pytest.mark.parametrize("s", [[0.0, 0.0], [-0.0, 0.0]])
def test_ray_range_zero_direction(s):
    p = HPolytope([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]], [1.0, 1.0, 1.0, 1.0])
    with pytest.raises(CapabilityError, match=r"s = \[.*\] is the zero vector; a ray needs a "
                       "direction"):
        p.ray_range(s)


@pytest.mark.parametrize("s", [[np.nan, 1.0], [np.inf, 0.0], [1.0, -np.inf]])
def test_ray_range_non_finite_direction(s):
    p = HPolytope([[1.0, 0.0], [-1.0, 0.0]], [1.0, 1.0])
    with pytest.raises(CapabilityError, match=r"s = .* contains NaN or inf"):
        p.ray_range(s)
