"""The compiled loop's actuator bank: constants (:class:`BankModel`), state (:class:`BankData`).

:func:`build_bank` reads a built :class:`hctctrl.sim.actuators.base.ActuatorBank`
whose parts are the built-in models, one per kind of actuator (a slice of
``f_a``):

- :class:`hctctrl.sim.actuators.lag.FirstOrderLag` (any kind);
- :class:`hctctrl.sim.actuators.thruster.ThrusterModel` (the thrusters);
- :class:`hctctrl.sim.actuators.winch.WinchModel` (the cables);

each possibly wrapped by :class:`hctctrl.sim.actuators.real.Gained` (the
truth's thruster gains) and then by the fault hook's broken-actuator wrapper
(:class:`hctctrl.sim.faults.FaultHook`). :func:`bank_step` is
:meth:`ActuatorBank.step` in one compiled call with the models' own kernels
(the lag's ``f += alpha (command - f)`` clipped, as
:func:`hctctrl.sim._compiled.first_order_lag`;
:func:`hctctrl.sim.actuators._kernels.thruster_step`;
:func:`hctctrl.sim.actuators._kernels.winch_tick`), then the gains and the
broken entries, in the wrappers' order: the same numbers. A winch not yet
settled (its first step, :meth:`WinchModel.step`) is settled on the copy of
its data at the plant's configuration, as its first step would.
:func:`write_bank` puts the state back into the models.

The data are copies: the compiled ticks never touch the models.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba as nb
import numpy as np

from hctctrl.sim.actuators._kernels import thruster_step, winch_tick


class BankModel(NamedTuple):
    """Constants of the compiled actuator bank (:func:`build_bank`), per entry of ``f_a``.

    Attributes
    ----------
    dt : float
        The step [s].
    is_lag : numpy.ndarray
        (n_a,) bool: the entry is a first-order lag's.
    alpha, lower, upper : numpy.ndarray
        (n_a,) the lags' ``1 - exp(-dt / tau)`` and limits (unused for other entries).
    gain : numpy.ndarray
        (n_a,) the gain on the model's output (1 without :class:`Gained`).
    dead : numpy.ndarray
        (n_a,) bool: broken, the entry delivers 0.
    dead_inner : numpy.ndarray
        (n_a,) bool: broken with the wrapper right around the model (no gain
        between): the model's own output is zeroed (a lag's state).
    thrusters : numpy.ndarray
        :data:`hctctrl.sim.actuators._kernels.THRUSTER_MODEL` records (empty: none).
    thruster_at : int
        The first thruster model's entry in ``f_a``.
    winches : numpy.ndarray
        :data:`hctctrl.sim.actuators._kernels.WINCH_MODEL` records (empty: none).
    winch_at : int
        The first winch's entry in ``f_a``.
    winch_substeps : int
        The winches' substeps per step.
    """

    dt: float
    is_lag: np.ndarray
    alpha: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    gain: np.ndarray
    dead: np.ndarray
    dead_inner: np.ndarray
    thrusters: np.ndarray
    thruster_at: int
    winches: np.ndarray
    winch_at: int
    winch_substeps: int


class BankData(NamedTuple):
    """What :func:`bank_step` writes (copies of the models' state).

    Attributes
    ----------
    raw : numpy.ndarray
        (n_a,) each model's own output before the gains: a lag's state ``f``,
        the thruster and winch models' ``f``.
    thrusters : numpy.ndarray
        :data:`hctctrl.sim.actuators._kernels.THRUSTER_DATA` records (a copy).
    winches : numpy.ndarray
        :data:`hctctrl.sim.actuators._kernels.WINCH_DATA` records (a copy).
    """

    raw: np.ndarray
    thrusters: np.ndarray
    winches: np.ndarray


def _layers(model: Any) -> tuple[Any, Any, Any]:
    """``(inner model, Gained or None, broken wrapper or None)`` of a bank part."""
    from hctctrl.sim.actuators.real import Gained
    from hctctrl.sim.faults import _Broken

    broken = model if type(model) is _Broken else None
    if broken is not None:
        model = broken.model
    gained = model if type(model) is Gained else None
    if gained is not None:
        model = gained.model
    return model, gained, broken


def inner_models(bank: Any) -> list[Any]:
    """The bank's models without their wrappers (gains, broken entries), in ``parts`` order.

    Parameters
    ----------
    bank : ActuatorBank
        The bank.
    """
    return [_layers(part)[0] for _, part in bank.parts]


def build_bank(bank: Any, dt: float, q: np.ndarray) -> str | tuple[BankModel, BankData]:
    """``(model, data)`` of ``bank``, or why its parts are not the built-in models.

    Parameters
    ----------
    bank : ActuatorBank
        The loop's bank, in the state of the end of the last tick done.
    dt : float
        The control period [s] (the bank's step).
    q : numpy.ndarray
        The plant's configuration (where a winch not yet settled settles).
    """
    from hctctrl.sim.actuators import _kernels
    from hctctrl.sim.actuators.base import ActuatorBank
    from hctctrl.sim.actuators.lag import FirstOrderLag
    from hctctrl.sim.actuators.thruster import ThrusterModel
    from hctctrl.sim.actuators.winch import WinchModel

    if type(bank) is not ActuatorBank:
        return "the actuator bank is not the built-in ActuatorBank"
    n = bank.applied.shape[0]
    is_lag = np.zeros(n, dtype=bool)
    alpha, lower, upper = np.zeros(n), np.zeros(n), np.zeros(n)
    gain, raw = np.ones(n), np.zeros(n)
    dead, dead_inner = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    thrusters, th_data = (np.zeros(0, dtype=_kernels.THRUSTER_MODEL),
                          np.zeros(0, dtype=_kernels.THRUSTER_DATA))
    winches, w_data = (np.zeros(0, dtype=_kernels.WINCH_MODEL),
                       np.zeros(0, dtype=_kernels.WINCH_DATA))
    th_at = w_at = 0
    substeps = 1
    for sl, part in bank.parts:
        inner, gained, broken = _layers(part)
        kind = type(inner)
        if "step" in getattr(inner, "__dict__", {}) or "reset" in getattr(inner, "__dict__", {}):
            return (f"{kind.__name__}.step is replaced on the instance (the compiled ticks "
                    "would not call it)")
        if getattr(inner, "_dt", dt) not in (dt, -1.0):
            return "the actuators were stepped with another period than the loop's"
        if kind is FirstOrderLag:
            is_lag[sl] = True
            lower[sl], upper[sl] = inner.lower, inner.upper
            alpha[sl] = float(1.0 - np.exp(-dt / inner.tau))  # as FirstOrderLag.step does
            raw[sl] = inner.f
        elif kind is ThrusterModel and not thrusters.shape[0]:
            thrusters, th_data, th_at = inner.model, inner.data.copy(), sl.start
            th_data["alpha"] = 1.0 - np.exp(-dt / inner.tau)  # as ThrusterModel.step does
            raw[sl] = inner.f
        elif kind is WinchModel and not winches.shape[0]:
            winches, w_data, w_at = inner.model, inner.data.copy(), sl.start
            substeps = int(inner.p.substeps)
            if inner._pending:  # its first step settles it at the plant's q
                length, _ = inner.lengths(q, np.zeros(len(q)))
                w_data["free"] = inner.ea * length / (inner.ea + inner.tension)
                w_data["omega"] = 0.0
                w_data["integ"] = 0.0
            raw[sl] = inner.f
        else:
            return (f"the actuators are not the built-in models (first-order lags, thruster "
                    f"and winch models): {kind.__name__}")
        if gained is not None:
            gain[sl] = gained.gain
        if broken is not None:
            dead[sl] = broken.dead
            if gained is None:
                dead_inner[sl] = broken.dead
    model = BankModel(float(dt), is_lag, alpha, lower, upper, gain, dead, dead_inner,
                      thrusters, int(th_at), winches, int(w_at), substeps)
    return model, BankData(raw, th_data, w_data)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def bank_step(m, d, command, q, qd, applied):  # pragma: no cover - compiled
    """One step of the bank (module notes): ``applied`` (n_a,) from ``command`` at ``(q, qd)``.

    Parameters
    ----------
    m : BankModel
        The constants.
    d : BankData
        The models' state, updated in place.
    command : numpy.ndarray
        (n_a,) the allocation's f_a.
    q, qd : numpy.ndarray
        The plant's state at the start of the step (the winches' cable lengths).
    applied : numpy.ndarray
        (n_a,) written: the applied forces.
    """
    raw = d.raw
    for i in range(raw.shape[0]):  # f += alpha (command - f), within the limits
        if m.is_lag[i]:
            v = raw[i] + m.alpha[i] * (command[i] - raw[i])
            if v < m.lower[i]:
                v = m.lower[i]
            elif v > m.upper[i]:
                v = m.upper[i]
            raw[i] = v
    n_t = m.thrusters.shape[0]
    if n_t:
        a = m.thruster_at
        thruster_step(m.thrusters, d.thrusters, command[a: a + n_t], m.dt, raw[a: a + n_t])
    n_w = m.winches.shape[0]
    if n_w:
        a = m.winch_at
        winch_tick(m.winches, d.winches, q, qd, command[a: a + n_w], m.dt, m.winch_substeps,
                   raw[a: a + n_w])
    for i in range(raw.shape[0]):
        if m.dead_inner[i]:
            raw[i] = 0.0
        applied[i] = 0.0 if m.dead[i] else m.gain[i] * raw[i]


def write_bank(bank: Any, model: BankModel, data: BankData, applied: np.ndarray) -> None:
    """Put the compiled bank's state into ``bank``'s models (after the ticks done).

    Parameters
    ----------
    bank : ActuatorBank
        The loop's bank (the one :func:`build_bank` read).
    model : BankModel
        Its constants.
    data : BankData
        The state the compiled steps left.
    applied : numpy.ndarray
        (n_a,) the applied forces of the last step.
    """
    from hctctrl.sim.actuators.thruster import ThrusterModel
    from hctctrl.sim.actuators.winch import WinchModel

    bank.applied[:] = applied
    for sl, part in bank.parts:
        inner, gained, _ = _layers(part)
        inner.f = data.raw[sl].copy()
        if type(inner) is ThrusterModel:
            inner.data[:] = data.thrusters
            inner._dt = model.dt
        elif type(inner) is WinchModel:
            inner.data[:] = data.winches
            inner._pending = False
        if gained is not None:
            gained._out[:] = applied[sl]
