"""The interface every QP backend implements.

A backend solves, again and again with new data,

    minimise    1/2 x^T H x + g^T x
    subject to  A x = b          (optional: ``A`` may have zero rows)
                lower <= x <= upper

keeping its workspace between calls (warm start). Dimensions are fixed at
construction.
"""

from __future__ import annotations

from typing import NamedTuple

from hctctrl._validation import FloatArray


class BackendResult(NamedTuple):
    """Raw output of one backend solve (a tuple: cheap on the hot path).

    ``status`` is ``"solved"``, ``"infeasible"`` or a solver-specific failure text.
    """

    x: FloatArray
    status: str
    iterations: int


class Backend:
    """Base class: subclasses implement :meth:`solve` and set :attr:`name`."""

    name = "base"

    def __init__(self, n: int, n_eq: int) -> None:
        self.n = n
        self.n_eq = n_eq
        #: The allocator sets this when the Hessian it last sent differs from the default.
        self.h_stale = False

    def solve(
        self, h: FloatArray, g: FloatArray, a: FloatArray, b: FloatArray,
        lower: FloatArray, upper: FloatArray, h_changed: bool,
    ) -> BackendResult:
        """Solve the QP with the given data; ``h_changed`` says H differs from last call."""
        raise NotImplementedError
