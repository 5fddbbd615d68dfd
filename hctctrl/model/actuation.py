"""Actuation matrices: thrusters (eq. 5), cables (eq. 6) and J_a^T (eqs. 8, 9).

All wrenches on the vehicle are expressed in the vehicle frame and mapped to
generalized forces with ``J_v^T`` (eq. 4). Planar wrenches are
``(F_x, F_z, M_y)`` with ``M_y = r_z F_x - r_x F_z`` (the y component of
``r x F``); spatial wrenches are ``(F, r x F)``.

The actuator order inside ``f_a`` is always thrusters, cables, joints (eq. 7).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.exceptions import ModelError
from hctctrl.model.description import SystemDescription
from hctctrl.model.kinematics import rpy_matrix


def planar_wrench(points: FloatArray, directions: FloatArray) -> FloatArray:
    """Planar wrench columns (3, m) of unit forces along ``directions`` at ``points`` (2, m)."""
    moment = points[1] * directions[0] - points[0] * directions[1]
    return np.vstack([directions, moment])


def spatial_wrench(points: FloatArray, directions: FloatArray) -> FloatArray:
    """Spatial wrench columns (6, m) of unit forces along ``directions`` at ``points`` (3, m)."""
    return np.vstack([directions, np.cross(points.T, directions.T).T])


class Actuation:
    """Evaluates J_t^T, J_c^T(q) and J_a^T(q) for one system description.

    Everything that does not depend on ``q`` (thruster wrenches, cable geometry)
    is computed once here, so :meth:`actuation_matrix` is cheap enough for a
    control loop.
    """

    def __init__(self, desc: SystemDescription) -> None:
        self.planar = desc.dimension == "planar"
        self.n_v = 3 if self.planar else 6
        self.n_t = len(desc.thrusters)
        self.n_c = len(desc.cables)
        self.n_m = len(desc.arm.joints)
        self.n_a = self.n_t + self.n_c + self.n_m
        self.n_q = self.n_v + self.n_m
        self.cable_names = [c.name for c in desc.cables]
        pos = np.array([t.position for t in desc.thrusters]).T
        dirs = np.array([t.direction for t in desc.thrusters]).T
        wrench = planar_wrench if self.planar else spatial_wrench
        self.thruster_wrench = wrench(pos, dirs)  # J_t^T, constant
        self.thruster_wrench.setflags(write=False)
        dim = 2 if self.planar else 3
        self.anchors = np.array([c.anchor for c in desc.cables]).reshape(-1, dim).T
        self.attach = np.array([c.attachment for c in desc.cables]).reshape(-1, dim).T
        # contiguous copies for the compiled kernels
        self._tw = np.ascontiguousarray(self.thruster_wrench, dtype=float)
        self._anchors_c = np.ascontiguousarray(self.anchors, dtype=float)
        self._attach_c = np.ascontiguousarray(self.attach, dtype=float)
        self._kernel: Any = None

    def _rotation(self, q: FloatArray) -> FloatArray:
        if self.planar:
            c, s = math.cos(q[2]), math.sin(q[2])
            return np.array([[c, s], [-s, c]])
        return rpy_matrix(q[3], q[4], q[5])

    def cable_directions(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Unit vectors from B_j to A_j in the vehicle frame (dim, n_c) and lengths (n_c,) [m]."""
        dim = 2 if self.planar else 3
        rot = self._rotation(q)
        d = rot.T @ (self.anchors - q[:dim, None]) - self.attach
        length = np.sqrt(np.einsum("ij,ij->j", d, d))
        if self.n_c and np.min(length) < 1e-9:
            j = int(np.argmin(length))
            raise ModelError(
                f"cable '{self.cable_names[j]}' has zero length at q = {q.tolist()}: its anchor "
                "coincides with its attachment point; move the vehicle or the anchor"
            )
        return d / length, length

    def cable_matrix(self, q: FloatArray) -> FloatArray:
        """J_c^T(q) (n_w, n_c): cable wrenches in the vehicle frame per unit tension."""
        u, _ = self.cable_directions(q)
        wrench = planar_wrench if self.planar else spatial_wrench
        return wrench(self.attach, u)

    def actuation_matrix(self, q: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """J_a^T(q) (n_q, n_a), eq. (8); eq. (9) when the system has no cables.

        ``out`` may be a preallocated (n_q, n_a) array, overwritten in place.
        """
        if out is None:
            out = np.empty((self.n_q, self.n_a))
        self.fill_constant(out)
        self.fill(q, out)
        return out

    def fill_constant(self, out: FloatArray) -> None:
        """Write the configuration-independent entries of J_a^T into ``out`` (zeros elsewhere).

        Planar: the thrusters' moments and the joints' identity block; spatial:
        the identity block.
        """
        out[:] = 0.0
        if self.planar:
            out[2, : self.n_t] = self.thruster_wrench[2]
        if self.n_m:
            out[self.n_v :, self.n_t + self.n_c :] = np.eye(self.n_m)

    def fill(self, q: FloatArray, out: FloatArray) -> None:
        """Update the configuration-dependent entries of J_a^T in ``out``.

        ``out`` must have been prepared by :meth:`fill_constant`; this is the
        control-loop path: one compiled call, no allocation
        (:func:`hctctrl.model._compiled.planar_fill` or ``spatial_fill``).
        """
        kernel = self._kernel
        if kernel is None:
            kernel = self._load_kernel()
        code = kernel(q, self._tw, self._anchors_c, self._attach_c, out)
        if code != -1:
            self._fill_failed(q, code)

    def _load_kernel(self) -> Any:
        from hctctrl.model import _compiled  # lazy: numba only when a loop needs it

        self._kernel = _compiled.planar_fill if self.planar else _compiled.spatial_fill
        return self._kernel

    def _fill_failed(self, q: FloatArray, code: int) -> None:
        if code == -2:
            raise ModelError(
                f"q = {list(map(float, q))} has NaN or inf in its vehicle pose; pass finite values"
            )
        raise ModelError(
            f"cable '{self.cable_names[code]}' has zero length at q = {list(map(float, q))}: its "
            "anchor coincides with its attachment point; move the vehicle or the anchor"
        )
