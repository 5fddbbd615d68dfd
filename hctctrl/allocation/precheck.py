"""The F_q pre-check (eq. 16): a cheap, exact-in-its-verdict test before the QP.

How F_q is kept current
-----------------------
F_q is computed by hyperplane shifting at a *reference* matrix ``J_ref``. At a
new ``J = J_a^T(q)`` the true set is ``Z(J) = {J f : f in box}``; for any
``f`` in the box ``|J f - J_ref f| <= delta`` with

    delta = sum_j ||J_j - J_ref,j||_1 b_j,   b_j = max(|lower_j|, |upper_j|)

(column by column, so the strong but slowly turning cables do not inflate
the thrusters' share; the 1-norm bounds the 2-norm and is cheap: one
compiled loop, :func:`hctctrl.allocation._compiled.hausdorff_bound`),
so the Hausdorff distance between ``Z(J)`` and ``Z(J_ref)`` is at most delta.
With unit facet normals the slack ``d - C f_q`` is a distance, hence:

* ``min slack >= delta``: a ball of radius delta around f_q is inside the old
  set, so f_q is in the new one: **inside** (certainly feasible);
* ``max violation > delta``: f_q is farther than delta from the old set, so it
  is outside the new one: **outside** (certainly infeasible);
* otherwise **band**: the QP decides.

The verdicts are therefore never wrong, whatever the age of F_q. F_q is
recomputed only when it matters: when a request falls in the band while
delta exceeds ``refresh_tol`` (default 5 % of the thinnest half-width of F_q
at the last refresh). Requests deep inside (the common case) or far outside
are decided by the old F_q however old it is, so a refresh (one hyperplane
shifting, the tick's most expensive step) happens only near the boundary of F_q as the
configuration drifts. The violated facets reported for an "outside" request
are those of F_q at its last refresh.
If F_q is flat (a fault left too few actuators), or too large to build (the
size guard of :func:`~hctctrl.capability.hyperplane_shifting.shifting_size`
refuses it at once beyond :data:`MAX_COMBINATIONS`, a budget for a check that
runs in a control loop), the check is ``off`` and :attr:`FqPrecheck.off_reason`
says why.

The verdicts are :class:`PrecheckVerdict` members. The allocator's compiled
front computes ``delta`` and the slacks itself from the arrays this object
publishes (:attr:`FqPrecheck.j_ref`, ``bmax``, ``normals``, ``offsets``,
``slack``; rebound whenever :attr:`FqPrecheck.version` changes) and hands them
to :meth:`FqPrecheck.classify`.
"""

from __future__ import annotations

from enum import Enum

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.capability.hyperplane_shifting import zonotope_hrep
from hctctrl.exceptions import CapabilityError, CapabilityTooLarge

#: Largest hyperplane-shifting job (``ShiftingSize.combinations``) the pre-check builds.
#: Beyond it the check is off and the QP decides every request (the dual Newton
#: backend with a certificate: KKT for a solved request, Farkas for an infeasible one).
#: 20,000 combinations: a refresh of a few hundredths of a second and at most 40,000
#: facets (a per-tick test of about 0.1 ms); the paper system needs 15, the spatial
#: example 252, spatial_example with 27 extra thrusters (40 actuators) 435,897.
MAX_COMBINATIONS = 20_000

#: Shared read-only "no facet violated" answers.
EMPTY_I = np.zeros(0, dtype=np.intp)
EMPTY_F = np.zeros(0)
EMPTY_I.setflags(write=False)
EMPTY_F.setflags(write=False)


class PrecheckVerdict(str, Enum):
    """The pre-check's verdict on a request (compares equal to its string value)."""

    #: Certainly feasible: the QP will reproduce f_q.
    INSIDE = "inside"
    #: Certainly infeasible: the exact QP is skipped.
    OUTSIDE = "outside"
    #: Undecided: the QP decides.
    BAND = "band"
    #: Not run (disabled, F_q flat, or too large to build).
    OFF = "off"
    #: Not needed: the compiled tick's exact QP came first and its optimum is
    #: KKT-certified, so the request is feasible (the pre-check runs only on
    #: the requests the tick cannot certify).
    CERTIFIED = "certified"

    def __str__(self) -> str:
        return self.value


class FqPrecheck:
    """Keeps an H-representation of F_q and classifies requests against it.

    Parameters
    ----------
    lower, upper : numpy.ndarray
        Actuator bounds (n_a,).
    refresh_tol : float, optional
        Hausdorff bound [N, N m] above which F_q is recomputed; default 5 % of
        the thinnest half-width of F_q.
    """

    def __init__(self, lower: FloatArray, upper: FloatArray, refresh_tol: float | None = None):
        from hctctrl.allocation import _compiled  # lazy: numba only once an allocator exists

        self._bound = _compiled.hausdorff_bound
        self._min_slack = _compiled.min_slack
        self.user_tol = refresh_tol
        #: Number of F_q recomputations so far (public: benchmarks and tests read it).
        self.refreshes = 0
        #: Incremented whenever the published arrays are replaced (refresh, new bounds).
        self.version = 0
        self.set_bounds(lower, upper)

    def set_bounds(self, lower: FloatArray, upper: FloatArray) -> None:
        """New bounds (e.g. a fault): forget the current F_q.

        Parameters
        ----------
        lower : FloatArray
            New lower actuator bounds (n_a,) [N, N m].
        upper : FloatArray
            New upper actuator bounds (n_a,) [N, N m].
        """
        self.lower = np.array(lower, dtype=float)
        self.upper = np.array(upper, dtype=float)
        self.bmax = np.maximum(np.abs(self.lower), np.abs(self.upper))
        self.j_ref: FloatArray | None = None
        self.normals = np.zeros((0, 0))
        self.offsets = np.zeros(0)
        #: ``d - C f_q`` of the last classified request (a buffer, overwritten).
        self.slack = np.zeros(0)
        self.flat = False
        #: Why the check is off ("" while it runs): F_q flat, or too large to build.
        self.off_reason = ""
        self.refresh_tol = 0.0
        #: Bound on the Hausdorff distance between F_q at J_ref and at the last J [N, N m].
        self.delta = 0.0
        self.version += 1

    def refresh(self, j: FloatArray) -> None:
        """Recompute F_q at ``j`` by hyperplane shifting.

        Parameters
        ----------
        j : FloatArray
            Actuation matrix J_a^T at the current configuration (n_q, n_a).
        """
        self.refreshes += 1
        self.version += 1
        self.j_ref = j.copy()
        self.delta = 0.0
        try:
            poly = zonotope_hrep(j, self.lower, self.upper, max_combinations=MAX_COMBINATIONS)
        except CapabilityTooLarge as exc:  # refused before any work (the size guard)
            self.flat = True
            self.off_reason = f"F_q too large to build ({exc})"
            return
        except CapabilityError:
            self.flat = True
            self.off_reason = "F_q is flat (too few independent actuators)"
            return
        self.flat = False
        self.off_reason = ""
        self.normals = np.ascontiguousarray(poly.normals, dtype=float)
        self.offsets = np.ascontiguousarray(poly.offsets, dtype=float)
        self.slack = np.empty(self.offsets.shape[0])
        half = self.normals.shape[0] // 2  # rows are [e; -e]
        width = 0.5 * (self.offsets[:half] + self.offsets[half:])
        auto = 0.05 * float(np.min(width)) if half else 0.0
        self.refresh_tol = auto if self.user_tol is None else float(self.user_tol)

    @property
    def ready(self) -> bool:
        """F_q is known and full-dimensional: :meth:`classify` may be called directly."""
        return self.j_ref is not None and not self.flat

    def check(self, j: FloatArray, f_q: FloatArray
              ) -> tuple[PrecheckVerdict, np.ndarray, FloatArray]:
        """Classify ``f_q`` at ``J = j``: ``(verdict, violated facets, violations)``.

        Parameters
        ----------
        j : FloatArray
            Actuation matrix J_a^T at the current configuration (n_q, n_a).
        f_q : FloatArray
            Desired generalized force (n_q,) [N, N m].
        """
        if self.j_ref is None:
            self.refresh(j)
            delta = 0.0
        else:
            delta = self._bound(j, self.j_ref, self.bmax)
        if self.flat:
            return PrecheckVerdict.OFF, EMPTY_I, EMPTY_F
        low = self._min_slack(self.normals, self.offsets, f_q, self.slack)
        return self.classify(j, f_q, delta, low)

    def classify(self, j: FloatArray, f_q: FloatArray, delta: float, low: float
                 ) -> tuple[PrecheckVerdict, np.ndarray, FloatArray]:
        """The verdict once :attr:`slack` holds ``d - C f_q``; ``low`` its minimum, ``delta`` at j.

        The allocator's compiled front computes ``delta`` and the slacks from
        the published arrays; :meth:`check` does it otherwise.

        Parameters
        ----------
        j : FloatArray
            Actuation matrix J_a^T at the current configuration (n_q, n_a).
        f_q : FloatArray
            Desired generalized force (n_q,) [N, N m].
        delta : float
            Drift bound of the stored F_q at j (Hausdorff distance) [N, N m].
        low : float
            Minimum slack of the request in the stored F_q [N, N m].
        """
        self.delta = delta
        if low >= delta:  # conclusive however old F_q is: no refresh needed
            return PrecheckVerdict.INSIDE, EMPTY_I, EMPTY_F
        if -low <= delta and delta > self.refresh_tol:
            self.refresh(j)  # in the band with a stale F_q: make it exact, then decide
            if self.flat:
                return PrecheckVerdict.OFF, EMPTY_I, EMPTY_F
            low = self._min_slack(self.normals, self.offsets, f_q, self.slack)
            if low >= 0.0:
                return PrecheckVerdict.INSIDE, EMPTY_I, EMPTY_F
        slack = self.slack
        bad = np.nonzero(slack < 0.0)[0]
        verdict = PrecheckVerdict.OUTSIDE if -low > self.delta else PrecheckVerdict.BAND
        return verdict, bad, -slack[bad]

    def largest_scale(self, f_q: FloatArray) -> float:
        """Largest lambda in [0, 1] with lambda f_q in the *current* F_q (exact: refreshed).

        Parameters
        ----------
        f_q : FloatArray
            Desired generalized force (n_q,) [N, N m].
        """
        if self.flat or self.normals.shape[0] == 0:
            return float("nan")
        if np.min(self.offsets) < 0.0:  # the origin is outside F_q: no such lambda
            return float("nan")
        cs = self.normals @ f_q
        pos = cs > 0.0
        if not np.any(pos):
            return 1.0
        return float(min(1.0, np.min(self.offsets[pos] / cs[pos])))
