"""Compiled (numba) dynamics of eq. (2) for any chain: one terms entry point, one RK4, one solve.

``M qdd + C qd + D + Q = tau`` with ``tau = J_a^T f_a - J_e^T f_e``. The chain
type is data: a record of :mod:`hctctrl.model._compiled_records` (or the
chain's named tuple), and the generic functions below are specialised at
compile time on its numba type (``numba.extending.overload``):

* :func:`chain_terms` ``(M, C qd + D + Q, x_e, J_e, Jdot_e qd)``: the planar
  closed-form Lagrangian (:func:`hctctrl.model._compiled_planar.planar_terms`)
  or the spatial CRBA and Newton-Euler passes
  (:func:`hctctrl.model._compiled_rnea.spatial_terms`);
* :func:`chain_inertia_bias`: ``M`` and ``C qd + D + Q`` only, what an RK4
  stage needs;
* :func:`end_effector_dim`: ``n_e`` (2 or 3), a compile-time constant.

On them, written once: :func:`terms` (the evaluator's call),
:func:`rk4_step` and :func:`rk4_step_from` (the plant's integrator), and
:func:`forward` (``qdd`` from the actuator and contact forces).

Imported lazily, on the first call that needs it, so that ``import hctctrl``
does not import numba; each kernel is compiled once per chain type and cached
on disk. No validation: :class:`hctctrl.model.evaluator.TermsEvaluator`
builds the records and turns the False of a non-positive-definite M into an
error. numba's cache of these kernels does not notice edits to the chain
types' files they call (:mod:`hctctrl.model._compiled_planar`,
:mod:`hctctrl.model._compiled_rnea`); after changing those, delete the
``*.nbi``/``*.nbc`` files under ``hctctrl/model/__pycache__``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba.extending import overload

from hctctrl.model._compiled_planar import planar_terms
from hctctrl.model._compiled_records import chain_kind
from hctctrl.model._compiled_rnea import spatial_inertia_bias, spatial_terms


def chain_terms(chain, q, qd, full, mm, nonlin, x_e, j_e, jd_qd):  # pragma: no cover - stub
    """``M``, ``C qd + D + Q``, ``x_e``, ``J_e``, ``Jdot_e qd`` of ``chain``, in place.

    Compiled code only (specialised on the chain's type). ``full=False``: only
    the end-effector outputs (``mm``, ``nonlin`` untouched).
    """
    raise NotImplementedError("chain_terms runs inside compiled kernels only")


def chain_inertia_bias(chain, q, qd, mm, nonlin, x_e, j_e, jd_qd):  # pragma: no cover - stub
    """``M`` and ``C qd + D + Q`` of ``chain`` into ``mm``, ``nonlin``; the rest is scratch.

    Compiled code only. ``x_e, j_e, jd_qd`` (n_e,), (n_e, n_q), (n_e,) may be
    overwritten (the planar kernel computes the tip on the way).
    """
    raise NotImplementedError("chain_inertia_bias runs inside compiled kernels only")


def end_effector_dim(chain):  # pragma: no cover - stub
    """``n_e`` of the chain: 2 (planar) or 3 (spatial). Compiled code only."""
    raise NotImplementedError("end_effector_dim runs inside compiled kernels only")


@overload(chain_terms, jit_options={"nogil": True})
def _chain_terms(chain, q, qd, full, mm, nonlin, x_e, j_e, jd_qd):  # pragma: no cover
    kind = chain_kind(chain)
    if kind == "planar":
        def planar(chain, q, qd, full, mm, nonlin, x_e, j_e, jd_qd):
            planar_terms(chain, q, qd, full, mm, nonlin, x_e, j_e, jd_qd)
        return planar
    if kind == "spatial":
        def spatial(chain, q, qd, full, mm, nonlin, x_e, j_e, jd_qd):
            spatial_terms(chain, q, qd, full, mm, nonlin, x_e, j_e, jd_qd)
        return spatial
    return None


@overload(chain_inertia_bias, jit_options={"nogil": True})
def _chain_inertia_bias(chain, q, qd, mm, nonlin, x_e, j_e, jd_qd):  # pragma: no cover
    kind = chain_kind(chain)
    if kind == "planar":
        def planar(chain, q, qd, mm, nonlin, x_e, j_e, jd_qd):
            planar_terms(chain, q, qd, True, mm, nonlin, x_e, j_e, jd_qd)
        return planar
    if kind == "spatial":
        def spatial(chain, q, qd, mm, nonlin, x_e, j_e, jd_qd):
            spatial_inertia_bias(chain, q, qd, mm, nonlin)
        return spatial
    return None


@overload(end_effector_dim, jit_options={"nogil": True})
def _end_effector_dim(chain):  # pragma: no cover
    kind = chain_kind(chain)
    if kind is None:
        return None
    n_e = 2 if kind == "planar" else 3

    def dim(chain):
        return n_e
    return dim


@nb.njit(cache=True, nogil=True, error_model="numpy")
def terms(chain, q, qd, full, mm, nonlin, x_e, j_e, jd_qd):  # pragma: no cover - compiled
    """:func:`chain_terms` callable from Python: the evaluator's one kernel call.

    Parameters
    ----------
    chain : record or named tuple
        The chain's constants (:mod:`hctctrl.model._compiled_records`).
    q, qd : numpy.ndarray
        (n_q,) configuration and velocity.
    full : bool
        False: only the end-effector outputs (``mm``, ``nonlin`` untouched).
    mm, nonlin, x_e, j_e, jd_qd : numpy.ndarray
        Outputs (n_q, n_q), (n_q,), (n_e,), (n_e, n_q), (n_e,).
    """
    chain_terms(chain, q, qd, full, mm, nonlin, x_e, j_e, jd_qd)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def solve_spd(mm, rhs, out):  # pragma: no cover - compiled
    """``M out = rhs`` for a symmetric positive definite ``M`` (Cholesky in a scratch copy).

    Returns False if M is not positive definite (``out`` then undefined).
    """
    n = mm.shape[0]
    low = np.zeros((n, n))
    for j in range(n):
        d = mm[j, j]
        for k in range(j):
            d -= low[j, k] * low[j, k]
        if not d > 0.0:
            return False
        d = math.sqrt(d)
        low[j, j] = d
        for i in range(j + 1, n):
            v = mm[i, j]
            for k in range(j):
                v -= low[i, k] * low[j, k]
            low[i, j] = v / d
    for i in range(n):  # L y = rhs
        v = rhs[i]
        for k in range(i):
            v -= low[i, k] * out[k]
        out[i] = v / low[i, i]
    for i in range(n - 1, -1, -1):  # L^T out = y
        v = out[i]
        for k in range(i + 1, n):
            v -= low[k, i] * out[k]
        out[i] = v / low[i, i]
    return True


@nb.njit(cache=True, nogil=True, error_model="numpy")
def forward(mm, nonlin, jat, f_a, j_e, f_e, qdd):  # pragma: no cover - compiled
    """Eq. (2) solved for ``qdd``: ``M qdd = J_a^T f_a - (C qd + D + Q) - J_e^T f_e``, in place.

    ``M`` is symmetric positive definite: a Cholesky factorisation (in a
    scratch copy; ``mm`` is not modified). Any ``n_e`` (``j_e`` is (n_e, n_q)).
    Returns False if M is not positive definite (``qdd`` then undefined).
    """
    n = mm.shape[0]
    rhs = np.empty(n)
    for i in range(n):
        v = -nonlin[i]
        for e in range(j_e.shape[0]):
            v -= j_e[e, i] * f_e[e]
        for k in range(jat.shape[1]):
            v += jat[i, k] * f_a[k]
        rhs[i] = v
    return solve_spd(mm, rhs, qdd)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def acceleration_from_terms(mm, nonlin, tau, qdd):  # pragma: no cover - compiled
    """``qdd`` of ``M qdd = tau - (C qd + D + Q)``, in place; False if M is not SPD."""
    rhs = np.empty(tau.shape[0])
    for i in range(tau.shape[0]):
        rhs[i] = tau[i] - nonlin[i]
    return solve_spd(mm, rhs, qdd)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _stage(chain, q, qd, tau, mm, nonlin, x_e, j_e, jd, qdd):  # pragma: no cover - compiled
    """One RK4 stage: ``qdd`` at ``(q, qd)`` under ``tau``; False if M is not SPD."""
    chain_inertia_bias(chain, q, qd, mm, nonlin, x_e, j_e, jd)
    return acceleration_from_terms(mm, nonlin, tau, qdd)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def rk4_step(chain, q, qd, tau, dt, q_out, qd_out):  # pragma: no cover - compiled
    """One classical RK4 step of ``M qdd + C qd + D + Q = tau`` with ``tau`` held over the step.

    ``tau`` (n_q,) is the generalized input ``J_a^T f_a - J_e^T f_e`` [N, N m]
    at the start of the step (a zero-order hold, like the actuator forces).
    Any chain type. Returns False if M is not positive definite at a stage.
    """
    n, n_e = q.shape[0], end_effector_dim(chain)
    mm, nonlin = np.empty((n, n)), np.empty(n)
    x_e, j_e, jd = np.empty(n_e), np.empty((n_e, n)), np.empty(n_e)
    k1 = np.empty(n)
    if not _stage(chain, q, qd, tau, mm, nonlin, x_e, j_e, jd, k1):
        return False
    return _rk4_stages(chain, q, qd, tau, dt, k1, mm, nonlin, x_e, j_e, jd, q_out, qd_out)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def rk4_step_from(chain, q, qd, tau, dt, mm0, nonlin0, q_out,
                  qd_out):  # pragma: no cover - compiled
    """:func:`rk4_step` with the first stage's ``M`` and ``C qd + D + Q`` at ``(q, qd)`` given.

    The same numbers as :func:`rk4_step` when ``mm0, nonlin0`` are
    :func:`terms` at ``(q, qd)`` (a simulator has them already: the tip's
    state at the start of the step needs the same evaluation).
    """
    n, n_e = q.shape[0], end_effector_dim(chain)
    k1 = np.empty(n)
    if not acceleration_from_terms(mm0, nonlin0, tau, k1):
        return False
    mm, nonlin = np.empty((n, n)), np.empty(n)
    x_e, j_e, jd = np.empty(n_e), np.empty((n_e, n)), np.empty(n_e)
    return _rk4_stages(chain, q, qd, tau, dt, k1, mm, nonlin, x_e, j_e, jd, q_out, qd_out)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _rk4_stages(chain, q, qd, tau, dt, k1, mm, nonlin, x_e, j_e, jd, q_out,
                qd_out):  # pragma: no cover - compiled
    """Stages 2-4 of :func:`rk4_step` and the combination, from stage 1's acceleration ``k1``.

    ``mm, nonlin, x_e, j_e, jd`` are the stages' scratch.
    """
    n = q.shape[0]
    k2, k3, k4 = np.empty(n), np.empty(n), np.empty(n)
    qs, vs = np.empty(n), np.empty(n)
    v2, v3 = np.empty(n), np.empty(n)
    for i in range(n):
        qs[i] = q[i] + 0.5 * dt * qd[i]
        vs[i] = qd[i] + 0.5 * dt * k1[i]
        v2[i] = vs[i]
    if not _stage(chain, qs, vs, tau, mm, nonlin, x_e, j_e, jd, k2):
        return False
    for i in range(n):
        qs[i] = q[i] + 0.5 * dt * v2[i]
        vs[i] = qd[i] + 0.5 * dt * k2[i]
        v3[i] = vs[i]
    if not _stage(chain, qs, vs, tau, mm, nonlin, x_e, j_e, jd, k3):
        return False
    for i in range(n):
        qs[i] = q[i] + dt * v3[i]
        vs[i] = qd[i] + dt * k3[i]
    if not _stage(chain, qs, vs, tau, mm, nonlin, x_e, j_e, jd, k4):
        return False
    for i in range(n):
        q_out[i] = q[i] + dt / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + vs[i])
        qd_out[i] = qd[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return True
