"""hctctrl: hybrid cable-thruster actuated underwater vehicle-manipulator systems.

Model (:mod:`hctctrl.model`), force capability (:mod:`hctctrl.capability`) and
real-time force allocation (:mod:`hctctrl.allocation`) after El-Ghazaly,
Gouttefarde and Creuze, IROS 2015.
"""

from hctctrl.allocation import AllocationResult, AllocationStatus, Allocator
from hctctrl.capability import (
    HPolytope,
    capability_along_path,
    check_force,
    circle_path,
    end_effector_force_set,
    generalized_force_set,
    hyperplane_shifting,
)
from hctctrl.exceptions import (
    AllocationError,
    CapabilityError,
    HCTError,
    ModelError,
    SimulationError,
    SolverNotAvailable,
)
from hctctrl.model import HCTSystem, SystemDescription, load_system

__version__ = "0.1.0"

__all__ = [
    "AllocationError",
    "AllocationResult",
    "AllocationStatus",
    "Allocator",
    "HPolytope",
    "capability_along_path",
    "check_force",
    "circle_path",
    "end_effector_force_set",
    "generalized_force_set",
    "hyperplane_shifting",
    "CapabilityError",
    "HCTError",
    "HCTSystem",
    "ModelError",
    "SimulationError",
    "SolverNotAvailable",
    "SystemDescription",
    "load_system",
]
