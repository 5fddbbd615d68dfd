"""The rigid-body part of a spatial system as a Pinocchio model (optional ``[pinocchio]`` extra).

For cross-checks and comparisons only: Pinocchio's inertias are rigid-body
ones, so the model carries each body's mass, COM and rotational inertia, and
**not** its added mass, buoyancy, drag or the current (see docs/design,
"Spatial systems"). Joints: a translation (world axes), a ZYX spherical joint
(``R = Rz Ry Rx``, velocity = Euler-angle rates) and the arm's revolute
joints about their axes; rigid links are appended to their parent joint.
Pinocchio orders the attitude ``(yaw, pitch, roll)``: :data:`PinocchioModel.perm`
maps our ``q`` to its ``q`` (``q_pin = q[perm]``); gravity is ``+z`` (down).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hctctrl.exceptions import ModelError, SolverNotAvailable
from hctctrl.model.dynamics import rotational_inertia
from hctctrl.model.kinematics import SpatialChain
from hctctrl.model.rigid import rigid_part  # noqa: F401 - re-exported, its rigid part
from hctctrl.model.rotations import axis_angle
from hctctrl.model.system import HCTSystem


@dataclass(frozen=True)
class PinocchioModel:
    """A Pinocchio model of a system's rigid bodies.

    Attributes
    ----------
    pin : module
        The imported ``pinocchio`` module.
    model : pinocchio.Model
        The model; ``model.createData()`` gives its workspace.
    perm : numpy.ndarray
        Index map: ``q_pin = q[perm]`` (also for qd, qdd and generalized forces).
    """

    pin: Any
    model: Any
    perm: np.ndarray


def pinocchio_model(system: HCTSystem) -> PinocchioModel:
    """Build the rigid-body Pinocchio model of a spatial system (module notes).

    Parameters
    ----------
    system : HCTSystem
        The system.

    Raises
    ------
    SolverNotAvailable
        Pinocchio is not installed (``pip install 'hctctrl[pinocchio]'``).
    ModelError
        The system is planar.
    """
    if system.planar:
        raise ModelError("pinocchio_model needs a spatial system; this one is planar")
    try:
        import pinocchio as pin
    except ImportError as exc:
        raise SolverNotAvailable(
            "Pinocchio is not installed: pip install 'hctctrl[pinocchio]' (package 'pin')"
        ) from exc
    d = system.description
    ch = system.chain
    if not isinstance(ch, SpatialChain):  # pragma: no cover - checked above
        raise ModelError("pinocchio_model needs a spatial system")
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, d.environment.gravity, 0.0, 0.0, 0.0]))

    def inertia(body: Any) -> Any:
        return pin.Inertia(body.mass, np.asarray(body.com), np.diag(rotational_inertia(body)))

    j = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "position")
    j = model.addJoint(j, pin.JointModelSphericalZYX(), pin.SE3.Identity(), "attitude")
    model.appendBodyToJoint(j, inertia(d.vehicle), pin.SE3.Identity())
    parent, place = j, pin.SE3(ch.mount_rot, np.asarray(ch.mount))
    for b, link in enumerate(d.links, start=1):
        if b > 1:
            place = place * pin.SE3(np.eye(3), np.array([ch.lengths[b - 1], 0.0, 0.0]))
        if link.joint is None:
            model.appendBodyToJoint(parent, inertia(link), place)
            continue
        axis = np.asarray(link.joint.axis)
        place = place * pin.SE3(axis_angle(axis, link.joint.offset), np.zeros(3))
        parent = model.addJoint(parent, pin.JointModelRevoluteUnaligned(axis), place, link.name)
        model.appendBodyToJoint(parent, inertia(link), pin.SE3.Identity())
        place = pin.SE3.Identity()
    perm = np.r_[0, 1, 2, 5, 4, 3, 6 : system.n_q]
    return PinocchioModel(pin, model, perm)
