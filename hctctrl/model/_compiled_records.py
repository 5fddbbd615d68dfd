"""The chain constants as numba structs: one pointer per kernel call, the chain type as data.

A kernel called with a named tuple of arrays unboxes every array at every call
(about 2 us for the 17 of
:class:`hctctrl.model._compiled_planar.PlanarChainData`); a numba ``structref``
over the same arrays crosses as one pointer (about 0.5 us). :func:`chain_record`
builds the struct from the named tuple, field for field: the arrays are
*shared*, not copied, so a write into the tuple's ``current`` (a varying water
current) is what the kernels read next. The kernels take either form (numba
compiles one version each) and compute the same numbers; the tuples stay the
documented, picklable records.

The two struct types, :class:`PlanarChainType` and :class:`SpatialChainType`,
are what the generic kernels of :mod:`hctctrl.model._compiled_dynamics`
dispatch on (:func:`chain_kind`): one RK4, one forward-dynamics solve, one
terms entry point, specialised at compile time per chain type.

Imported lazily with the kernels; the constructors are compiled once and
cached on disk.
"""

from __future__ import annotations

from typing import Any

import numba as nb
from numba.core import types
from numba.experimental import structref

from hctctrl.model._compiled_planar import PlanarChainData
from hctctrl.model._compiled_rnea import SpatialChainData


class _ChainType(types.StructRef):
    """Common numba struct type of the chain records (fields: those of the named tuple)."""

    def preprocess_fields(self, fields):  # noqa: D102 - numba hook
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


@structref.register
class PlanarChainType(_ChainType):
    """Numba type of a planar chain's record (:class:`PlanarChainData`'s fields)."""


@structref.register
class SpatialChainType(_ChainType):
    """Numba type of a spatial chain's record (:class:`SpatialChainData`'s fields)."""


class PlanarChainRecord(structref.StructRefProxy):
    """A planar chain's constants as one numba struct (see :func:`chain_record`)."""


class SpatialChainRecord(structref.StructRefProxy):
    """A spatial chain's constants as one numba struct (see :func:`chain_record`)."""


structref.define_boxing(PlanarChainType, PlanarChainRecord)
structref.define_boxing(SpatialChainType, SpatialChainRecord)

_F1, _F2, _F3 = types.float64[::1], types.float64[:, ::1], types.float64[:, :, ::1]
_I1 = types.int64[::1]

_PLANAR = PlanarChainType([
    ("mount", _F1), ("current", _F1), ("lengths", _F1), ("link_joint", _I1),
    ("joint_offsets", _F1), ("local", types.complex128[::1]), ("mask", _F2),
    ("angle_coeff", _F2), ("m_rot", _F2), ("mass", _F1), ("added_x", _F1), ("added_z", _F1),
    ("drag_u", _F1), ("drag_w", _F1), ("drag_rot", _F1), ("weight", _F1), ("buoyancy", _F1),
])

_SPATIAL = SpatialChainType([
    ("parent_pos", _F2), ("pre_rot", _F3), ("axes", _F2), ("joint", _I1), ("offsets", _F1),
    ("rigid", _F3), ("added", _F3), ("drag", _F2), ("com", _F2), ("cob", _F2),
    ("weight", _F1), ("buoyancy", _F1), ("current", _F1), ("tip_length", types.float64),
])


def chain_kind(typ: Any) -> str | None:
    """``"planar"``, ``"spatial"`` or None for the numba type of a chain argument.

    Parameters
    ----------
    typ : numba.core.types.Type
        The type of a record (:class:`PlanarChainType`, :class:`SpatialChainType`)
        or of a chain's named tuple.
    """
    if isinstance(typ, PlanarChainType):
        return "planar"
    if isinstance(typ, SpatialChainType):
        return "spatial"
    cls = getattr(typ, "instance_class", None)
    if cls is PlanarChainData:
        return "planar"
    if cls is SpatialChainData:
        return "spatial"
    return None


@nb.njit(cache=True)
def _new_planar(mount, current, lengths, link_joint, joint_offsets, local, mask, angle_coeff,
                m_rot, mass, added_x, added_z, drag_u, drag_w, drag_rot, weight,
                buoyancy):  # pragma: no cover - compiled
    r = structref.new(_PLANAR)  # type: ignore[call-arg, var-annotated] # numba intrinsic
    r.mount, r.current, r.lengths, r.link_joint = mount, current, lengths, link_joint
    r.joint_offsets, r.local, r.mask, r.angle_coeff = joint_offsets, local, mask, angle_coeff
    r.m_rot, r.mass, r.added_x, r.added_z = m_rot, mass, added_x, added_z
    r.drag_u, r.drag_w, r.drag_rot, r.weight, r.buoyancy = drag_u, drag_w, drag_rot, weight, \
        buoyancy
    return r


@nb.njit(cache=True)
def _new_spatial(parent_pos, pre_rot, axes, joint, offsets, rigid, added, drag, com, cob,
                 weight, buoyancy, current, tip_length):  # pragma: no cover - compiled
    r = structref.new(_SPATIAL)  # type: ignore[call-arg, var-annotated] # numba intrinsic
    r.parent_pos, r.pre_rot, r.axes, r.joint, r.offsets = parent_pos, pre_rot, axes, joint, \
        offsets
    r.rigid, r.added, r.drag, r.com, r.cob = rigid, added, drag, com, cob
    r.weight, r.buoyancy, r.current, r.tip_length = weight, buoyancy, current, tip_length
    return r


def chain_record(data: PlanarChainData | SpatialChainData) -> Any:
    """The chain named tuple ``data`` as its numba struct (the arrays shared, not copied).

    Parameters
    ----------
    data : PlanarChainData or SpatialChainData
        The chain's constants.
    """
    if isinstance(data, PlanarChainData):
        return _new_planar(*data)
    return _new_spatial(*data)
