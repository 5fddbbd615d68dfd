"""J_a^T(q), J_e(q) and the static bias h(q) for many configurations at once.

The inputs of the batched capability (:mod:`hctctrl.capability.batch`). For a
planar system one compiled loop calls the model's own kernels
(:func:`hctctrl.model._compiled.planar_fill` and
:func:`hctctrl.model._compiled_dynamics.terms`, the ones the
control loop uses) per configuration, about 5 us a point on the paper's
system instead of about 100 us through the validated methods. Spatial systems
go through :meth:`HCTSystem.actuation_matrix`, ``end_effector_jacobian`` and
``bias`` point by point (correct, slow).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hctctrl._validation import FloatArray
from hctctrl.exceptions import CapabilityError
from hctctrl.model.system import HCTSystem


@dataclass(frozen=True)
class BatchSetup:
    """The model matrices at ``k`` configurations.

    Attributes
    ----------
    jat : numpy.ndarray
        (k, n_q, n_a) J_a^T(q) [-, m].
    je : numpy.ndarray
        (k, n_e, n_q) J_e(q) [m/s per unit of qd].
    h : numpy.ndarray
        (k, n_q) static bias h(q, 0, 0) (eq. 10) [N, N m].
    """

    jat: FloatArray
    je: FloatArray
    h: FloatArray


def _planar_kernel() -> Any:
    """The compiled loop over configurations (:mod:`hctctrl.capability._setup_compiled`)."""
    from hctctrl.capability._setup_compiled import planar_batch

    return planar_batch


def batch_setup(system: HCTSystem, qs: ArrayLike) -> BatchSetup:
    """J_a^T, J_e and the static bias at every row of ``qs`` (k, n_q).

    Parameters
    ----------
    system : HCTSystem
    qs : array_like
        (k, n_q) configurations [m, rad]; k may be 0.

    Returns
    -------
    BatchSetup

    Raises
    ------
    CapabilityError
        When ``qs`` has the wrong shape or a non-finite entry, or a cable has
        zero length at one of the configurations.
    """
    q = np.ascontiguousarray(qs, dtype=float)
    if q.ndim != 2 or q.shape[1] != system.n_q:
        raise CapabilityError(
            f"configurations must have shape (k, n_q = {system.n_q}), got {q.shape}; "
            "stack one configuration per row"
        )
    bad = ~np.isfinite(q).all(axis=1)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise CapabilityError(f"configuration {i} = {q[i].tolist()} is not finite; "
                              "give finite coordinates [m, rad]")
    k, act = q.shape[0], system.actuation
    jat = np.empty((k, system.n_q, system.n_a))
    je = np.empty((k, system.n_e, system.n_q))
    h = np.empty((k, system.n_q))
    if k == 0:
        return BatchSetup(jat, je, h)
    if system.planar:
        act.fill_constant(jat[0])
        jat[1:] = jat[0]
        chain = system.dynamics_evaluator().record
        i, code = _planar_kernel()(chain, q, np.ascontiguousarray(act.thruster_wrench),
                                   np.ascontiguousarray(act.anchors),
                                   np.ascontiguousarray(act.attachments), jat, je, h)
        if i >= 0:
            what = "a vehicle pose that is not finite" if code == -2 else (
                f"cable {act.cable_names[code]!r} of zero length")
            raise CapabilityError(f"configuration {i} = {q[i].tolist()} gives {what}; "
                                  "move the vehicle away from the anchor")
        return BatchSetup(jat, je, h)
    for i in range(k):
        jat[i] = system.actuation_matrix(q[i])
        je[i] = system.end_effector_jacobian(q[i])
        h[i] = system.bias(q[i])
    return BatchSetup(jat, je, h)
