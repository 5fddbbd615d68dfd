"""Self-collision of an arm: links against the vehicle box and against each other.

Geometry: the vehicle is its box, ``length`` along its x axis and ``width``
along its z axis (spatial systems: ``width`` along both y and z, the box of
its default inertia), centred on the vehicle frame origin (the paper's arm
mount sits at ``x = length / 2``, the front face). Each link is a capsule:
its centre line, from its joint to its far end, thickened by its collision
radius (the description's ``[[arm.links]] radius``, default half its
``width``).

* **Link against vehicle**: links without a joint between them and the
  vehicle (a fixed mount such as the paper's Link 0) belong to the vehicle and
  are not checked. Every other link is checked as its capsule. The first
  link after the first joint turns about a joint on the vehicle's face (the
  paper's first joint sits on the front face): near that joint any
  thickness overlaps the box, so its first ``HOUSING_WIDTHS`` widths (two
  radii) of length are its joint housing, held off the hull by the mount,
  and not checked; the capsule of the rest is. With the joint on a face the
  link then clears the hull when it makes at least 30 degrees with the face
  (``sin 30 = r / 2r``); lying along the face its capsule is one radius in
  the hull (the paper's 0.15 m upper arm along the front face: -0.075 m).
  The **signed clearance** of a link is the signed distance from its
  checked centre line to the box (the smallest distance when apart, minus
  the depth of the deepest point when the line enters) minus its radius:
  negative when the link is in the hull (:func:`link_clearance`).
* **Link against link**: links that are not neighbours in the chain must keep
  their centre lines at least the sum of their radii apart. A pair whose
  links in between are shorter in total than that sum is never checked: it
  would touch in every configuration (a compact wrist: the joint housings,
  not modelled, keep such links apart), like the "always in collision" pairs
  that motion planners leave out.

The entry test of a segment into the box is exact (Liang-Barsky clipping) and
the segment distances are closed form (in the plane or in 3-D), not sampled.
The signed distance from a segment to the box is the minimum of a convex,
piecewise simple function of the segment parameter, found in closed form
among its breakpoints and its pieces' vertices
(:func:`segment_box_signed_distance`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hctctrl._validation import FloatArray
from hctctrl.model.description import Link
from hctctrl.model.rotations import rpy_matrix
from hctctrl.model.system import HCTSystem


@dataclass(frozen=True)
class CollisionReport:
    """Which parts of the system overlap at a configuration.

    Attributes
    ----------
    with_vehicle : tuple of str
        Names of the links that enter the vehicle box.
    between_links : tuple of (str, str)
        Pairs of non-neighbour links closer than the sum of their radii.
    clearance : float
        Smallest signed link-hull clearance [m] (:func:`link_clearance`):
        negative when a link is in the hull; ``inf`` without a checked link.
    """

    with_vehicle: tuple[str, ...]
    between_links: tuple[tuple[str, str], ...]
    clearance: float = float("inf")

    @property
    def free(self) -> bool:
        """True when nothing overlaps."""
        return not self.with_vehicle and not self.between_links


def segment_enters_box(p0: FloatArray, p1: FloatArray, half: FloatArray) -> bool:
    """Whether the segment ``p0 -> p1`` meets the open box ``|p_i| < half[i]`` (2-D or 3-D).

    Liang-Barsky clipping in the box frame, one slab per entry of ``half``.

    Parameters
    ----------
    p0 : FloatArray
        Start of the segment (dim,) [m], in the box frame.
    p1 : FloatArray
        End of the segment (dim,) [m], in the box frame.
    half : FloatArray
        Half-sizes of the box (dim,) [m].
    """
    t0, t1 = 0.0, 1.0
    d = p1 - p0
    for axis in range(len(half)):
        for sign in (-1.0, 1.0):
            # inside the slab: sign * p < half
            num = half[axis] - sign * p0[axis]
            den = sign * d[axis]
            if den == 0.0:
                if num <= 0.0:
                    return False
                continue
            t = num / den
            if den > 0.0:
                t1 = min(t1, t)
            else:
                t0 = max(t0, t)
            if t0 >= t1:
                return False
    return t1 - t0 > 1e-12


def segment_distance(a0: FloatArray, a1: FloatArray, b0: FloatArray, b1: FloatArray) -> float:
    """Distance between two segments ``a0 -> a1`` and ``b0 -> b1`` in 2-D or 3-D [m].

    The closest pair of points (Ericson, *Real-Time Collision Detection*,
    5.1.9): the unconstrained minimiser of ``|a(s) - b(t)|^2`` clamped to the
    unit square, one edge at a time; 0 when the segments cross.

    Parameters
    ----------
    a0 : FloatArray
        Start of the first segment (dim,) [m].
    a1 : FloatArray
        End of the first segment (dim,) [m].
    b0 : FloatArray
        Start of the second segment (dim,) [m].
    b1 : FloatArray
        End of the second segment (dim,) [m].
    """
    da, db, r = a1 - a0, b1 - b0, a0 - b0
    aa, ee, ff = float(da @ da), float(db @ db), float(db @ r)
    if aa == 0.0 and ee == 0.0:
        return float(np.linalg.norm(r))
    if aa == 0.0:
        s, t = 0.0, min(1.0, max(0.0, ff / ee))
    else:
        cc = float(da @ r)
        if ee == 0.0:
            s, t = min(1.0, max(0.0, -cc / aa)), 0.0
        else:
            bb = float(da @ db)
            den = aa * ee - bb * bb  # >= 0; 0 for parallel segments
            s = min(1.0, max(0.0, (bb * ff - cc * ee) / den)) if den > 1e-14 * aa * ee else 0.0
            t = (bb * s + ff) / ee
            if t < 0.0:
                t, s = 0.0, min(1.0, max(0.0, -cc / aa))
            elif t > 1.0:
                t, s = 1.0, min(1.0, max(0.0, (bb - cc) / aa))
    return float(np.linalg.norm(r + s * da - t * db))


#: A clearance above ``-CONTACT_TOL`` [m] is touching, not a collision (rounding).
CONTACT_TOL = 1e-9

#: Length of the first jointed link's housing, not checked against the hull, in link
#: widths (module notes).
HOUSING_WIDTHS = 1.0


@dataclass(frozen=True)
class LinkClearance:
    """Signed clearance of each checked link from the vehicle box at one configuration.

    Attributes
    ----------
    names : tuple of str
        The checked links (after the first joint), in chain order.
    values : numpy.ndarray
        Their signed clearances (n,) [m]: centre-line signed distance to the
        box minus the link's radius; negative inside the hull.
    radii : numpy.ndarray
        The radius each link was checked with (n,) [m] (:func:`collision_radius`).
    """

    names: tuple[str, ...]
    values: FloatArray
    radii: FloatArray

    @property
    def minimum(self) -> float:
        """The smallest clearance [m]; ``inf`` when no link is checked."""
        return float(np.min(self.values)) if len(self.values) else float("inf")

    @property
    def nearest(self) -> str:
        """Name of the link with the smallest clearance (``""`` when none is checked)."""
        return self.names[int(np.argmin(self.values))] if len(self.values) else ""


def collision_radius(link: Link) -> float:
    """A link's collision radius [m]: its ``radius``, or half its ``width`` without one.

    Parameters
    ----------
    link : Link
        The link.
    """
    return float(link.radius) if link.radius is not None else 0.5 * float(link.width)


def box_signed_distance(p: FloatArray, half: FloatArray) -> FloatArray:
    """Signed distance from points ``p`` (..., dim) to the box ``|p_i| <= half[i]`` [m].

    The distance to the box outside it, minus the distance to its boundary
    inside (Quilez's box distance): convex in ``p``.

    Parameters
    ----------
    p : FloatArray
        Points (..., dim) [m] in the box frame.
    half : FloatArray
        Half-sizes of the box (dim,) [m].
    """
    d = np.abs(np.asarray(p, dtype=float)) - np.asarray(half, dtype=float)
    outside = np.sqrt(np.sum(np.maximum(d, 0.0) ** 2, axis=-1))
    return np.asarray(outside + np.minimum(np.max(d, axis=-1), 0.0))


def _candidate_forms(dim: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Coefficients of the candidate parameters of :func:`segment_box_signed_distance`.

    Returns ``(sigma, pair_i, pair_j)``: ``sigma`` (3**dim - 1, dim) the sign
    patterns (-1, 0, 1) of the outside pieces; ``pair_i``, ``pair_j`` (m, dim)
    the signed unit rows of the pairs of faces ``s_i p_i - h_i = s_j p_j - h_j``.
    """
    grid = np.array(np.meshgrid(*[[-1.0, 0.0, 1.0]] * dim, indexing="ij")).reshape(dim, -1).T
    sigma = grid[np.any(grid != 0.0, axis=1)]
    rows_i, rows_j = [], []
    eye = np.eye(dim)
    for i in range(dim):
        for j in range(i + 1, dim):
            for si in (-1.0, 1.0):
                for sj in (-1.0, 1.0):
                    rows_i.append(si * eye[i])
                    rows_j.append(sj * eye[j])
    return sigma, np.array(rows_i).reshape(-1, dim), np.array(rows_j).reshape(-1, dim)


_FORMS = {dim: _candidate_forms(dim) for dim in (2, 3)}


def segment_box_signed_distance(p0: FloatArray, p1: FloatArray, half: FloatArray
                                ) -> FloatArray:
    """Smallest signed distance to a box along segments ``p0 -> p1`` (..., dim) [m].

    ``min_t box_signed_distance(p0 + t (p1 - p0))`` over ``t`` in ``[0, 1]``:
    the distance from the segment to the box when they are apart, minus the
    depth of its deepest point when it enters; any number of segments at once.

    The function of ``t`` is convex and piecewise simple: inside the box the
    largest of the linear ``s_i p_i(t) - h_i``, outside the root of a
    quadratic whose terms are the coordinates beyond the box. Its minimum is
    at an end, where a coordinate meets a face or zero, where two face
    distances are equal, or at the vertex of one outside piece's quadratic
    (one per sign pattern of the coordinates beyond the box): the function
    is evaluated at all these parameters (clipped to ``[0, 1]``), in closed
    form, not searched.

    Parameters
    ----------
    p0 : FloatArray
        Segment starts (..., dim) [m] in the box frame.
    p1 : FloatArray
        Segment ends (..., dim) [m] in the box frame.
    half : FloatArray
        Half-sizes of the box (dim,) [m].
    """
    a0 = np.asarray(p0, dtype=float)
    d = np.asarray(p1, dtype=float) - a0
    h = np.asarray(half, dtype=float)
    sigma, pair_i, pair_j = _FORMS[a0.shape[-1]]
    x0, dd = a0[..., None, :], d[..., None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        # a coordinate at a face or at zero: p_i(t) = sigma_i h_i
        t_face = (np.array([-1.0, 0.0, 1.0])[:, None] * h - x0) / dd
        # two face distances equal: s_i p_i - h_i = s_j p_j - h_j
        hi, hj = np.abs(pair_i) @ h, np.abs(pair_j) @ h
        t_pair = ((hi - hj) - x0 @ pair_i.T + x0 @ pair_j.T) / (dd @ pair_i.T - dd @ pair_j.T)
        # the vertex of the outside piece with the coordinates of |sigma| beyond s_i h_i
        on = np.abs(sigma)
        t_vert = (-np.sum((x0 - sigma * h) * dd * on, axis=-1)
                  / np.sum(dd * dd * on, axis=-1))
    ts = np.concatenate([t_face.reshape(*a0.shape[:-1], -1), t_pair[..., 0, :],
                         t_vert, np.zeros((*a0.shape[:-1], 1)),
                         np.ones((*a0.shape[:-1], 1))], axis=-1)
    ts = np.clip(np.nan_to_num(ts, nan=0.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
    pts = a0[..., None, :] + ts[..., None] * d[..., None, :]
    return np.asarray(np.min(box_signed_distance(pts, h), axis=-1))


def segment_box_signed_distance_one(p0: FloatArray, p1: FloatArray, half: FloatArray
                                    ) -> float:
    """:func:`segment_box_signed_distance` of one segment (dim,) [m], in plain floats.

    The same minimum, found interval by interval: the breakpoints where a
    coordinate crosses a face or zero cut ``[0, 1]`` into pieces on which
    the coordinates beyond the box and the deepest face are fixed; on each,
    the outside distance is the root of one quadratic (its vertex clipped
    into the piece) and the inside depth is linear, so each piece's minimum
    is at its ends, its vertex or where two face distances cross. For the
    control loop's per-tick check (tens of microseconds, no arrays).

    Parameters
    ----------
    p0 : FloatArray
        Segment start (dim,) [m] in the box frame.
    p1 : FloatArray
        Segment end (dim,) [m] in the box frame.
    half : FloatArray
        Half-sizes of the box (dim,) [m].
    """
    a = [float(v) for v in p0]
    d = [float(v) - x for v, x in zip(p1, a)]
    h = [float(v) for v in half]
    dim = len(a)

    def value(t: float) -> float:
        out2, inner = 0.0, -math.inf
        for i in range(dim):
            e = abs(a[i] + t * d[i]) - h[i]
            if e > 0.0:
                out2 += e * e
            inner = max(inner, e)
        return math.sqrt(out2) if out2 > 0.0 else min(inner, 0.0)

    cuts = [0.0, 1.0]
    for i in range(dim):
        if d[i] != 0.0:
            for level in (-h[i], 0.0, h[i]):
                t = (level - a[i]) / d[i]
                if 0.0 < t < 1.0:
                    cuts.append(t)
    cuts.sort()
    best = min(value(t) for t in cuts)
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        mid = 0.5 * (lo + hi)
        # outside piece: sum over beyond-coordinates of (s_i p_i - h_i)^2, its vertex
        num = den = 0.0
        for i in range(dim):
            x = a[i] + mid * d[i]
            if abs(x) > h[i]:
                sgn = 1.0 if x > 0.0 else -1.0
                num -= (a[i] - sgn * h[i]) * d[i]
                den += d[i] * d[i]
        if den > 0.0:
            best = min(best, value(min(max(num / den, lo), hi)))
            continue
        # inside piece: two face distances s_i p_i - h_i equal
        for i in range(dim):
            si = 1.0 if a[i] + mid * d[i] >= 0.0 else -1.0
            for j in range(i + 1, dim):
                sj = 1.0 if a[j] + mid * d[j] >= 0.0 else -1.0
                slope = si * d[i] - sj * d[j]
                if slope != 0.0:
                    t = ((h[i] - h[j]) - si * a[i] + sj * a[j]) / slope
                    if lo < t < hi:
                        best = min(best, value(t))
    return best


def _hull_segments(system: HCTSystem, q: FloatArray
                   ) -> tuple[list[int], FloatArray, FloatArray, FloatArray]:
    """The checked links' indices, centre lines in the vehicle box frame and half sizes."""
    desc = system.description
    qq = system.check_q(q)
    starts, ends = system.body_frames(qq)
    if desc.dimension == "planar":
        c, s = np.cos(qq[2]), np.sin(qq[2])
        rot_t = np.array([[c, -s], [s, c]])  # R^T with R = [[c, s], [-s, c]]: world -> vehicle
        origin = qq[:2]
        half = 0.5 * np.array([desc.vehicle.length, desc.vehicle.width])
    else:
        rot_t = rpy_matrix(qq[3], qq[4], qq[5]).T  # world -> vehicle
        origin = qq[:3]
        half = 0.5 * np.array([desc.vehicle.length, desc.vehicle.width, desc.vehicle.width])
    idx = _checked_links(system)
    p0 = ((starts[[k + 1 for k in idx]] - origin) @ rot_t.T).reshape(len(idx), len(half))
    p1 = ((ends[[k + 1 for k in idx]] - origin) @ rot_t.T).reshape(len(idx), len(half))
    if idx:  # the first link's joint housing (module notes) is not checked
        link = desc.links[idx[0]]
        cut = min(HOUSING_WIDTHS * 2.0 * collision_radius(link), link.length) / link.length
        p0[0] = p0[0] + cut * (p1[0] - p0[0])
    return idx, p0, p1, half


def _checked_links(system: HCTSystem) -> list[int]:
    """Indices of the links checked against the vehicle: after the first joint, length > 0."""
    out: list[int] = []
    jointed = False
    for k, link in enumerate(system.description.links):
        jointed = jointed or link.joint is not None
        if jointed and link.length > 0.0:
            out.append(k)
    return out


def _checked_radii(system: HCTSystem, idx: list[int]) -> FloatArray:
    """The radius each checked link is checked with (:func:`collision_radius`)."""
    links = system.description.links
    return np.array([collision_radius(links[k]) for k in idx])


def link_clearance(system: HCTSystem, q: FloatArray) -> LinkClearance:
    """Signed clearance [m] of each link (after the first joint) from the vehicle box at ``q``.

    The centre line's signed distance to the box
    (:func:`segment_box_signed_distance`; the first link after the first
    joint without its housing, module notes) minus the link's radius
    (:func:`collision_radius`): negative when the link is in the hull.

    Parameters
    ----------
    system : HCTSystem
        A planar or spatial system.
    q : array_like
        Configuration (n_q,) [m, rad].
    """
    idx, p0, p1, half = _hull_segments(system, q)
    radii = _checked_radii(system, idx)
    names = tuple(system.description.links[k].name for k in idx)
    if not idx:
        return LinkClearance(names, np.zeros(0), radii)
    values = np.array([segment_box_signed_distance_one(a, b, half) for a, b in zip(p0, p1)])
    return LinkClearance(names, values - radii, radii)


def clearance_along(system: HCTSystem, qs: FloatArray) -> FloatArray:
    """The smallest signed link-hull clearance at each configuration of ``qs`` (n, n_q) [m].

    :func:`link_clearance`'s minimum, all configurations' segments in one
    search; ``inf`` for a system without a checked link.

    Parameters
    ----------
    system : HCTSystem
        A planar or spatial system.
    qs : array_like
        Configurations (n, n_q) [m, rad].
    """
    qq = np.asarray(qs, dtype=float).reshape(-1, system.n_q)
    idx = _checked_links(system)
    if not idx or not len(qq):
        return np.full(len(qq), np.inf)
    segs = [_hull_segments(system, x) for x in qq]
    half = segs[0][3]
    p0 = np.stack([sg[1] for sg in segs])
    p1 = np.stack([sg[2] for sg in segs])
    values = segment_box_signed_distance(p0, p1, half) - _checked_radii(system, idx)
    return np.asarray(np.min(values, axis=1))


def check_collisions(system: HCTSystem, q: FloatArray) -> CollisionReport:
    """Links in the vehicle box and pairs of links that overlap at ``q`` (module notes).

    A link is in the vehicle when its signed clearance (:func:`link_clearance`)
    is below ``-CONTACT_TOL``; a pair of links overlaps when their centre
    lines are closer than the sum of their radii.

    Parameters
    ----------
    system : HCTSystem
        A planar or spatial system.
    q : array_like
        Configuration (n_q,) [m, rad].
    """
    qq = system.check_q(q)
    links = system.description.links
    hull = link_clearance(system, qq)
    hits = [n for n, v in zip(hull.names, hull.values) if v < -CONTACT_TOL]
    starts, ends = system.body_frames(qq)
    pairs: list[tuple[str, str]] = []
    for i in range(len(links)):
        for j in range(i + 2, len(links)):
            clearance = collision_radius(links[i]) + collision_radius(links[j])
            if sum(lk.length for lk in links[i + 1 : j]) < clearance:
                continue  # touching in every configuration (module notes)
            gap = segment_distance(starts[i + 1], ends[i + 1], starts[j + 1], ends[j + 1])
            if gap < clearance:
                pairs.append((links[i].name, links[j].name))
    return CollisionReport(tuple(hits), tuple(pairs), hull.minimum)
