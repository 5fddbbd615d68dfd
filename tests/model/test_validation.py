"""The shared input checks of hctctrl._validation (used by model, capability and allocator)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hctctrl._validation import as_float, as_int, as_mask, as_matrix, as_vector, short_repr
from hctctrl.exceptions import AllocationError, CapabilityError, ModelError


@pytest.mark.parametrize(("value", "message"), [
    ("145", r"x = '145' is a string, not a number"),
    (True, r"x = True is a boolean, not a number"),
    (np.bool_(False), r"is a boolean, not a number"),
    (1 + 2j, r"is a complex number, not a number"),
    ([1.0], r"x = \[1.0\] is a list, not a number"),
    (None, r"x = None is a NoneType, not a number"),
    (float("nan"), r"x = nan is not finite"),
    (-float("inf"), r"x = -inf is not finite"),
])
def test_as_float_is_strict(value, message):
    with pytest.raises(ModelError, match=message):
        as_float("x", value)


def test_as_float_accepts_numpy_numbers_and_checks_ranges():
    assert as_float("x", np.float32(1.5)) == 1.5
    assert as_float("x", np.int64(3)) == 3.0
    assert as_float("x", np.array(2.0)) == 2.0
    assert as_float("x", 0.0, low=0.0) == 0.0
    with pytest.raises(AllocationError, match=r"ls_weight = 0.0 must be positive \(a penalty\)"):
        as_float("ls_weight", 0.0, AllocationError, low=0.0, low_open=True, why="a penalty")
    with pytest.raises(ModelError, match=r"x = 11.0 s must be <= 10"):
        as_float("x", 11, high=10.0, unit="s")


@pytest.mark.parametrize(("value", "message"), [
    ("12", r"v = '12' is a string; pass a sequence of numbers"),
    ([True, False], r"contains booleans"),
    ([1.0, "2"], r"contains strings"),
    ([1 + 1j, 0.0], r"contains complex numbers"),
    ([[1.0, 2.0], [3.0]], r"is not a sequence of numbers \(ragged or nested\?\)"),
    ({"a": 1}, r"is a table"),
    ([1.0, np.nan], r"contains NaN or inf"),
    ([[1.0, 2.0]], r"must be a 1-D vector, got shape \(1, 2\)"),
])
def test_as_vector_is_strict(value, message):
    with pytest.raises(CapabilityError, match=message):
        as_vector("v", value, error=CapabilityError)


def test_as_vector_keeps_float_arrays_and_converts_ints():
    a = np.array([1.0, 2.0])
    assert as_vector("v", a) is a
    assert as_vector("v", [1, 2], 2).dtype == np.float64
    assert as_vector("v", 3.0, 1).tolist() == [3.0]
    with pytest.raises(ModelError, match=r"v must have length 3, got length 2"):
        as_vector("v", a, 3)


def test_as_matrix_is_strict():
    with pytest.raises(ModelError, match="contains booleans"):
        as_matrix("A", [[True, False]])
    assert as_matrix("A", [[1, 2]]).dtype == np.float64


@pytest.mark.parametrize(("value", "message"), [
    (2.5, r"n = 2.5 is a float, not an integer"), (True, r"is a boolean, not an integer"),
    ("3", r"is a string, not an integer"), (1, r"n = 1 must be >= 2"),
])
def test_as_int(value, message):
    with pytest.raises(CapabilityError, match=message):
        as_int("n", value, CapabilityError, low=2)
    assert as_int("n", np.int32(5), low=2) == 5


@pytest.mark.parametrize("value", [["False"] * 3, [np.nan] * 3, [0.5, 1.0, 0.0], [2, 0, 1],
                                   "TTT"])
def test_as_mask_refuses_what_bool_would_read_as_true(value):
    with pytest.raises(AllocationError, match=r"mask = .* (must hold booleans|is a string)"):
        as_mask("mask", value, 3, AllocationError)


def test_as_mask_accepts_booleans_and_0_1():
    assert as_mask("m", [True, False, True], 3).tolist() == [True, False, True]
    assert as_mask("m", np.array([1, 0, 1]), 3).tolist() == [True, False, True]
    with pytest.raises(ModelError, match=r"m must be a boolean array of shape \(3,\), got shape "
                       r"\(2,\); order is a, b, c"):
        as_mask("m", [True, False], 3, hint="order is a, b, c")


@given(st.recursive(st.integers(), lambda c: st.lists(c, max_size=3), max_leaves=50))
def test_short_repr_is_short(value):
    assert len(short_repr(value)) <= 80


def test_short_repr_survives_deep_nesting():
    deep: list = []
    for _ in range(100_000):
        deep = [deep]
    assert short_repr(deep).startswith("<deeply nested list>")
