"""The supervisor's capability estimate: alpha_M at the estimated state, on the face F_q has.

The force the task can ask along ``s`` at the configuration ``q`` the filter
estimates, with the generalized force the controller must also supply there:
the static bias ``h(q)`` (gravity, buoyancy, the current's drag) minus the
feed-forward of the filter's lumped disturbance acceleration ``a_d``,
``h_d = h(q) - M(q) a_d``. The range ``[alpha_min, alpha_max]`` is the set of
``alpha`` with ``h_d + alpha J_e^T s`` in F_q for the actuators the allocator
still has (eq. 18 with that bias).

A degenerate F_q (a joint motor lost, a set of actuators whose generators span
fewer than n_q directions) has no interior and eq. (18) no answer; the
estimate then reads the *face* F_q lies in: the generators' span, an
orthonormal basis ``U`` of the columns of ``J_a^T (f_max - f_min)`` from
their singular value decomposition, and the ray range of ``U^T h_d + alpha
U^T J_e^T s`` in ``U^T F_q``. The part of the request outside the span cannot
be produced by any command (the allocator's least-squares mode gives it up by
its priorities); the estimate says how much of the task the rest can carry
(``on_face`` true, ``rank`` below n_q, ``basis`` U). The supervisor then
counts an allocation as infeasible only when it misses the request inside the
span (``|U^T (f_q - f_q,achieved)|``): outside it every request is missed, and
lowering the force does not change that.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hctctrl.capability.ray_batch import ray_range_batch
from hctctrl.model.system import HCTSystem

#: Singular values below this share of the largest count as no direction of F_q [-].
RANK_TOL = 1e-9


@dataclass(frozen=True)
class CapabilityEstimate:
    """alpha along s at the estimated state (module notes).

    Attributes
    ----------
    alpha_min, alpha_max : float
        The range of the force along s that fits [N]; nan when even the bias
        alone does not fit (no force holds the vehicle).
    rank : int
        Number of directions F_q spans (n_q unless degenerate).
    on_face : bool
        Whether F_q is degenerate and the estimate reads its face.
    basis : numpy.ndarray or None
        (n_q, rank) An orthonormal basis of the span of F_q when it is
        degenerate (None otherwise): a request's part outside it is given up
        by any allocation, whatever the set-point.
    """

    alpha_min: float
    alpha_max: float
    rank: int
    on_face: bool
    basis: np.ndarray | None = None


def estimate_capability(system: HCTSystem, q: np.ndarray, available: np.ndarray,
                        disturbance_force: np.ndarray | None, s: np.ndarray
                        ) -> CapabilityEstimate:
    """alpha_min and alpha_max along ``s`` at ``q`` with the disturbance fed forward.

    Parameters
    ----------
    system : HCTSystem
        The controller's (nominal) model.
    q : numpy.ndarray
        (n_q,) The estimated configuration [m, rad].
    available : numpy.ndarray
        (n_a,) The actuators the allocator has (booleans).
    disturbance_force : numpy.ndarray or None
        (n_q,) ``M a_d``, the generalized force of the estimated disturbance
        [N, N m] (None: no disturbance estimate).
    s : numpy.ndarray
        (n_e,) The unit task-force direction.

    Returns
    -------
    CapabilityEstimate
        The range, the rank of F_q and whether its face was used.
    """
    lo, hi = system.actuator_bounds()
    mask = np.asarray(available, dtype=bool)
    lo, hi = np.where(mask, lo, 0.0), np.where(mask, hi, 0.0)
    jat = system.actuation_matrix(q)
    h = system.bias(q)
    if disturbance_force is not None:
        h = h - disturbance_force
    v = system.end_effector_jacobian(q).T @ np.asarray(s, dtype=float)
    gens = jat * (hi - lo)
    u, sv, _ = np.linalg.svd(gens, full_matrices=False)
    rank = int(np.sum(sv > RANK_TOL * (sv[0] if sv.size and sv[0] > 0 else 1.0)))
    on_face = rank < system.n_q
    if on_face:
        if rank == 0:
            return CapabilityEstimate(math.nan, math.nan, 0, True, np.zeros((system.n_q, 0)))
        basis = u[:, :rank]  # an orthonormal basis of the span of F_q
        jat, h, v = basis.T @ jat, basis.T @ h, basis.T @ v
        amin, amax = ray_range_batch(jat[None], lo, hi, v[None], h[None])
        return CapabilityEstimate(float(amin[0]), float(amax[0]), rank, True, basis)
    amin, amax = ray_range_batch(jat[None], lo, hi, v[None], h[None])
    return CapabilityEstimate(float(amin[0]), float(amax[0]), rank, False)
