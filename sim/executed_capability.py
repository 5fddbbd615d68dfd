"""alpha_M along the path a run executed: the paper's static prediction and what it leaves out.

The force sweep (:mod:`hctctrl.sim.sweep`) compares the largest force the closed
loop sustains with what the capability tools predict. This module evaluates
eq. (18) (:func:`hctctrl.capability.capability_along_path`) at configurations
sampled from a run's log (the plant's true ``q``, vehicle pose included) in
the metrics window, four ways:

* ``planned``: the controller's nominal model, static bias, along the
  *planned* path (the chosen posture translated around the task circle, as
  :func:`hctctrl.capability.paths.vehicle_circle_path` builds it): what one
  predicts before running;
* ``nominal_static``: the nominal model, static bias, at the *executed*
  configurations: the paper's tool as the controller's model answers it;
* ``truth_static``: the plant's true system (drawn parameters, true cable
  anchors), its thrusters' true gains applied to their limits, and the true
  water current at the sample's time, static bias;
* ``truth_dynamic``: as ``truth_static`` with the bias of the executed
  motion averaged over a window of ``window`` seconds centred on the sample:
  ``M(q) (qd(t + w/2) - qd(t - w/2)) / w + mean(C qd + D + Q)`` (inertia,
  Coriolis, drag at the executed velocity relative to the current).
  ``truth_static - truth_dynamic`` estimates the capability that the motion
  consumed. It is not a strict bound on the window's mean contact force: the
  momentum balance ``mean(J_a^T f_a) = mean(h) + J_e^T s mean(F)`` holds with
  J_a and J_e frozen only if the configuration is, and alpha_M is sensitive
  to the arm posture (0.05 rad of joint 2 moves it by about 200 N on the
  paper's system). Measured on the sweep's 618.75 N HCT run (seed 0): the
  worst sample gives 560 N while the contact force averaged 609 N over that
  window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from hctctrl.capability import capability_along_path
from hctctrl.capability.paths import vehicle_circle_path
from hctctrl.exceptions import SimulationError
from hctctrl.model.system import HCTSystem
from hctctrl.sim.environment import CurrentParams, current_at
from hctctrl.sim.frames import PLANAR, TaskFrame
from hctctrl.sim.truth import Truth

#: The four predictions of :class:`ExecutedCapability`, in the order of the module notes.
PREDICTIONS = ("planned", "nominal_static", "truth_static", "truth_dynamic")


@dataclass(frozen=True)
class ExecutedCapability:
    """alpha_M [N] at sampled times of a run (module notes).

    Attributes
    ----------
    t : numpy.ndarray
        (k,) sample times [s] of the executed predictions.
    q : numpy.ndarray
        (k, n_q) executed (true) configurations at those times [m, rad].
    planned : numpy.ndarray
        (p,) alpha_M along the planned path [N].
    nominal_static, truth_static, truth_dynamic : numpy.ndarray
        (k,) alpha_M at the executed configurations [N]; NaN where the force
        line misses F_e.
    window : float
        Averaging window of ``truth_dynamic`` [s].
    """

    t: np.ndarray
    q: np.ndarray
    planned: np.ndarray
    nominal_static: np.ndarray
    truth_static: np.ndarray
    truth_dynamic: np.ndarray
    window: float

    def smallest(self) -> dict[str, float]:
        """The smallest alpha_M of each prediction [N] (NaN when none is finite)."""
        out = {}
        for name in PREDICTIONS:
            a = getattr(self, name)
            out[name] = float(np.nanmin(a)) if np.isfinite(a).any() else math.nan
        return out


def true_bounds(truth: Truth) -> tuple[np.ndarray, np.ndarray]:
    """Actuator limits the plant delivers [N, N m]: thruster limits times their true gains.

    The thruster model clips the command to the allowed range and the true
    thruster delivers ``gain`` times it (:mod:`hctctrl.sim.actuators.thruster`);
    cables and joints deliver their description's limits.

    Parameters
    ----------
    truth : Truth
        The run's true system and parameters.
    """
    sys_ = truth.system
    lo, hi = sys_.actuator_bounds()
    gain = np.ones(sys_.n_a)
    gain[sys_.thrusters] = truth.thruster_gain
    return lo * gain, hi * gain


def current_schedule(truth: Truth, current: CurrentParams) -> Any:
    """``t -> (x, z)`` the water current of the plant [m/s] (as the lightweight plant uses it).

    Parameters
    ----------
    truth : Truth
        The run's true system and parameters.
    current : CurrentParams
        The current's parameters.
    """
    if truth.current.varies:
        return truth.current.at
    base = np.array(truth.system.description.environment.current, dtype=float)
    return lambda t: tuple(current_at(base, current, t))


def executed_capability(nominal: HCTSystem, truth: Truth, log: dict[str, np.ndarray],
                        q0: np.ndarray, radius: float, t_from: float,
                        current: CurrentParams | None = None, frame: TaskFrame = PLANAR,
                        samples: int = 120, window: float = 1.0,
                        planned_points: int = 72) -> ExecutedCapability:
    """The predictions of the module notes for one run.

    Parameters
    ----------
    nominal : HCTSystem
        The controller's model (planar).
    truth : Truth
        The plant's truth (:mod:`hctctrl.sim.truth`; the nominal truth for ``--truth nominal``).
    log : dict
        The run's log: ``t`` [s], ``q`` (n, n_q) [m, rad], ``qd`` (n, n_q) [m/s, rad/s].
    q0 : numpy.ndarray
        The planned posture (start configuration) [m, rad].
    radius : float
        Task circle radius [m] (the planned path).
    t_from : float
        Start of the window [s] (the metrics' settling time).
    current : CurrentParams, optional
        The run's extra current variation (used when the truth's current is constant).
    frame : TaskFrame
        Gives the force direction ``s``.
    samples : int
        Most executed samples (evenly spaced in the window).
    window : float
        Averaging window of the dynamic bias [s].
    planned_points : int
        Points of the planned circle.

    Raises
    ------
    SimulationError
        If the log has no tick at or after ``t_from`` or ``window`` is not positive.
    """
    if not (math.isfinite(window) and window > 0):
        raise SimulationError(f"window = {window!r}: give a finite averaging window > 0 [s]")
    t = np.asarray(log["t"], dtype=float)
    ticks = np.nonzero(t >= t_from)[0]
    if ticks.size == 0:
        raise SimulationError(
            f"the log ends at {t[-1] if t.size else 0.0:g} s, before t_from = {t_from:g} s: no "
            "executed configuration to evaluate; run longer or lower the settling time")
    idx = ticks[np.linspace(0, ticks.size - 1, min(samples, ticks.size)).astype(int)]
    q, qd = np.asarray(log["q"], dtype=float), np.asarray(log["qd"], dtype=float)
    s = frame.s
    planned = capability_along_path(
        nominal, vehicle_circle_path(nominal, q0, radius, planned_points).q, s,
        explain=False).alpha_max
    nominal_static = capability_along_path(nominal, q[idx], s, explain=False).alpha_max
    true_sys = truth.system
    ev = true_sys.dynamics_evaluator()
    water = current_schedule(truth, current if current is not None else CurrentParams())
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    half = max(1, int(round(0.5 * window / dt)))
    zero = np.zeros(true_sys.n_q)
    h_static = np.empty((idx.size, true_sys.n_q))
    h_dyn = np.empty_like(h_static)
    for i, k in enumerate(idx):
        ev.current = water(float(t[k]))
        mm, h_static[i] = ev.evaluate(q[k], zero)[:2]
        a, b = max(0, k - half), min(t.size - 1, k + half)
        span = t[b] - t[a]
        acc = (qd[b] - qd[a]) / span if span > 0 else zero
        inner = np.linspace(a, b, 21).astype(int)
        mean = np.zeros(true_sys.n_q)
        for j in inner:
            ev.current = water(float(t[j]))
            mean += ev.evaluate(q[j], qd[j])[1]
        h_dyn[i] = mm @ acc + mean / inner.size
    bounds = true_bounds(truth)
    truth_static = capability_along_path(true_sys, q[idx], s, explain=False, bias=h_static,
                                         bounds=bounds).alpha_max
    truth_dynamic = capability_along_path(true_sys, q[idx], s, explain=False, bias=h_dyn,
                                          bounds=bounds).alpha_max
    return ExecutedCapability(t[idx], q[idx], planned, nominal_static, truth_static,
                              truth_dynamic, float(window))
