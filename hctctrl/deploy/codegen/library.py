"""The generated allocator loaded with ``ctypes`` (tests, benchmark, checks before flashing).

:func:`build` generates, compiles (with :mod:`.toolchain`'s strict flags) and
loads the C allocator of an :class:`~hctctrl.allocation.Allocator`, together
with a small harness (``c/harness.c``: a batch of calls in one C loop, one call
timed inside C) that is not part of ``export-c``'s output.
"""

from __future__ import annotations

import ctypes
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import FloatArray
from hctctrl.allocation import Allocator
from hctctrl.deploy.codegen.generator import generate, write
from hctctrl.deploy.codegen.toolchain import compile_shared

_D = ctypes.POINTER(ctypes.c_double)
_I = ctypes.POINTER(ctypes.c_int)


def _ptr(a: np.ndarray, kind: Any = _D) -> Any:
    return a.ctypes.data_as(kind)


class CAllocator:
    """One generated allocator in a shared library: its workspace and its calls.

    Parameters
    ----------
    library : pathlib.Path
        The shared library (generated files and the harness).
    n_q, n_a : int
        The system's sizes.
    """

    def __init__(self, library: Path, n_q: int, n_a: int) -> None:
        self.lib = lib = ctypes.CDLL(str(library))
        self.n_q, self.n_a = n_q, n_a
        lib.hct_alloc_size.restype = ctypes.c_size_t
        lib.hct_alloc_init.restype = ctypes.c_int
        lib.hct_allocate.restype = ctypes.c_int
        lib.hct_alloc_iterations.restype = ctypes.c_int
        lib.hct_alloc_ls_steps.restype = ctypes.c_int
        lib.hct_harness_timed.restype = ctypes.c_int
        lib.hct_set_available.restype = None
        lib.hct_harness_batch.restype = None
        self._ws = ctypes.create_string_buffer(int(lib.hct_alloc_size()))
        if lib.hct_alloc_init(self._ws) != 0:
            raise RuntimeError("hct_alloc_init failed")
        self._ns = ctypes.c_longlong(0)
        table = (ctypes.c_char_p * n_a).in_dll(lib, "hct_actuator_names")
        #: The actuator names of the C table, in the order of ``f_a``.
        self.names = [(table[k] or b"").decode() for k in range(n_a)]

    def reset(self) -> None:
        """``hct_alloc_init`` again: every actuator available, ``f_prev = f_ref`` clipped."""
        self.lib.hct_alloc_init(self._ws)

    def allocate(self, q: FloatArray, f_q: FloatArray) -> tuple[int, FloatArray]:
        """``hct_allocate``: the return code and ``f_a`` (n_a,).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        f_q : FloatArray
            Desired generalized force (n_q,) [N, N m].
        """
        qq = np.ascontiguousarray(q, dtype=float)
        fq = np.ascontiguousarray(f_q, dtype=float)
        f_a = np.zeros(self.n_a)
        code = self.lib.hct_allocate(self._ws, _ptr(qq), _ptr(fq), _ptr(f_a))
        return int(code), f_a

    def timed(self, q: FloatArray, f_q: FloatArray, f_a: FloatArray) -> tuple[int, int]:
        """One call timed inside C: ``(code, nanoseconds)``; ``f_a`` written.

        ``q``, ``f_q``, ``f_a`` must be C-contiguous float64 arrays (not checked).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        f_q : FloatArray
            Desired generalized force (n_q,) [N, N m].
        f_a : FloatArray
            Actuator commands (n_a,) [N, N m]: thrusters, cables, joints.
        """
        code = self.lib.hct_harness_timed(self._ws, _ptr(q), _ptr(f_q), _ptr(f_a),
                                          ctypes.byref(self._ns))
        return int(code), int(self._ns.value)

    def iterations(self) -> int:
        """Dual Newton iterations of the last call."""
        return int(self.lib.hct_alloc_iterations(self._ws))

    def ls_steps(self) -> int:
        """Least-squares active-set changes of the last call (0 when it was not needed)."""
        return int(self.lib.hct_alloc_ls_steps(self._ws))

    def set_available(self, mask: ArrayLike) -> None:
        """``hct_set_available`` with ``mask`` (n_a,) truthy = available.

        Parameters
        ----------
        mask : array_like
            Booleans (or 0/1) in f_a order (n_a,): True = available.
        """
        m = np.ascontiguousarray(np.asarray(mask, dtype=bool), dtype=np.uint8)
        self.lib.hct_set_available(self._ws, m.ctypes.data_as(ctypes.POINTER(ctypes.c_ubyte)))

    def allocate_many(self, qs: FloatArray, f_qs: FloatArray
                      ) -> tuple[np.ndarray, FloatArray, np.ndarray, np.ndarray]:
        """The rows in order in one C loop: ``(codes, f_a, iterations, ls_steps)``.

        Parameters
        ----------
        qs : FloatArray
            Configurations (n, n_q) [m, rad], one per tick.
        f_qs : FloatArray
            Desired generalized forces (n, n_q) [N, N m].
        """
        qq = np.ascontiguousarray(qs, dtype=float)
        fq = np.ascontiguousarray(f_qs, dtype=float)
        n = qq.shape[0]
        f_a = np.zeros((n, self.n_a))
        codes = np.zeros(n, dtype=np.intc)
        iters = np.zeros(n, dtype=np.intc)
        steps = np.zeros(n, dtype=np.intc)
        self.lib.hct_harness_batch(self._ws, ctypes.c_int(n), _ptr(qq), _ptr(fq), _ptr(f_a),
                                   _ptr(codes, _I), _ptr(iters, _I), _ptr(steps, _I))
        return codes, f_a, iters, steps


def build(alloc: Allocator, folder: Path, compiler: str | None = None) -> CAllocator:
    """Generate ``alloc``'s C allocator into ``folder``, compile it with the harness, load it.

    Parameters
    ----------
    alloc : Allocator
        The allocator to export.
    folder : pathlib.Path
        An existing folder for the sources and the library.
    compiler : str, optional
        The C compiler; None: :func:`~hctctrl.deploy.codegen.toolchain.find_compiler`.

    Raises
    ------
    CompilerError
        When there is no compiler or the code does not compile with the strict flags.
    """
    write(generate(alloc), folder)
    harness = folder / "harness.c"
    harness.write_text((resources.files("hctctrl.deploy.codegen") / "c" / "harness.c")
                       .read_text(encoding="utf-8"), encoding="utf-8")
    lib = compile_shared([folder / "hctctrl_alloc.c", harness], folder / "libhctctrl_alloc.so",
                         include=folder, compiler=compiler)
    return CAllocator(lib, alloc.n_q, alloc.n_a)
