"""Compiled (numba) array arguments without reference counting, for the control-loop kernels.

numba increments an array argument's reference count when a compiled function
starts (an atomic add on its ``meminfo``, a call even when there is none) and
decrements it on every way out; each view taken from it (``work[:n]``) does
the same again. Its pass that removes matching pairs gives up on kernels with
many exits: the allocator's solver had 32 increment and 152 decrement call
sites, and each of the tick's arguments cost an atomic pair per tick.

:func:`borrowed` rebinds an argument to the same array with no ``meminfo``
(``x = borrowed(x)`` on the first line): the original's increment and
decrement then meet in the first block and are removed, and every later
count on the view folds away at compile time. Valid because the caller holds
its reference for the whole call: only for arguments that the kernel neither
stores nor returns.
"""

from __future__ import annotations

from typing import Any

from numba.core import cgutils, types
from numba.extending import intrinsic

__all__ = ["borrowed", "without_meminfo"]


def without_meminfo(context: Any, builder: Any, arrtype: Any, value: Any) -> Any:
    """Code generation: the array ``value`` of type ``arrtype`` with a null ``meminfo``.

    Parameters
    ----------
    context, builder : numba code-generation context and LLVM IR builder
        Those of the intrinsic calling it.
    arrtype : numba.types.Array
        The array's numba type.
    value : llvmlite value
        The array struct.
    """
    arr = context.make_array(arrtype)(context, builder, value=value)
    arr.meminfo = cgutils.get_null_value(arr.meminfo.type)
    return arr._getvalue()


def _codegen_borrowed(context: Any, builder: Any, sig: Any, args: Any) -> Any:
    return without_meminfo(context, builder, sig.args[0], args[0])


@intrinsic
def _borrowed(typingctx, arr):  # pragma: no cover - compiled
    """``arr`` itself (same data, shape, type) holding no reference: see the module docstring."""
    if not isinstance(arr, types.Array):
        return None
    return arr(arr), _codegen_borrowed


#: ``borrowed(arr)`` in compiled code: ``arr`` without a reference (typed as its call).
borrowed: Any = _borrowed
