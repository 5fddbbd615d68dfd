"""Registry of QP backends: ``daqp``, ``proxsuite``, ``osqp`` and ``qpsolvers:<name>``.

A backend is available when its Python package imports; nothing is imported
until a backend is asked for.
"""

from __future__ import annotations

import importlib.util

from hctctrl.allocation.backends.base import Backend, BackendResult
from hctctrl.exceptions import SolverNotAvailable

#: Persistent backends in order of preference (the first available is the default).
PERSISTENT = ("daqp", "proxsuite", "osqp")
_MODULES = {"daqp": "daqp", "proxsuite": "proxsuite", "osqp": "osqp"}


def _installed(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def available_backends() -> list[str]:
    """Names of the backends that can be created here."""
    names = [n for n in PERSISTENT if _installed(_MODULES[n])]
    if _installed("qpsolvers"):
        import qpsolvers

        names += [f"qpsolvers:{s}" for s in qpsolvers.available_solvers]
    return names


def make_backend(name: str, n: int, n_eq: int) -> Backend:
    """Create backend ``name`` for ``n`` variables and ``n_eq`` equality rows."""
    if name in _MODULES:
        if not _installed(_MODULES[name]):
            raise _missing(name)
        if name == "daqp":
            from hctctrl.allocation.backends.daqp_ import DaqpBackend

            return DaqpBackend(n, n_eq)
        if name == "proxsuite":
            from hctctrl.allocation.backends.proxsuite_ import ProxsuiteBackend

            return ProxsuiteBackend(n, n_eq)
        from hctctrl.allocation.backends.osqp_ import OsqpBackend

        return OsqpBackend(n, n_eq)
    if name.startswith("qpsolvers:"):
        solver = name.split(":", 1)[1]
        if not _installed("qpsolvers"):
            raise _missing(name)
        import qpsolvers

        if solver not in qpsolvers.available_solvers:
            raise _missing(name)
        from hctctrl.allocation.backends.qpsolvers_ import QpsolversBackend

        return QpsolversBackend(n, n_eq, solver)
    raise _missing(name)


def _missing(name: str) -> SolverNotAvailable:
    return SolverNotAvailable(
        f"solver = {name!r} is not available; available here: {available_backends()}. "
        "daqp, proxsuite and osqp come with hctctrl; more qpsolvers backends with "
        "pip install 'hctctrl[benchmark]'"
    )


__all__ = ["PERSISTENT", "Backend", "BackendResult", "available_backends", "make_backend"]
