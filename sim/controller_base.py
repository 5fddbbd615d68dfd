"""The controller seam: what the loop asks of a controller, the built-in one or a user's.

Each tick (:meth:`hctctrl.sim.loop.Loop.run`) the loop hands the controller the
filter's estimate and the task reference, allocates the generalized force it
returns with the run's allocator, then shows it the allocator's answer::

    f_q = controller.step(q, qd, force, ref, dt, disturbance)   # desired f_q (n_q,)
    allocation = allocator.allocate(q, f_q)
    controller.observe(allocation)                             # saturation, anti-windup
    estimator.predict(controller.last_acc)                     # next tick

A controller is anything with these members (:class:`Controller`, a
structural protocol: no base class needed). :class:`ControllerBase` does the
loop's side for a controller that only computes f_q (its :meth:`~ControllerBase.law`). The built-in
:class:`hctctrl.sim.controller.MotionForceController` also implements
:class:`ReplanningController`, the set-point and posture interface through
which the posture re-planner and the fault hook re-plan a run; a controller
without it runs with neither (the allocator is still told of faults).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from hctctrl.allocation import AllocationResult
from hctctrl.model.system import HCTSystem
from hctctrl.sim.frames import TaskFrame

if TYPE_CHECKING:
    from hctctrl.allocation.baselines import AnyAllocator
    from hctctrl.sim.config import SimConfig


@runtime_checkable
class Controller(Protocol):
    """What the loop reads and calls on a controller every tick.

    Attributes
    ----------
    last_acc : numpy.ndarray
        (n_q,) The generalized acceleration [m/s^2, rad/s^2] the controller
        expects from its last command; the filter's predict step uses it.
    refreshed : bool
        Whether the last :meth:`step` refreshed :attr:`contact_gain`; the loop
        then hands it to a filter with a disturbance state.
    contact_gain : numpy.ndarray
        (n_q,) Acceleration per newton of contact force along the task's force
        direction [1/kg, rad/(N s^2)], for the filter's process model.
    """

    last_acc: np.ndarray
    refreshed: bool
    contact_gain: np.ndarray

    def step(self, q: np.ndarray, qd: np.ndarray, force: float, ref: np.ndarray, dt: float,
             disturbance: np.ndarray | None) -> np.ndarray:
        """The desired generalized force for this tick.

        Parameters
        ----------
        q, qd : numpy.ndarray
            (n_q,) Estimated configuration [m, rad] and its rate [m/s, rad/s].
        force : float
            Estimated contact force along the task's force direction [N].
        ref : numpy.ndarray
            (3, n_e) Task reference: position [m], velocity [m/s], acceleration
            [m/s^2] of the end effector in the task frame.
        dt : float
            Control period [s].
        disturbance : numpy.ndarray or None
            (n_q,) The filter's lumped disturbance acceleration estimate, when
            the filter has one.

        Returns
        -------
        numpy.ndarray
            (n_q,) The desired generalized force f_q [N, N m], allocated by the loop.
        """
        ...

    def observe(self, allocation: AllocationResult) -> None:
        """The allocator's answer to this tick's f_q (achieved f_q, status, feasibility).

        Parameters
        ----------
        allocation : AllocationResult
            What the allocator made of the f_q :meth:`step` returned.
        """
        ...


@runtime_checkable
class ReplanningController(Controller, Protocol):
    """A controller whose force set-point and null-space posture the loop may re-plan.

    Attributes
    ----------
    force : float
        The task force set-point along the force direction [N].
    posture : numpy.ndarray
        (n_q,) The null-space posture target [m, rad].
    mm : numpy.ndarray
        (n_q, n_q) The mass matrix of the last model refresh [kg, kg m^2].
    """

    force: float
    posture: np.ndarray
    mm: np.ndarray

    @property
    def posture_goal(self) -> np.ndarray:
        """Where the posture target is going [m, rad]."""
        ...

    def set_force(self, force: float) -> None:
        """A new force set-point [N].

        Parameters
        ----------
        force : float
            The set-point along the force direction [N].
        """
        ...

    def set_posture(self, target: np.ndarray) -> bool:
        """Hold the posture target at ``target`` [m, rad]; whether a move was cancelled.

        Parameters
        ----------
        target : numpy.ndarray
            (n_q,) The new posture target [m, rad].
        """
        ...

    def move_posture(self, goal: np.ndarray, duration: float, dt: float = 1e-3) -> None:
        """Move the posture target to ``goal`` [m, rad] over ``duration`` [s].

        Parameters
        ----------
        goal : numpy.ndarray
            (n_q,) Where the posture target ends [m, rad].
        duration : float
            Length of the move [s].
        dt : float
            Control period [s].
        """
        ...


class ControllerBase:
    """The loop's side of a controller that only computes f_q: subclass it and write :meth:`law`.

    :meth:`step` keeps the estimate and calls :meth:`law`; :meth:`observe`
    keeps the allocation and hands the filter the acceleration the *achieved*
    f_q gives through the model, eq. (2) solved for qdd::

        last_acc = M(q)^-1 (f_q,achieved - h(q, qd) - J_e(q)^T f_e),

    with ``f_e`` the estimated contact force along the frame's force direction
    (a filter told zero would lag a controller that accelerates).
    ``contact_gain`` is refreshed with ``-M^-1 J_e^T s`` at the same time.

    Parameters
    ----------
    system : HCTSystem
        The controller's (nominal) model.
    frame : TaskFrame
        The task frame (its force direction ``s`` and :meth:`force_vector`).
    """

    def __init__(self, system: HCTSystem, frame: TaskFrame) -> None:
        n = system.n_q
        self.system, self.frame = system, frame
        self.last_acc = np.zeros(n)
        self.refreshed = False
        self.contact_gain = np.zeros(n)
        self.allocation: AllocationResult | None = None
        self._q, self._qd, self._force = np.zeros(n), np.zeros(n), 0.0

    def law(self, q: np.ndarray, qd: np.ndarray, force: float, ref: np.ndarray, dt: float,
            disturbance: np.ndarray | None) -> np.ndarray:
        """The control law: the desired f_q [N, N m]; the arguments as :meth:`Controller.step`.

        Parameters
        ----------
        q, qd : numpy.ndarray
            (n_q,) Estimated configuration [m, rad] and its rate [m/s, rad/s].
        force : float
            Estimated contact force along the task's force direction [N].
        ref : numpy.ndarray
            (3, n_e) Task reference (position [m], velocity [m/s], acceleration [m/s^2]).
        dt : float
            Control period [s].
        disturbance : numpy.ndarray or None
            (n_q,) The filter's disturbance acceleration estimate, if any.
        """
        raise NotImplementedError(f"{type(self).__name__}.law: write the control law here")

    def step(self, q: np.ndarray, qd: np.ndarray, force: float, ref: np.ndarray, dt: float,
             disturbance: np.ndarray | None) -> np.ndarray:
        """Keep the estimate, return :meth:`law`'s f_q (see :meth:`Controller.step`).

        Parameters
        ----------
        q, qd : numpy.ndarray
            (n_q,) Estimated configuration [m, rad] and its rate [m/s, rad/s].
        force : float
            Estimated contact force along the task's force direction [N].
        ref : numpy.ndarray
            (3, n_e) Task reference (position [m], velocity [m/s], acceleration [m/s^2]).
        dt : float
            Control period [s].
        disturbance : numpy.ndarray or None
            (n_q,) The filter's disturbance acceleration estimate, if any.
        """
        self._q[:], self._qd[:], self._force = q, qd, float(force)
        return self.law(q, qd, force, ref, dt, disturbance)

    def observe(self, allocation: AllocationResult) -> None:
        """Keep the allocation; the model's acceleration for its achieved f_q to the filter.

        Parameters
        ----------
        allocation : AllocationResult
            What the allocator made of the last f_q.
        """
        self.allocation = allocation
        sys_, q = self.system, self._q
        mm = sys_.mass_matrix(q)
        j_t = sys_.end_effector_jacobian(q).T
        rhs = (allocation.achieved - sys_.bias(q, self._qd)
               - j_t @ self.frame.force_vector(self._force))
        self.last_acc = np.linalg.solve(mm, rhs)
        self.contact_gain = -np.linalg.solve(mm, j_t @ np.asarray(self.frame.s, dtype=float))
        self.refreshed = True


#: ``factory(system, config, allocator, q0, force, frame) -> Controller``: the controller of
#: a run, built by :func:`hctctrl.sim.loop.build` at the chosen posture ``q0`` [m, rad] with
#: the task force ``force`` [N] (:attr:`hctctrl.sim.loop.Components.controller`).
ControllerFactory = Callable[[HCTSystem, "SimConfig", "AnyAllocator", np.ndarray, float,
                              TaskFrame], Controller]
