"""hctctrl: hybrid cable-thruster actuated underwater vehicle-manipulator systems.

Model (:mod:`hctctrl.model`), force capability (:mod:`hctctrl.capability`) and
real-time force allocation (:mod:`hctctrl.allocation`) after El-Ghazaly,
Gouttefarde and Creuze, IROS 2015.
"""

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
    "CapabilityError",
    "HCTError",
    "HCTSystem",
    "ModelError",
    "SimulationError",
    "SolverNotAvailable",
    "SystemDescription",
    "load_system",
]
