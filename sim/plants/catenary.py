"""Cables with weight: the elastic catenary between a winch and the vehicle.

The controller's model of a cable is a straight, weightless line (eq. 6: the
tension acts at the attachment B along B -> A). A real rope has weight, so it
sags and its direction at B is not the chord's. The plant's option
``SimConfig.cable_model = "catenary"`` replaces it, for planar systems, with
the elastic catenary (Irvine, *Cable Structures*, 1981, eqs. 2.24-2.25; the
suspended-line equations of FAST's and MoorPy's ``catenary``), no seabed
contact: along the unstretched arc ``p`` from B (``p = 0``) to the winch exit
A (``p = L``), with horizontal tension ``H`` (constant) and vertical tension
``V(p) = V_B + w p`` (positive upward),

    x(p) = H/w [asinh(V(p)/H) - asinh(V_B/H)] + H p / EA
    z(p) = 1/w [sqrt(H^2 + V(p)^2) - sqrt(H^2 + V_B^2)] + (V_B p + w p^2 / 2) / EA

(``x`` horizontal from B towards A, ``z`` up). The winch holds the tension at
its drum: the applied tension ``T`` of the actuator bank (what its load cell
reads) is ``T_A = sqrt(H^2 + V(L)^2)``; the paid-out length ``L`` is whatever
makes the catenary reach B with that tension. :func:`winch_catenary` solves
``x(L) = d``, ``z(L) = h``, ``T_A = T`` for ``(H, V_B, L)`` by Newton's method
with the analytic Jacobian, warm-started from the last tick. The force on the
vehicle at B is ``(H, V_B)``: ``T_B = sqrt(H^2 + V_B^2) < T``, tilted from the
chord.

The rope (:class:`Rope`): ``weight`` its submerged weight per metre and
``ea`` its axial stiffness. The default is a 6 mm steel wire rope: about
0.13 kg/m in air (6x19 strand, EN 12385-4 tables), steel 7850 kg/m^3 in
1024 kg/m^3 water: ``0.13 * 9.81 * (1 - 1024 / 7850) = 1.11 N/m``; EA the
winch's ``axial_stiffness`` (1.4e6 N by default, a 6 mm steel rope's). The
tension at A cannot be below the least over all rope lengths
(:func:`least_tension_catenary`: 26.7 N for the default rope over the
paper's 24.5 m x 9.5 m span): paying out more rope to hold less tension
only lets it fall. A command below it is modelled as the winch braked at
that rope length: the rope pulls with the least tension's catenary (the
load cell reads it) and the plant counts these evaluations
(:attr:`CatenaryCables.held_above`). The rope's drag in the current is not
modelled (0.25 m/s across a 6 mm rope is about 0.23 N/m with C_d = 1.2, a
fifth of its weight).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hctctrl.exceptions import ConfigurationError
from hctctrl.model.system import HCTSystem

#: ``SimConfig.cable_model`` choices: the controller's straight line, or the catenary.
CABLE_MODELS = ("straight", "catenary")


@dataclass(frozen=True)
class Rope:
    """The rope of every cable (module notes for the default).

    Parameters
    ----------
    weight : float
        Submerged weight per unstretched metre [N/m], >= 0.
    ea : float or None
        Axial stiffness [N], > 0; None: each cable's winch ``axial_stiffness``.
    """

    weight: float = 1.11
    ea: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.weight) and self.weight >= 0.0):
            raise ConfigurationError(f"Rope.weight = {self.weight!r} N/m: give a finite "
                                     "submerged weight per metre >= 0")
        if self.ea is not None and not (math.isfinite(self.ea) and self.ea > 0.0):
            raise ConfigurationError(f"Rope.ea = {self.ea!r} N: give a finite axial "
                                     "stiffness > 0, or None for the winch's")


@dataclass(frozen=True)
class CatenarySolution:
    """An elastic catenary from B (``p = 0``) to A (``p = length``), no seabed.

    Attributes
    ----------
    horizontal : float
        Horizontal tension H [N] (constant along the rope).
    vertical_b : float
        Vertical tension at B, V_B [N], positive upward: the rope pulls B up by it.
    length : float
        Unstretched length L [m].
    weight : float
        Submerged weight per unstretched metre w [N/m].
    ea : float
        Axial stiffness [N].
    """

    horizontal: float
    vertical_b: float
    length: float
    weight: float
    ea: float

    @property
    def vertical_a(self) -> float:
        """Vertical tension at A, ``V_B + w L`` [N]."""
        return self.vertical_b + self.weight * self.length

    @property
    def tension_a(self) -> float:
        """Tension at A [N]."""
        return math.hypot(self.horizontal, self.vertical_a)

    @property
    def tension_b(self) -> float:
        """Tension at B [N]."""
        return math.hypot(self.horizontal, self.vertical_b)

    def tension(self, p: np.ndarray) -> np.ndarray:
        """Tension at the unstretched arc positions ``p`` [m] (from B) [N].

        Parameters
        ----------
        p : np.ndarray
            Arc positions in ``[0, length]`` [m].
        """
        v = self.vertical_b + self.weight * np.asarray(p, dtype=float)
        return np.asarray(np.hypot(self.horizontal, v))

    def shape(self, p: np.ndarray) -> np.ndarray:
        """Points ``(x, z)`` (n, 2) [m] at arc positions ``p`` (module notes: x to A, z up).

        Parameters
        ----------
        p : np.ndarray
            Arc positions in ``[0, length]`` [m].
        """
        pp = np.asarray(p, dtype=float)
        h, vb, w, ea = self.horizontal, self.vertical_b, self.weight, self.ea
        v = vb + w * pp
        x = h / w * (np.arcsinh(v / h) - math.asinh(vb / h)) + h * pp / ea
        z = (np.hypot(h, v) - math.hypot(h, vb)) / w + (vb * pp + 0.5 * w * pp**2) / ea
        return np.stack([x, z], axis=-1)


def _ends(h: float, vb: float, length: float, w: float, ea: float
          ) -> tuple[float, float, float, list[list[float]]]:
    """``x(L)``, ``z(L)``, ``T_A`` and their Jacobian in ``(H, V_B, L)`` (module notes)."""
    va = vb + w * length
    ta, tb = math.hypot(h, va), math.hypot(h, vb)
    asa, asb = math.asinh(va / h), math.asinh(vb / h)
    x = h / w * (asa - asb) + h * length / ea
    z = (ta - tb) / w + (vb * length + 0.5 * w * length**2) / ea
    jac = [
        [(asa - asb) / w - (va / ta - vb / tb) / w + length / ea,
         h / w * (1.0 / ta - 1.0 / tb), h / ta + h / ea],
        [(h / ta - h / tb) / w, (va / ta - vb / tb) / w + length / ea, va / ta + va / ea],
        [h / ta, va / ta, w * va / ta],
    ]
    return x, z, ta, jac


def _taut_branch(jac: list[list[float]]) -> bool:
    """Whether paying out rope lowers the tension at A (the winch's branch, module notes).

    ``dT_A/dL`` with the ends held: ``J_TL - J_T,(H,V) J_xz,(H,V)^-1 J_xz,L`` from
    the Jacobian of :func:`_ends`; below zero on the taut branch, above on the
    hanging one (a second solution of the same tension with much more rope).
    """
    a, b, c, d = jac[0][0], jac[0][1], jac[1][0], jac[1][1]
    det = a * d - b * c
    # (dH, dV) that keep x and z fixed when L grows by 1
    dh = -(d * jac[0][2] - b * jac[1][2]) / det
    dv = -(a * jac[1][2] - c * jac[0][2]) / det
    return jac[2][0] * dh + jac[2][1] * dv + jac[2][2] < 0.0


def _solve3(a: list[list[float]], b: list[float]) -> list[float]:
    """``a^-1 b`` for a 3x3 system (Cramer's rule)."""
    def det(m: list[list[float]]) -> float:
        return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    d = det(a)
    out = []
    for k in range(3):
        m = [row[:] for row in a]
        for i in range(3):
            m[i][k] = b[i]
        out.append(det(m) / d)
    return out


def winch_catenary(span: float, height: float, tension: float, weight: float, ea: float,
                   guess: CatenarySolution | None = None, tol: float = 1e-12,
                   max_iter: int = 50) -> CatenarySolution:
    """The catenary from B to a winch ``span`` [m] across and ``height`` [m] up, its tension there.

    Solves ``x(L) = span``, ``z(L) = height``, ``T_A = tension`` for ``(H, V_B,
    L)`` (module notes), from ``guess`` or from the straight elastic line.

    Parameters
    ----------
    span : float
        Horizontal distance B -> A [m], > 0.
    height : float
        Height of A above B [m] (negative: A below B).
    tension : float
        Tension at A [N], > 0.
    weight : float
        Submerged weight per unstretched metre [N/m], > 0.
    ea : float
        Axial stiffness [N], > 0.
    guess : CatenarySolution, optional
        A nearby solution (the last tick's).
    tol : float, optional
        Residual tolerance, relative to the chord [m] and to the tension [N].
    max_iter : int, optional
        Newton iterations before giving up.

    Raises
    ------
    ConfigurationError
        When Newton's method does not converge (a tension too small for the
        rope to reach B, for instance).
    """
    chord = math.hypot(span, height)
    starts = [] if guess is None or guess.horizontal <= 0.0 or guess.length <= 0.0 else [
        [guess.horizontal, guess.vertical_b, guess.length]]
    length = chord / (1.0 + tension / ea)
    starts.append([tension * span / chord, tension * height / chord - weight * length, length])
    for u in starts:
        for _ in range(max_iter):
            x, z, ta, jac = _ends(u[0], u[1], u[2], weight, ea)
            r = [x - span, z - height, ta - tension]
            if (abs(r[0]) <= tol * chord and abs(r[1]) <= tol * chord
                    and abs(r[2]) <= tol * tension):
                if _taut_branch(jac):
                    return CatenarySolution(u[0], u[1], u[2], weight, ea)
                break  # the long, hanging branch: try the next start
            step = _solve3(jac, r)
            scale = 1.0
            while u[0] - scale * step[0] <= 0.0 or u[2] - scale * step[2] <= 0.0:
                scale *= 0.5  # keep H > 0 and L > 0
            u = [u[i] - scale * step[i] for i in range(3)]
    raise ConfigurationError(
        f"the catenary of span {span:g} m, height {height:g} m at {tension:g} N (rope "
        f"{weight:g} N/m, EA {ea:g} N) did not converge in {max_iter} iterations; a tension "
        "this small may not reach the vehicle: use cable_model='straight' or a lighter rope")


def span_catenary(span: float, height: float, length: float, weight: float, ea: float,
                  tol: float = 1e-12, max_iter: int = 100) -> CatenarySolution:
    """The catenary of a given unstretched ``length`` [m] between B and A (the reference form).

    Solves ``x(L) = span``, ``z(L) = height`` for ``(H, V_B)`` (Newton, from
    a shallow-sag guess): the problem MoorPy's ``catenary`` solves without a
    seabed, against which the tests check this module.

    Parameters
    ----------
    span : float
        Horizontal distance B -> A [m], > 0.
    height : float
        Height of A above B [m].
    length : float
        Unstretched length [m]; longer than the chord less the stretch.
    weight : float
        Submerged weight per unstretched metre [N/m], > 0.
    ea : float
        Axial stiffness [N], > 0.
    tol : float, optional
        Residual tolerance relative to the chord.
    max_iter : int, optional
        Newton iterations before giving up.

    Raises
    ------
    ConfigurationError
        When Newton's method does not converge.
    """
    chord = math.hypot(span, height)
    total = weight * length
    slack = max(length - chord, 1e-3 * chord)
    h = max(total * span / math.sqrt(24.0 * slack * chord) if slack > 0 else total, 1e-6)
    vb = h * height / span - 0.5 * total  # the chord's slope, half the weight below
    for _ in range(max_iter):
        x, z, _, jac = _ends(h, vb, length, weight, ea)
        r = [x - span, z - height]
        if abs(r[0]) <= tol * chord and abs(r[1]) <= tol * chord:
            return CatenarySolution(h, vb, length, weight, ea)
        a, b, c, d = jac[0][0], jac[0][1], jac[1][0], jac[1][1]
        det = a * d - b * c
        dh, dv = (d * r[0] - b * r[1]) / det, (a * r[1] - c * r[0]) / det
        scale = 1.0
        while h - scale * dh <= 0.0:
            scale *= 0.5
        h, vb = h - scale * dh, vb - scale * dv
    raise ConfigurationError(f"the catenary of span {span:g} m, height {height:g} m and "
                             f"length {length:g} m did not converge in {max_iter} iterations")


def least_tension_catenary(span: float, height: float, weight: float, ea: float,
                           rel_tol: float = 1e-9) -> CatenarySolution:
    """The catenary between B and A with the smallest tension at A over all rope lengths.

    Paying out rope first lowers the tension at A (less tension holds more
    sag), then raises it (the rope's own weight hangs from A): below this
    tension no length of rope reaches B in equilibrium. Golden-section search
    on the unstretched length (the tension at A is unimodal in it).

    Parameters
    ----------
    span : float
        Horizontal distance B -> A [m], > 0.
    height : float
        Height of A above B [m].
    weight : float
        Submerged weight per unstretched metre [N/m], > 0.
    ea : float
        Axial stiffness [N], > 0.
    rel_tol : float, optional
        Tolerance on the length, relative to the chord.
    """
    chord = math.hypot(span, height)
    lo, hi = chord * (1.0 + 1e-6), chord * 4.0
    g = 0.5 * (math.sqrt(5.0) - 1.0)

    def top(length: float) -> float:
        return span_catenary(span, height, length, weight, ea).tension_a

    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa, fb = top(a), top(b)
    while hi - lo > rel_tol * chord:
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = top(a)
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = top(b)
    return span_catenary(span, height, 0.5 * (lo + hi), weight, ea)


class CatenaryCables:
    """The plant's catenary cables: their force at B, as J_a^T columns (planar systems).

    Parameters
    ----------
    system : HCTSystem
        The plant's (true) system, planar, with cables.
    rope : Rope
        The rope of every cable.
    """

    def __init__(self, system: HCTSystem, rope: Rope) -> None:
        if not system.planar:
            raise ConfigurationError("cable_model = 'catenary' is implemented for planar "
                                     "systems; use cable_model='straight' for a spatial one")
        self.system, self.rope = system, rope
        cables = system.description.cables
        self.columns = np.arange(system.n_a)[system.cables]
        self.anchors = [np.array(c.anchor, dtype=float) for c in cables]
        self.attach = [np.array(c.attachment, dtype=float) for c in cables]
        self.ea = [float(rope.ea if rope.ea is not None else c.winch.axial_stiffness)
                   for c in cables]
        self.last: list[CatenarySolution | None] = [None] * len(cables)
        #: the last force on the vehicle at B of each cable, world (x, z) [N]
        self.force_b = np.zeros((len(cables), 2))
        #: per cable, the evaluations whose tension was below the least that reaches B
        self.held_above = [0] * len(cables)

    def force_at_b(self, j: int, q: np.ndarray, tension: float) -> np.ndarray:
        """The rope's force on the vehicle at B [N], world ``(x, z)`` (z down), for tension ``T``.

        Parameters
        ----------
        j : int
            Cable index.
        q : np.ndarray
            Configuration (n_q,) [m, rad].
        tension : float
            Tension at the winch [N]; 0 or less: no force.
        """
        b = self._point_b(j, q)
        a = self.anchors[j]
        if tension <= 0.0:
            return np.zeros(2)
        chord = a - b
        span, height = abs(chord[0]), -chord[1]  # z down: A above B when chord[1] < 0
        w = self.rope.weight
        if w == 0.0 or span < 1e-9 * max(1.0, abs(height)):
            return tension * chord / math.hypot(*chord)  # weightless or vertical: straight
        try:
            sol = winch_catenary(span, height, tension, w, self.ea[j], self.last[j])
        except ConfigurationError:
            least = least_tension_catenary(span, height, w, self.ea[j])
            if tension > least.tension_a * (1.0 + 1e-6):
                sol = winch_catenary(span, height, tension, w, self.ea[j])  # cold start
            else:  # no length reaches B at this tension: the winch is braked (module notes)
                self.held_above[j] += 1
                self.last[j] = None  # not a start for the taut branch
                return np.array([math.copysign(least.horizontal, chord[0]),
                                 -least.vertical_b])
        self.last[j] = sol
        return np.array([math.copysign(sol.horizontal, chord[0]), -sol.vertical_b])

    def _point_b(self, j: int, q: np.ndarray) -> np.ndarray:
        c, s = math.cos(q[2]), math.sin(q[2])
        r = self.attach[j]
        return np.array([q[0] + c * r[0] + s * r[1], q[1] - s * r[0] + c * r[1]])

    def patch(self, q: np.ndarray, applied: np.ndarray, jat: np.ndarray) -> None:
        """Overwrite the cable columns of J_a^T in ``jat`` with the catenary's, per unit tension.

        Column ``= G(q)^T F_B / T`` with ``G = d p_B / d q`` (the vehicle's
        point B: ``[I, dR/dtheta r_B, 0]``), so that ``jat @ applied`` is the
        generalized force of the ropes' true pull; a cable at zero tension
        keeps its straight column (times 0).

        Parameters
        ----------
        q : np.ndarray
            Configuration (n_q,) [m, rad].
        applied : np.ndarray
            Applied actuator forces (n_a,), cables at the winch [N].
        jat : np.ndarray
            J_a^T (n_q, n_a), filled for ``q``; its cable columns are rewritten.
        """
        c, s = math.cos(q[2]), math.sin(q[2])
        for j, col in enumerate(self.columns):
            tension = float(applied[col])
            force = self.force_at_b(j, q, tension)
            self.force_b[j] = force
            if tension <= 0.0:
                continue
            r = self.attach[j]
            dpx, dpz = -s * r[0] + c * r[1], -c * r[0] - s * r[1]  # d p_B / d theta
            jat[:, col] = 0.0
            jat[0, col] = force[0] / tension
            jat[1, col] = force[1] / tension
            jat[2, col] = (dpx * force[0] + dpz * force[1]) / tension
