"""The task frame: where the vehicle and the task live in ``q`` and in the world.

Every place of :mod:`hctctrl.sim` that needs to know which entries of ``q``
are the vehicle's position and attitude, which way the task force points or in
which plane the tip moves reads it from a :class:`TaskFrame`. One class serves
both task dimensions; the end-effector dimension ``n_e`` is its only input and
the layout follows from it (:data:`LAYOUTS`):

* ``n_e = 2`` (:data:`PLANAR`, the paper's system): ``q = (x, z, theta, q_m)``
  [m, m, rad, rad]; the tip moves in the x-z plane, the circle lies in it; the
  task force is applied along ``s = (0, -1)`` (up, z points down);
* ``n_e = 3`` (:data:`SPATIAL`): ``q = (x, y, z, roll, pitch, yaw, q_m)``; the
  tip goes around a horizontal circle (x-y) and presses up along
  ``s = (0, 0, -1)`` on the surface above it (a *lifting* task, where the
  cables, which pull up, matter).

Conventions (those of :mod:`hctctrl.model`): world frame x forward, z down.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hctctrl.exceptions import ConfigurationError

if TYPE_CHECKING:
    from hctctrl.model.system import HCTSystem


class FrameLayout(NamedTuple):
    """What the end-effector dimension fixes (one row of :data:`LAYOUTS`).

    Attributes
    ----------
    n_v : int
        Vehicle coordinates in ``q`` (position, then attitude).
    pitch : int
        Entry of ``q`` that is the vehicle pitch (the attitude the posture search varies).
    posture_steps : int
        Grid values per axis of the start-posture search
        (:func:`hctctrl.sim.task.capable_posture`).
    posture_joints : int | None
        Arm joints on that grid (the first ones: those that place the wrist);
        None: all of them.
    """

    n_v: int
    pitch: int
    posture_steps: int
    posture_joints: int | None


#: n_e -> layout: planar (x, z, theta) searched on 9 values of pitch and every
#: joint; spatial (x, y, z, roll, pitch, yaw) on 5 values of pitch and the first
#: three joints (5^4 = 625 postures, about 2 s; six joints would be 5^7 = 78125).
LAYOUTS: dict[int, FrameLayout] = {
    2: FrameLayout(n_v=3, pitch=2, posture_steps=9, posture_joints=None),
    3: FrameLayout(n_v=6, pitch=4, posture_steps=5, posture_joints=3),
}


@dataclass(frozen=True)
class TaskFrame:
    """Index sets of ``q`` and task axes of the task with ``n_e`` tip coordinates.

    Parameters
    ----------
    n_e : int, optional
        End-effector (task) dimension: 2 planar (default), 3 spatial.

    Attributes
    ----------
    n_v : int
        Number of vehicle coordinates in ``q`` (3 planar, 6 spatial).
    position : slice
        Vehicle position in ``q`` [m]: (x, z) planar, (x, y, z) spatial.
    attitude : slice
        Vehicle attitude in ``q`` [rad]: pitch planar; roll, pitch, yaw spatial.
    s : numpy.ndarray
        Unit task-force direction in the world (n_e,): minus the last world
        axis, up (read-only).
    tangent_axis, second_axis : int
        World axes spanning the circle's plane: the start moves along
        ``tangent_axis`` (x) first, then along ``second_axis`` (z planar,
        y spatial).
    normal_axis : int
        World axis along ``s`` (z).
    searched_attitude : int
        The attitude entry of ``q`` the posture search varies (pitch).
    posture_steps : int
        Default grid values per axis of the posture search.
    posture_joints : int | None
        Default number of arm joints on the posture grid (None: all).
    """

    n_e: int = 2
    n_v: int = field(init=False)
    position: slice = field(init=False)
    attitude: slice = field(init=False)
    s: np.ndarray = field(init=False, repr=False, compare=False)
    tangent_axis: int = field(init=False)
    second_axis: int = field(init=False)
    normal_axis: int = field(init=False)
    searched_attitude: int = field(init=False)
    posture_steps: int = field(init=False)
    posture_joints: int | None = field(init=False)
    _s: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        layout = LAYOUTS.get(self.n_e) if isinstance(self.n_e, int) else None
        if layout is None:
            raise ConfigurationError(f"TaskFrame(n_e={self.n_e!r}): the end-effector "
                                     f"dimension must be one of {sorted(LAYOUTS)} (2 planar, "
                                     "3 spatial)")
        s = np.zeros(self.n_e)
        s[-1] = -1.0  # up: z points down
        s.setflags(write=False)
        put = object.__setattr__  # frozen: set the derived fields once
        put(self, "n_v", layout.n_v)
        put(self, "position", slice(0, self.n_e))
        put(self, "attitude", slice(self.n_e, layout.n_v))
        put(self, "s", s)
        put(self, "_s", tuple(float(v) for v in s))
        put(self, "tangent_axis", 0)
        put(self, "second_axis", 1)
        put(self, "normal_axis", self.n_e - 1)
        put(self, "searched_attitude", layout.pitch)
        put(self, "posture_steps", layout.posture_steps)
        put(self, "posture_joints", layout.posture_joints)

    @classmethod
    def of_system(cls, system: HCTSystem) -> TaskFrame:
        """The frame of a system: :data:`PLANAR` or :data:`SPATIAL` by its ``planar`` flag.

        Parameters
        ----------
        system : HCTSystem
            The system; its ``planar`` flag decides.
        """
        return PLANAR if system.planar else SPATIAL

    @property
    def planar(self) -> bool:
        """True for the planar frame (n_e = 2)."""
        return self.n_e == 2

    @property
    def pose(self) -> slice:
        """Vehicle pose (position then attitude) in ``q``."""
        return slice(0, self.n_v)

    @property
    def joints(self) -> slice:
        """Joint angles in ``q`` [rad]."""
        return slice(self.n_v, None)

    @property
    def n_pose(self) -> int:
        """Number of pose coordinates (3 planar, 6 spatial)."""
        return self.n_v

    def along_s(self, wrench: np.ndarray) -> float:
        """Component of a world force (n_e,) along ``s`` [N].

        Parameters
        ----------
        wrench : np.ndarray
            World force, its first n_e entries read [N].
        """
        s = self._s
        v = wrench[0] * s[0]
        for i in range(1, len(s)):
            v = v + wrench[i] * s[i]
        return float(v)

    def force_vector(self, force: float, out: np.ndarray | None = None) -> np.ndarray:
        """World force (n_e,) of magnitude ``force`` [N] along ``s``.

        Parameters
        ----------
        force : float
            Force along s [N].
        out : np.ndarray | None, optional
            Array (n_e,) to write into; None: a new one.
        """
        s = self._s
        if out is None:
            out = np.empty(len(s))
        for i in range(len(s)):
            out[i] = force * s[i]
        return out


#: The former name of :class:`TaskFrame` (``PlanarFrame()`` is the planar frame).
PlanarFrame = TaskFrame

#: The frame of every planar run (the default of :func:`hctctrl.sim.loop.build`).
PLANAR = TaskFrame(2)

#: The frame of every spatial run (:func:`hctctrl.sim.components.spatial_components`).
SPATIAL = TaskFrame(3)
