"""The allocator's compiled state, split as pinocchio splits ``Model`` and ``Data``.

* :class:`TickModel`: what a tick only reads, built once from the actuation
  model and the options by :meth:`TickModel.build` and built again by
  :meth:`~hctctrl.allocation.Allocator.set_available` (faults are rare): the
  actuation constants, the cost terms, the box after faults, the rate limit,
  the tolerance and the iteration cap.
* :class:`TickData`: everything a tick writes, made for a model by
  :meth:`TickModel.create_data` (pinocchio's ``model.createData()``): J_a^T(q)
  (its constant entries copied from the model), the linear term ``g``, the
  rate-limited box, the warm-start multipliers, the solver's scratch, its KKT
  diagnostics ``info`` (entries named by
  :data:`hctctrl.allocation._dualnewton.INFO_FIELDS`; :meth:`TickData.kkt`
  gives them by name), the J_a^T fill's scratch and the pre-check's F_q
  (bound by :func:`bind_precheck`).

Both are numba ``structref`` objects with named fields; the kernels of
:mod:`hctctrl.allocation._tick` take them as ``(model, data, ...)``. From
Python the fields are read-only properties (the arrays themselves, not
copies: writing into an array writes the object's field).

Unboxing a ``structref`` when Python calls a compiled function costs several
times an array's, so the allocator's own call passes the pair as one int64
array of their addresses (:func:`addresses`); :func:`model_at` and
:func:`data_at` turn an address back into the object inside compiled code.
The addresses are valid while the Python objects live (the caller keeps them).
"""

from __future__ import annotations

from typing import Any

import numba as nb
import numpy as np
from numba.core import cgutils, types
from numba.experimental import structref
from numba.extending import intrinsic

from hctctrl._borrowed import without_meminfo
from hctctrl._validation import FloatArray
from hctctrl.allocation import _dualnewton as dn

__all__ = ["TickData", "TickModel", "addresses", "bind_precheck", "data_at", "model_at",
           "shared_arrays"]


class _Fields(types.StructRef):
    """A ``structref`` type whose fields are typed as given (literal types widened)."""

    def preprocess_fields(self, fields):  # noqa: D102 - numba hook
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


@structref.register
class TickModelType(_Fields):
    """Numba type of :class:`TickModel`."""


@structref.register
class TickDataType(_Fields):
    """Numba type of :class:`TickData`."""


_A1 = types.float64[::1]
_A2 = types.float64[:, ::1]
#: The fields of a :class:`TickModel`, in order, with their numba types.
MODEL_FIELDS = (
    ("n_a", types.intp), ("n_q", types.intp), ("spatial", types.boolean),
    ("thruster_wrench", _A2), ("anchors", _A2), ("attach", _A2), ("jat_constant", _A2),
    ("neg_wf", _A1), ("r", _A1), ("d", _A1), ("lower", _A1), ("upper", _A1),
    ("has_rate", types.boolean), ("rate", _A1), ("tol2", types.float64),
    ("max_iter", types.intp),
)
#: The fields of a :class:`TickData`, in order, with their numba types.
DATA_FIELDS = (
    ("jat", _A2), ("g", _A1), ("lo", _A1), ("hi", _A1), ("y", _A1), ("work", _A1),
    ("info", _A1), ("rot", _A2), ("euler_rate", _A2), ("unit", _A1), ("moment", _A1),
    ("fq_j_ref", _A2), ("fq_bmax", _A1), ("fq_normals", _A2), ("fq_offsets", _A1),
    ("fq_slack", _A1),
)
MODEL_TYPE = TickModelType(list(MODEL_FIELDS))
DATA_TYPE = TickDataType(list(DATA_FIELDS))


def _getter(name: str) -> Any:
    """A compiled ``obj.<name>`` read (compiled at its first use, not cached: Python-side reads)."""
    namespace: dict[str, Any] = {}
    exec(f"def get(obj):\n    return obj.{name}\n", namespace)  # noqa: S102 - a field name
    return nb.njit(namespace["get"])


class TickModel(structref.StructRefProxy):
    """The constants of an allocator's tick (build with :meth:`build`).

    Fields (read-only properties from Python): ``n_a``, ``n_q`` (int);
    ``spatial`` (bool); ``thruster_wrench`` (n_w, n_t) J_t^T in the vehicle
    frame; ``anchors``, ``attach`` (dim, n_c) [m]; ``jat_constant`` (n_q,
    n_a) the configuration-independent entries of J_a^T (zeros elsewhere);
    ``neg_wf`` = -W f_ref [N, N m], ``r`` = diag R, ``d`` = diag(W + R)
    (n_a,); ``lower``, ``upper`` (n_a,) the box after faults [N, N m];
    ``has_rate`` (bool) and ``rate`` (n_a,) the per-tick rate limit [N, N m]
    (zeros without one); ``tol2`` the squared relative feasibility tolerance;
    ``max_iter`` the Newton iteration cap.
    """

    n_a: int
    n_q: int
    spatial: bool
    thruster_wrench: FloatArray
    anchors: FloatArray
    attach: FloatArray
    jat_constant: FloatArray
    neg_wf: FloatArray
    r: FloatArray
    d: FloatArray
    lower: FloatArray
    upper: FloatArray
    has_rate: bool
    rate: FloatArray
    tol2: float
    max_iter: int

    @classmethod
    def build(cls, actuation: Any, options: Any, lower: FloatArray, upper: FloatArray,
              max_iter: int) -> TickModel:
        """The model of an allocator's tick (copies of everything but ``lower`` and ``upper``).

        Parameters
        ----------
        actuation : ActuationModel
            The system's :class:`~hctctrl.model.actuation.ActuationModel`.
        options : AllocatorOptions
            The allocator's :class:`~hctctrl.allocation.options.AllocatorOptions`
            (W, f_ref, R, rate limit, feasibility tolerance).
        lower, upper : numpy.ndarray
            (n_a,) float64 the box after faults [N, N m]; kept, not copied.
        max_iter : int
            Newton iteration cap.

        Returns
        -------
        TickModel
        """
        o = options
        d = o.weights + o.continuity
        jat = np.zeros((actuation.n_q, actuation.n_a))
        actuation.fill_constant(jat)
        n_a = jat.shape[1]
        rate = o.rate_limit
        return _new_model(  # type: ignore[call-arg]
            jat.shape[0], bool(actuation.spatial),
            *(np.array(a, dtype=float) for a in (actuation.thruster_wrench, actuation.anchors,
                                                  actuation.attachments)),
            jat, -(o.weights * o.f_ref), np.array(o.continuity, dtype=float),
            np.where(d > 0.0, d, 1.0), lower, upper, rate is not None,
            np.zeros(n_a) if rate is None else np.array(rate, dtype=float),
            float(o.feasibility_tol) ** 2, int(max_iter))

    def create_data(self) -> TickData:
        """A new :class:`TickData` for this model (a cold start: zero multipliers)."""
        return _create_data(self)


class TickData(structref.StructRefProxy):
    """What an allocator's tick writes (make with :meth:`TickModel.create_data`).

    Fields (read-only properties from Python; the arrays are the data's own):
    ``jat`` (n_q, n_a) J_a^T(q); ``g`` (n_a,) the linear term ``-W f_ref - R
    f_prev``; ``lo``, ``hi`` (n_a,) the rate-limited box; ``y`` (n_q,) the
    equality multipliers (the warm start; zero: a cold start); ``work`` the
    dual Newton scratch (its first n_a entries 1 / D); ``info``
    (:data:`~hctctrl.allocation._dualnewton.N_INFO`,) the solver's diagnostics
    (see :meth:`kkt`); ``rot``, ``euler_rate`` (dim, dim) and ``unit``,
    ``moment`` (dim,) the J_a^T fill's scratch; ``fq_j_ref``, ``fq_bmax``,
    ``fq_normals``, ``fq_offsets``, ``fq_slack``: the pre-check's F_q (empty
    until :func:`bind_precheck`).
    """

    jat: FloatArray
    g: FloatArray
    lo: FloatArray
    hi: FloatArray
    y: FloatArray
    work: FloatArray
    info: FloatArray
    rot: FloatArray
    euler_rate: FloatArray
    unit: FloatArray
    moment: FloatArray
    fq_j_ref: FloatArray
    fq_bmax: FloatArray
    fq_normals: FloatArray
    fq_offsets: FloatArray
    fq_slack: FloatArray

    def copy(self) -> TickData:
        """A deep copy (every array copied: J_a^T, the warm start, the scratch, F_q's binding)."""
        return _copy_data(self)

    def kkt(self) -> dict[str, float]:
        """The last solve's diagnostics by name (``_dualnewton.INFO_FIELDS``)."""
        return dict(zip(dn.INFO_FIELDS, self.info.tolist()))


def _field(name: str) -> property:
    """A read-only property: the field ``name`` read by a compiled getter."""
    get = _getter(name)

    def read(self: Any) -> Any:
        return get(self)

    return property(read, doc=f"The ``{name}`` field (see the class docstring).")


for _cls, _fields in ((TickModel, MODEL_FIELDS), (TickData, DATA_FIELDS)):
    for _name, _ in _fields:
        setattr(_cls, _name, _field(_name))
structref.define_boxing(TickModelType, TickModel)
structref.define_boxing(TickDataType, TickData)


@nb.njit(cache=True)
def _new_model(n_q, spatial, thruster_wrench, anchors, attach, jat_constant, neg_wf, r, d,
               lower, upper, has_rate, rate, tol2, max_iter):  # pragma: no cover - compiled
    m = structref.new(MODEL_TYPE)  # type: ignore[call-arg, var-annotated] # numba intrinsic
    m.n_a = neg_wf.shape[0]
    m.n_q = n_q
    m.spatial = spatial
    m.thruster_wrench = thruster_wrench
    m.anchors = anchors
    m.attach = attach
    m.jat_constant = jat_constant
    m.neg_wf = neg_wf
    m.r = r
    m.d = d
    m.lower = lower
    m.upper = upper
    m.has_rate = has_rate
    m.rate = rate
    m.tol2 = tol2
    m.max_iter = max_iter
    return m


@nb.njit(cache=True)
def _create_data(model):  # pragma: no cover - compiled
    n_a, n_q, dim = model.n_a, model.n_q, model.anchors.shape[0]
    data = structref.new(DATA_TYPE)  # type: ignore[call-arg, var-annotated] # numba intrinsic
    data.jat = model.jat_constant.copy()
    data.g = np.zeros(n_a)
    data.lo = np.zeros(n_a)
    data.hi = np.zeros(n_a)
    data.y = np.zeros(n_q)
    work = np.zeros(dn.work_size(n_a, n_q))
    for k in range(n_a):
        work[k] = 1.0 / model.d[k]  # the dual Newton kernel reads 1/D there
    data.work = work
    data.info = np.zeros(dn.N_INFO)
    data.rot = np.zeros((dim, dim))
    data.euler_rate = np.zeros((dim, dim))
    data.unit = np.zeros(dim)
    data.moment = np.zeros(dim)
    data.fq_j_ref = np.zeros((0, 0))
    data.fq_bmax = np.zeros(0)
    data.fq_normals = np.zeros((0, 0))
    data.fq_offsets = np.zeros(0)
    data.fq_slack = np.zeros(0)
    return data


@nb.njit(cache=True)
def shared_arrays(model, data):  # pragma: no cover - compiled
    """``(model.neg_wf, data.jat, data.y)``: the arrays themselves, for the allocator's Python.

    One cached call (the properties compile a getter each at their first use).
    """
    return model.neg_wf, data.jat, data.y


@nb.njit(cache=True)
def _copy_data(src):  # pragma: no cover - compiled
    data = structref.new(DATA_TYPE)  # type: ignore[call-arg, var-annotated] # numba intrinsic
    data.jat = src.jat.copy()
    data.g = src.g.copy()
    data.lo = src.lo.copy()
    data.hi = src.hi.copy()
    data.y = src.y.copy()
    data.work = src.work.copy()
    data.info = src.info.copy()
    data.rot = src.rot.copy()
    data.euler_rate = src.euler_rate.copy()
    data.unit = src.unit.copy()
    data.moment = src.moment.copy()
    data.fq_j_ref = src.fq_j_ref.copy()
    data.fq_bmax = src.fq_bmax.copy()
    data.fq_normals = src.fq_normals.copy()
    data.fq_offsets = src.fq_offsets.copy()
    data.fq_slack = src.fq_slack.copy()
    return data


@nb.njit(cache=True)
def bind_precheck(data, j_ref, bmax, normals, offsets, slack):  # pragma: no cover - compiled
    """Point ``data`` at the pre-check's current F_q (after each refresh or new bounds)."""
    data.fq_j_ref = j_ref
    data.fq_bmax = bmax
    data.fq_normals = normals
    data.fq_offsets = offsets
    data.fq_slack = slack


@intrinsic
def borrow(typingctx, obj, name):  # pragma: no cover - compiled
    """``obj.<name>`` (a literal field name) without a reference count: for the tick's loads.

    A structref's field read takes a reference to the array (an atomic
    increment, and a decrement when the local dies) on every access; the
    kernels read a dozen fields per tick. This view carries no reference (its
    ``meminfo`` is null): valid while ``obj`` is, i.e. inside the kernel, never
    stored or returned. Scalars are returned as they are.
    """
    from numba.experimental.structref import _Utils

    if not isinstance(name, types.StringLiteral) or name.literal_value not in obj.field_dict:
        return None
    attr = name.literal_value
    fieldtype = obj.field_dict[attr]

    def codegen(context, builder, sig, args):
        value = getattr(_Utils(context, builder, sig.args[0]).get_data_struct(args[0]), attr)
        if not isinstance(fieldtype, types.Array):
            return value
        return without_meminfo(context, builder, fieldtype, value)
    return fieldtype(obj, name), codegen


@intrinsic
def _address(typingctx, ref):  # pragma: no cover - compiled
    """The meminfo address of a structref, as an int64 (no reference taken)."""
    def codegen(context, builder, sig, args):
        ptr = cgutils.create_struct_proxy(sig.args[0])(context, builder, value=args[0]).meminfo
        return builder.ptrtoint(ptr, context.get_value_type(types.int64))
    return types.int64(ref), codegen


def _at(struct_type: Any) -> Any:
    """An intrinsic: the ``struct_type`` object at an address of :func:`_address` (a new ref)."""
    @intrinsic
    def at(typingctx, address):  # pragma: no cover - compiled
        def codegen(context, builder, sig, args):
            out = cgutils.create_struct_proxy(struct_type)(context, builder)
            out.meminfo = builder.inttoptr(args[0], out.meminfo.type)
            value = out._getvalue()
            context.nrt.incref(builder, struct_type, value)  # the caller releases it
            return value
        return struct_type(address), codegen
    return at


model_at = _at(MODEL_TYPE)
model_at.__doc__ = "The :class:`TickModel` at an address of :func:`addresses` (compiled code)."
data_at = _at(DATA_TYPE)
data_at.__doc__ = "The :class:`TickData` at an address of :func:`addresses` (compiled code)."


@nb.njit(cache=True)
def _pair(model, data):  # pragma: no cover - compiled
    out = np.empty(2, dtype=np.int64)
    out[0] = _address(model)  # type: ignore[call-arg]
    out[1] = _address(data)
    return out


def addresses(model: TickModel, data: TickData) -> np.ndarray:
    """``[address of model, address of data]`` (int64): valid while both objects live.

    Parameters
    ----------
    model : TickModel
        The model (keep a reference to it as long as the addresses are used).
    data : TickData
        The data (likewise).
    """
    return np.asarray(_pair(model, data))
