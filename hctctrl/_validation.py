"""Input checks shared by the public edges of the package.

Each helper turns user input into a ``float64`` array or float and raises the
given error class with a message that names the argument, shows the value and
says how to fix it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hctctrl.exceptions import HCTError, ModelError

FloatArray = NDArray[np.float64]


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def as_vector(
    name: str,
    value: Any,
    size: int | None = None,
    error: type[HCTError] = ModelError,
) -> FloatArray:
    """Return ``value`` as a finite 1-D float64 array, optionally of length ``size``.

    Parameters
    ----------
    name : str
        Argument name used in the error message.
    value : array_like
        The input.
    size : int, optional
        Required length.
    error : type
        Error class to raise.

    Returns
    -------
    numpy.ndarray
        A new or existing float64 array.
    """
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise error(f"{name} = {_short(value)} is not numeric; pass a sequence of numbers") from exc
    if arr.ndim != 1:
        arr = arr.reshape(-1) if arr.ndim == 0 and size == 1 else arr
    if arr.ndim != 1:
        raise error(f"{name} must be a 1-D vector, got shape {arr.shape}; pass a flat sequence")
    if size is not None and arr.shape[0] != size:
        raise error(f"{name} must have length {size}, got length {arr.shape[0]} ({_short(value)})")
    if not np.all(np.isfinite(arr)):
        raise error(f"{name} = {_short(value)} contains NaN or inf; pass finite numbers")
    return arr


def as_matrix(
    name: str,
    value: Any,
    shape: tuple[int | None, int | None] = (None, None),
    error: type[HCTError] = ModelError,
) -> FloatArray:
    """Return ``value`` as a finite 2-D float64 array with the given shape (None = any)."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise error(f"{name} is not a numeric matrix; pass a 2-D array of numbers") from exc
    if arr.ndim != 2:
        raise error(f"{name} must be 2-D, got shape {arr.shape}")
    for axis, want in enumerate(shape):
        if want is not None and arr.shape[axis] != want:
            raise error(f"{name} must have shape {shape} (None = any), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise error(f"{name} contains NaN or inf; pass finite numbers")
    return arr


def as_float(name: str, value: Any, error: type[HCTError] = ModelError) -> float:
    """Return ``value`` as a finite float."""
    try:
        out = float(value)
    except (TypeError, ValueError) as exc:
        raise error(f"{name} = {_short(value)} is not a number") from exc
    if not math.isfinite(out):
        raise error(f"{name} = {out} is not finite; pass a finite number")
    return out
