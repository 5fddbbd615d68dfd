"""Joint motor model: a first-order torque lag and saturation at the joint's limits.

``tau += (1 - exp(-dt / T)) (command - tau)``, then ``tau_min <= tau <= tau_max``
(the description's limits, known to the allocator). Default ``T = 10 ms``: the
torque bandwidth (about 16 Hz) of a geared electric manipulator joint under
current control, gearbox compliance included (typical of hydraulic and
electric ROV arms; an assumption, not one product's datasheet).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class JointMotorParams:
    """Torque lag time constant [s]."""

    tau: float = 0.01
