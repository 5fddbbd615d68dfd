"""Real-time force allocation: the QP, its backends, the F_q pre-check, the result."""

from hctctrl.allocation.allocator import Allocator, default_backend
from hctctrl.allocation.backends import available_backends
from hctctrl.allocation.problem import AllocationProblem
from hctctrl.allocation.result import AllocationResult, AllocationStatus

__all__ = [
    "AllocationProblem",
    "AllocationResult",
    "AllocationStatus",
    "Allocator",
    "available_backends",
    "default_backend",
]
