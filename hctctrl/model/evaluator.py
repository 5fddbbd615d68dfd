"""The fast dynamics evaluator for simulators and controllers, any chain type (n_e = 2 or 3)."""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.exceptions import ModelError

_NOT_SPD = ("the mass matrix is not positive definite at this state; "
            "check the body masses and added masses of the description")


class ChainDynamics(Protocol):
    """What :class:`TermsEvaluator` reads of a dynamics model: the dimension is data.

    :class:`~hctctrl.model.dynamics.Dynamics` answers it for either chain
    type (``n_e = 2`` planar, 3 spatial). A new chain type brings its
    primitives to :mod:`hctctrl.model.dynamics`, its record type
    (:mod:`hctctrl.model._compiled_records`) and one specialisation of the
    kernels' terms function (:mod:`hctctrl.model._compiled_dynamics`); the
    evaluator, the RK4 step and the forward solve stay as they are.
    """

    n_q: int
    n_e: int

    @property
    def chain_data(self) -> Any:
        """The chain's constants, a named tuple of arrays the kernels read."""


class TermsEvaluator:
    """Fast ``(M, n, x_e, J_e, Jdot_e qd)``, ``n = C qd + D + Q``, the RK4 step and ``qdd``.

    The same model as the system's dynamics (:class:`~hctctrl.model.dynamics.Dynamics`,
    planar or spatial), one compiled
    call per method on the chain's constants gathered once (``chain_data``, a
    named tuple, and ``record``, the same arrays as one numba struct: what the
    kernels are passed). The chain type is data: the kernels of
    :mod:`hctctrl.model._compiled_dynamics` are specialised on the record's
    type, the planar closed-form Lagrangian (about 3 us for the paper's
    system) or the spatial CRBA and Newton-Euler passes. ``n_e`` is 2 for a
    planar system (x, z), 3 for a spatial one. The kernels are compiled (or
    loaded from numba's cache) when the evaluator is built. No validation.

    Parameters
    ----------
    dyn : ChainDynamics
        The system's dynamics, planar or spatial (its ``chain_data``, ``n_q`` and ``n_e``).
    """

    def __init__(self, dyn: ChainDynamics) -> None:
        from hctctrl.model import _compiled_dynamics, _compiled_records  # lazy: numba

        data = dyn.chain_data
        # its own current: setting it leaves the system's model alone
        self.chain_data = data._replace(current=data.current.copy())
        self.record = _compiled_records.chain_record(self.chain_data)  # the kernels' argument
        self.nq: int = int(dyn.n_q)
        self.n_e: int = int(dyn.n_e)
        self._kernel = _compiled_dynamics.terms
        self._forward = _compiled_dynamics.forward
        self._rk4 = _compiled_dynamics.rk4_step
        self._rk4_from = _compiled_dynamics.rk4_step_from
        self._dummy_m = np.zeros((0, 0))
        self._dummy_v = np.zeros(0)
        # compile (or load from numba's cache) now, not in the caller's loop
        nq = self.nq
        zero = np.zeros(nq)
        terms = self.evaluate(zero, zero)
        self.end_effector(zero, zero)
        self._forward(terms[0], terms[1], np.zeros((nq, 1)), np.zeros(1), terms[3],
                      np.zeros(self.n_e), np.empty(nq))
        self._rk4(self.record, zero, zero, zero, 1e-3, np.empty(nq), np.empty(nq))
        self.rk4_step_from(zero, zero, zero, 1e-3, terms)

    @property
    def current(self) -> tuple[float, ...]:
        """Water current in the world frame, (x, z) or (x, y, z) [m/s] (settable: a varying one)."""
        return tuple(float(c) for c in self.chain_data.current)

    @current.setter
    def current(self, value: tuple[float, ...]) -> None:
        cur = self.chain_data.current
        for i in range(cur.shape[0]):
            cur[i] = float(value[i])

    def end_effector(self, q: FloatArray, qd: FloatArray):
        """``(x_e, J_e, Jdot_e qd)`` only (no validation).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        n_e = self.n_e
        x_e, j_e, jd = np.empty(n_e), np.empty((n_e, self.nq)), np.empty(n_e)
        self._kernel(self.record, q, qd, False, self._dummy_m, self._dummy_v, x_e, j_e, jd)
        return x_e, j_e, jd

    def evaluate(self, q: FloatArray, qd: FloatArray):
        """``(M, C qd + D + Q, x_e, J_e, Jdot_e qd)`` at ``(q, qd)`` (no validation; new arrays).

        Parameters
        ----------
        q : FloatArray
            Configuration (n_q,) [m, rad].
        qd : FloatArray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        nq, n_e = self.nq, self.n_e
        mm, nonlin = np.empty((nq, nq)), np.empty(nq)
        x_e, j_e, jd = np.empty(n_e), np.empty((n_e, nq)), np.empty(n_e)
        self._kernel(self.record, q, qd, True, mm, nonlin, x_e, j_e, jd)
        return mm, nonlin, x_e, j_e, jd

    def rk4_step(self, q: FloatArray, qd: FloatArray, tau: FloatArray,
                 dt: float) -> tuple[FloatArray, FloatArray]:
        """One RK4 step of eq. (2) in one compiled call; ``tau`` held over the step.

        Parameters
        ----------
        q, qd : numpy.ndarray
            State at the start of the step (n_q,).
        tau : numpy.ndarray
            Generalized input ``J_a^T f_a - J_e^T f_e`` (n_q,) [N, N m], a
            zero-order hold over the step like the actuator commands.
        dt : float
            Step [s].

        Returns
        -------
        tuple of numpy.ndarray
            ``(q, qd)`` at the end of the step (new arrays).
        """
        q_out, qd_out = np.empty(self.nq), np.empty(self.nq)
        if not self._rk4(self.record, q, qd, tau, dt, q_out, qd_out):
            raise ModelError(_NOT_SPD)
        return q_out, qd_out

    def rk4_step_from(self, q: FloatArray, qd: FloatArray, tau: FloatArray, dt: float,
                      terms: tuple) -> tuple[FloatArray, FloatArray]:
        """:meth:`rk4_step` reusing ``terms = evaluate(q, qd)`` for the first stage.

        The same numbers as :meth:`rk4_step` (the first stage evaluates
        exactly these terms), one model evaluation fewer: a simulator that
        evaluated the start state for the tip and the contact passes it on.

        Parameters
        ----------
        q, qd, tau, dt
            As :meth:`rk4_step`.
        terms : tuple
            :meth:`evaluate` at ``(q, qd)`` with the current of this step.
        """
        q_out, qd_out = np.empty(self.nq), np.empty(self.nq)
        if not self._rk4_from(self.record, q, qd, tau, dt, terms[0], terms[1], q_out,
                              qd_out):
            raise ModelError(_NOT_SPD)
        return q_out, qd_out

    def acceleration(self, terms: tuple, jat: FloatArray, f_a: FloatArray,
                     f_e: FloatArray) -> FloatArray:
        """``qdd`` from eq. (2) with the terms of :meth:`evaluate` (one compiled call).

        Parameters
        ----------
        terms : tuple
            ``evaluate(q, qd)`` at the same state.
        jat : numpy.ndarray
            J_a^T(q) (n_q, n_a).
        f_a : numpy.ndarray
            Applied actuator forces (n_a,) [N, N m].
        f_e : numpy.ndarray
            Force the end-effector applies to the environment (n_e,) [N].
        """
        mm, nonlin, _, j_e, _ = terms
        qdd = np.empty(self.nq)
        if not self._forward(mm, nonlin, jat, f_a, j_e, f_e, qdd):
            raise ModelError(_NOT_SPD)
        return qdd
