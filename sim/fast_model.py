"""The compiled loop's records: the constants of a run (:class:`FastModel`) and its state.

After pinocchio's model/data split: :func:`build_fast` reads a built
:class:`hctctrl.sim.loop.Loop` once and returns a :class:`FastModel` (what no
tick changes: the plant's and the controller's chain records, J_a^T's
constants, the lags, the sensors' rates and noise, the filter's matrices, the
controller's gains, the load cells, the divergence limits) and a
:class:`FastData` (everything a tick writes: the plant's state, the applied
forces, the filter's ``x`` and ``P``, the controller's integral and cached
model, the allocator's tick data and previous command, the load-cell
counters), each with named fields. The data are *copies* of the components'
state: the compiled ticks (:mod:`hctctrl.sim.fast_kernel`) never touch the
components, so the reference loop can still run from the start, and
:func:`write_back` puts the final state into the components after a run.

:func:`build_fast` returns a reason instead when a component is not one the
compiled ticks reproduce (:func:`hctctrl.sim.fast_loop.fast_plan` states it).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

#: Sensors of the compiled ticks, in the loop's order: bit ``1 << i`` of a due mask.
POSE, ENCODERS, FORCE = 0, 1, 2


class FastModel(NamedTuple):
    """Constants of a compiled run (built once by :func:`build_fast`).

    Attributes
    ----------
    dt : float
        Control period [s].
    n_q, n_a : int
        Generalized coordinates, actuators.
    n_v : int
        Vehicle pose coordinates (the pose sensor's entries of ``q``).
    plant_chain, ctrl_chain : PlanarChainRecord
        The plant's (true) and the controller's (nominal) chain records
        (:mod:`hctctrl.model._compiled_records`).
    thruster_wrench, anchors, attach : numpy.ndarray
        The plant's J_a^T constants (:func:`hctctrl.model._compiled.planar_fill`).
    s : numpy.ndarray
        Force direction (2,).
    normal_axis : int
        The world axis along ``s`` (the pad's).
    pad_stiffness, pad_damping, pad_offset : float
        The pad [N/m, N s/m, m] (:class:`hctctrl.sim.environment.MovingContact`).
    bank : BankModel
        The actuator bank's constants (:mod:`hctctrl.sim.fast_actuators`: lags,
        thruster and winch models, the truth's gains, broken entries).
    water : bool
        Whether the plant's water current varies: the ticks then set
        ``plant_chain``'s current (an own copy) from the rows
        :func:`water_rows` gives.
    every : numpy.ndarray
        Ticks between two samples of each sensor (3,) int.
    pose_std, encoder_std, force_std : numpy.ndarray
        The sensors' true noise.
    kf_f, kf_b, kf_q : numpy.ndarray
        The filter's F, B, Q.
    kf_h, kf_r : tuple of numpy.ndarray
        Stacked H and R of each due mask (index 0 unused).
    i_force : int
        The force entry of the filter's state.
    alloc_model : TickModel
        The allocator's compiled tick model (:meth:`hctctrl.allocation.Allocator.compiled_tick`).
    model_every : int
        Ticks between two refreshes of the controller's M and n.
    gains : numpy.ndarray
        The law's gains record (:data:`hctctrl.sim._compiled.LAW_GAINS`).
    w_inv, posture, kp_vec : numpy.ndarray
        The law's inverse weights, null-space posture and its gains (n_q,).
    cables : numpy.ndarray
        Indices of the cables in ``f_a`` (int); empty: no load cells.
    cell_noise, cell_threshold : float
        Load cells' noise [N] and threshold [N].
    cell_floor : numpy.ndarray
        Per cable, the least command at which a low reading counts [N]
        (:class:`hctctrl.sim.fault_detection.CableMonitor`).
    cell_ticks : int
        Ticks below threshold that declare a cable lost.
    max_speed2, max_excursion2 : float
        Divergence limits (squared) [m^2/s^2, m^2].
    origin : numpy.ndarray
        The vehicle's start position (its position entries of ``q``) [m].
    n_position : int
        Number of position entries of ``q``.
    no_shift, no_m, no_v : numpy.ndarray
        Empty arrays (the filter's input shift, the controller's unused outputs).
    """

    dt: float
    n_q: int
    n_a: int
    n_v: int
    plant_chain: Any
    ctrl_chain: Any
    thruster_wrench: np.ndarray
    anchors: np.ndarray
    attach: np.ndarray
    s: np.ndarray
    normal_axis: int
    pad_stiffness: float
    pad_damping: float
    pad_offset: float
    bank: Any
    water: bool
    every: np.ndarray
    pose_std: np.ndarray
    encoder_std: np.ndarray
    force_std: np.ndarray
    kf_f: np.ndarray
    kf_b: np.ndarray
    kf_q: np.ndarray
    kf_h: tuple[np.ndarray, ...]
    kf_r: tuple[np.ndarray, ...]
    i_force: int
    alloc_model: Any
    model_every: int
    gains: np.ndarray
    w_inv: np.ndarray
    posture: np.ndarray
    kp_vec: np.ndarray
    cables: np.ndarray
    cell_noise: float
    cell_threshold: float
    cell_floor: np.ndarray
    cell_ticks: int
    max_speed2: float
    max_excursion2: float
    origin: np.ndarray
    n_position: int
    no_shift: np.ndarray
    no_m: np.ndarray
    no_v: np.ndarray


class FastData(NamedTuple):
    """What the compiled ticks write (copies of the components' state, named fields).

    Attributes
    ----------
    q, qd : numpy.ndarray
        The plant's state (n_q,) [m, rad; m/s, rad/s].
    applied : numpy.ndarray
        The actuators' applied forces (n_a,) [N, N m].
    bank : BankData
        The actuator models' state (:mod:`hctctrl.sim.fast_actuators`).
    current : numpy.ndarray
        The plant chain's water current (2,) [m/s]: with a varying one, the
        array of ``FastModel.plant_chain``'s own copy, which the ticks write.
    x, p : numpy.ndarray
        The filter's state and covariance.
    ctrl_mm, ctrl_n : numpy.ndarray
        The controller's cached M and ``C qd + D + Q``.
    last_acc : numpy.ndarray
        The acceleration handed to the filter's next prediction (n_q,).
    counters : numpy.ndarray
        int64: ``[controller ticks, 1 when the next allocation must be Python's]``.
    integral : numpy.ndarray
        (1,) the force-error integral [N s].
    alloc_data : TickData
        A copy of the allocator's compiled tick data (its warm start included).
    f_prev : numpy.ndarray
        The allocator's previous command (n_a,).
    cell_low : numpy.ndarray
        Ticks each cable's load cell has read below the threshold (int64).
    available : numpy.ndarray
        Whether each cable may be used (bool).
    cell_reading : numpy.ndarray
        The load cells' last readings [N].
    plant_mm, plant_n, x_e, j_e, jd, f_e, force : numpy.ndarray
        The tick's plant terms (M, n), tip position, Jacobian, bias, the pad's
        force (2,) and along s (1,).
    x_new, z : numpy.ndarray
        The filter's next state, the stacked samples.
    cx_e, cj_e, cjd : numpy.ndarray
        The controller's tip position, Jacobian and bias.
    qdd, f_q, fq_in, integral_next : numpy.ndarray
        The controller's acceleration, request (and the allocator's copy of it),
        the integral if the allocation is feasible (1,).
    f_a, achieved, y_before : numpy.ndarray
        The tick's allocation, its image, the allocator's warm start before it.
    jat, q_new, qd_new : numpy.ndarray
        The plant's J_a^T and next state.
    """

    q: np.ndarray
    qd: np.ndarray
    applied: np.ndarray
    bank: Any
    current: np.ndarray
    x: np.ndarray
    p: np.ndarray
    ctrl_mm: np.ndarray
    ctrl_n: np.ndarray
    last_acc: np.ndarray
    counters: np.ndarray
    integral: np.ndarray
    alloc_data: Any
    f_prev: np.ndarray
    cell_low: np.ndarray
    available: np.ndarray
    cell_reading: np.ndarray
    plant_mm: np.ndarray
    plant_n: np.ndarray
    x_e: np.ndarray
    j_e: np.ndarray
    jd: np.ndarray
    f_e: np.ndarray
    force: np.ndarray
    x_new: np.ndarray
    z: np.ndarray
    cx_e: np.ndarray
    cj_e: np.ndarray
    cjd: np.ndarray
    qdd: np.ndarray
    f_q: np.ndarray
    fq_in: np.ndarray
    integral_next: np.ndarray
    f_a: np.ndarray
    achieved: np.ndarray
    y_before: np.ndarray
    jat: np.ndarray
    q_new: np.ndarray
    qd_new: np.ndarray


class FastLog(NamedTuple):
    """The loop's log channels the compiled ticks write (the arrays of the run's TickLog).

    Parameters
    ----------
    t, q, qd, q_est, qd_est, x_e, x_ref, force, force_est : numpy.ndarray
        As :meth:`hctctrl.sim.loop.Loop.run` writes them.
    f_q_desired, f_q_achieved, f_a_command, f_a_applied : numpy.ndarray
        Likewise.
    status, feasible : numpy.ndarray
        int8 and bool channels.
    alloc_time : numpy.ndarray
        The compiled tick's time, in cycles of the CPU's counter until the
        caller scales it to seconds.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_est: np.ndarray
    qd_est: np.ndarray
    x_e: np.ndarray
    x_ref: np.ndarray
    force: np.ndarray
    force_est: np.ndarray
    f_q_desired: np.ndarray
    f_q_achieved: np.ndarray
    f_a_command: np.ndarray
    f_a_applied: np.ndarray
    status: np.ndarray
    feasible: np.ndarray
    alloc_time: np.ndarray


def water_rows(loop: Any, k0: int, k1: int) -> np.ndarray:
    """The plant's water current at ticks ``k0 .. k1 - 1`` (rows (x, z)), as its steps set it.

    Empty (0, 2) when the current is constant (:attr:`FastModel.water` False).
    A varying one is :attr:`LightweightPlant.current_schedule` (the truth's slow
    current) or ``current_params``' sine (:func:`hctctrl.sim.environment.current_at`),
    at the plant's time of the tick, ``t0 + k dt``.

    Parameters
    ----------
    loop : Loop
        The loop (its plant).
    k0, k1 : int
        First tick and one past the last.
    """
    from hctctrl.sim.environment import current_at

    plant, dt = loop.plant, loop.config.dt
    schedule = plant.current_schedule
    if schedule is None and not plant.current_params.amplitude:
        return np.zeros((0, 2))
    rows = np.empty((k1 - k0, 2))
    for k in range(k0, k1):
        t = plant._t0 + k * dt  # the plant's clock (LightweightPlant.step)
        cur = (schedule(t) if schedule is not None
               else current_at(plant.base_current, plant.current_params, t))
        rows[k - k0, 0], rows[k - k0, 1] = float(cur[0]), float(cur[1])
    return rows


def _sensor_layout(loop: Any) -> str | tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The planar sensors' rates and noise, or why the sensors are not those."""
    from hctctrl.sim.sensors.base import CoordinateSensor, ticks_between_samples
    from hctctrl.sim.sensors.ideal import ForceSensor

    sensors, frame, est = loop.sensors, loop.frame, loop.estimator
    kinds = [type(s) for s in sensors]
    if kinds != [CoordinateSensor, CoordinateSensor, ForceSensor]:
        return ("the sensors are not the ideal planar set (pose, encoders, force): "
                f"{[s.name for s in sensors]}")
    pose, enc, force = sensors
    if (pose.name, enc.name) != ("pose", "encoders") or pose.index != frame.pose or \
            enc.index != frame.joints:
        return "the coordinate sensors are not the pose and the encoders of the frame"
    if not all(est.knows(s.name) for s in sensors):
        return "the filter does not fuse every sensor (a sensor logged apart)"
    every = np.array([ticks_between_samples(s.rate, loop.config.dt) for s in sensors],
                     dtype=np.int64)
    return every, pose.noise.std.copy(), enc.noise.std.copy(), force.noise.std.copy()


def _filter_matrices(est: Any) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """Stacked (H, R) of every due mask of the three sensors, as the filter stacks them."""
    names = ("pose", "encoders", "force")
    hs: list[np.ndarray] = [np.zeros((1, est.nx))]
    rs: list[np.ndarray] = [np.zeros((1, 1))]
    for mask in range(1, 8):
        due = tuple(n for i, n in enumerate(names) if mask >> i & 1)
        h, r = est._matrices(due)  # the filter's own stacking (cached per tuple of names)
        hs.append(np.ascontiguousarray(h))
        rs.append(np.ascontiguousarray(r))
    return tuple(hs), tuple(rs)


def build_fast(loop: Any, hooks: list[Any], k: int = 0) -> str | tuple[FastModel, FastData]:
    """``(model, data)`` of a loop at tick ``k``, or the reason its ticks cannot be compiled.

    Parameters
    ----------
    loop : Loop
        A built loop whose hooks' ``on_start`` ran, its components in the state
        of the end of tick ``k - 1``.
    hooks : list of TickHook
        Every hook of the run (the controller's, the caller's, the guard).
    k : int
        The next tick.
    """
    from hctctrl.allocation import Allocator
    from hctctrl.model._compiled_records import chain_record
    from hctctrl.model.evaluator import TermsEvaluator
    from hctctrl.sim.controller import MotionForceController
    from hctctrl.sim.environment import MovingContact
    from hctctrl.sim.estimator import StateEstimator
    from hctctrl.sim.fast_actuators import build_bank, inner_models
    from hctctrl.sim.fault_detection import CableMonitor
    from hctctrl.sim.frames import PlanarFrame
    from hctctrl.sim.hooks import DivergenceGuard
    from hctctrl.sim.plants.lightweight import LightweightPlant

    cfg, plant, bank, est, ctrl, alloc = (loop.config, loop.plant, loop.actuators,
                                          loop.estimator, loop.controller, loop.allocator)
    if type(loop.frame) is not PlanarFrame or len(loop.frame.s) != 2:
        return "the frame is not the planar one"
    if type(plant) is not LightweightPlant:
        return f"the plant is {type(plant).__name__}, not the lightweight plant"
    evs = (plant.ev, getattr(ctrl, "ev", None))
    if not all(isinstance(ev, TermsEvaluator) and ev.n_e == 2 for ev in evs):
        return "the plant's or the controller's model is not the planar compiled one"
    if not plant.compiled_rk4:
        return f"the plant's integrator is {cfg.integrator!r}, not the compiled RK4 step"
    if plant._stops.active:
        return "a joint has position limits (joint stops)"
    if plant.cables is not None:
        return "the plant's cables are catenaries (the compiled ticks' cables are straight)"
    if cfg.substeps != 1:
        return f"substeps = {cfg.substeps} (the compiled ticks step the plant once a tick)"
    if type(plant.contact) is not MovingContact or plant.contact.z_ref != loop.task.z_ref or \
            plant.contact.axis != 1:
        return "the contact is not the task's moving pad"
    built_bank = build_bank(bank, cfg.dt, plant.q)
    if isinstance(built_bank, str):
        return built_bank
    bank_model, bank_data = built_bank
    for obj, names in ((plant, ("state", "step")), (bank, ("step", "reset")),
                       (est, ("predict", "update")), (ctrl, ("step", "observe")),
                       (alloc, ("allocate",)), *((s, ("measure",)) for s in loop.sensors)):
        replaced = [n for n in names if n in getattr(obj, "__dict__", {})]
        if replaced:
            return (f"{type(obj).__name__}.{replaced[0]} is replaced on the instance (the "
                    "compiled ticks would not call it)")
    layout = _sensor_layout(loop)
    if isinstance(layout, str):
        return layout
    if type(est) is not StateEstimator or est.has_disturbance or not est.compiled:
        return "the filter is not the compiled state estimator without a disturbance state"
    if type(ctrl) is not MotionForceController or ctrl._move is not None:
        return "the controller is not the motion-force controller holding its posture"
    if type(alloc) is not Allocator or not alloc._fast:
        return "the allocator has no compiled tick (the dualnewton QP allocator has)"
    monitors = [h for h in hooks if type(h) is CableMonitor]
    for h in hooks:
        if type(h) in (CableMonitor, DivergenceGuard):
            continue
        if not hasattr(h, "next_tick"):
            return (f"the hook {type(h).__name__} runs at every tick (a hook with a "
                    "next_tick runs between the compiled ticks)")
    if len(monitors) > 1:
        return "more than one load-cell monitor"
    guard = loop.guard
    tick = alloc.compiled_tick(warm_start=True)  # its model, a copy of its data
    every, pose_std, enc_std, force_std = layout
    kf_h, kf_r = _filter_matrices(est)
    dt = cfg.dt
    act = plant._actuation
    nq, na = loop.system.n_q, loop.system.n_a
    if monitors:
        mon = monitors[0]
        cables = np.asarray(mon._cables, dtype=np.int64)
        cell = (mon.p.noise, mon.p.threshold, int(mon._ticks))
        low = np.asarray(mon._low, dtype=np.int64).copy()
        floor = np.array(mon._floor, dtype=float)
    else:
        cables, cell, low = np.zeros(0, dtype=np.int64), (0.0, 0.0, 1), np.zeros(0, np.int64)
        floor = np.zeros(0)
    pos = np.arange(nq)[loop.frame.position]
    water = plant.current_schedule is not None or bool(plant.current_params.amplitude)
    chain = plant.ev.chain_data
    # a varying current: the ticks write it into an own copy (the plant's evaluator untouched)
    current = chain.current.copy() if water else chain.current
    plant_chain = chain_record(chain._replace(current=current)) if water else plant.ev.record
    origin = np.array([start for _, start in guard.origin])
    model = FastModel(
        dt=float(dt), n_q=nq, n_a=na, n_v=loop.frame.n_v,
        plant_chain=plant_chain, ctrl_chain=ctrl.ev.record,
        thruster_wrench=act._tw, anchors=act._anchors, attach=act._attach,
        s=np.array(loop.frame.s, dtype=float), normal_axis=int(plant.contact.axis),
        pad_stiffness=float(plant.contact.p.stiffness), pad_damping=float(plant.contact.p.damping),
        pad_offset=float(plant.contact.offset),
        bank=bank_model, water=water,
        every=every, pose_std=pose_std, encoder_std=enc_std, force_std=force_std,
        kf_f=est.kf.F.copy(), kf_b=est.kf.B.copy(), kf_q=est.kf.Q.copy(), kf_h=kf_h, kf_r=kf_r,
        i_force=int(est.i_f), alloc_model=tick.model, model_every=int(ctrl.p.model_every),
        gains=ctrl.gains.copy(),
        w_inv=ctrl.w_inv.copy(), posture=ctrl.posture.copy(), kp_vec=ctrl.kp_vec.copy(),
        cables=cables, cell_noise=float(cell[0]), cell_threshold=float(cell[1]),
        cell_floor=floor, cell_ticks=cell[2], max_speed2=float(guard.max_speed2),
        max_excursion2=float(guard.max_exc2), origin=origin, n_position=len(pos),
        no_shift=np.zeros(0), no_m=np.zeros((0, 0)), no_v=np.zeros(0))
    nx, e = est.kf.x.shape[0], np.empty
    data = FastData(
        q=plant.q.copy(), qd=plant.qd.copy(), applied=bank.applied.copy(), bank=bank_data,
        current=current,
        x=est.kf.x.copy(), p=est.kf.P.copy(),
        ctrl_mm=np.array(ctrl.mm, dtype=float), ctrl_n=np.array(ctrl.nonlin, dtype=float),
        last_acc=np.array(ctrl.last_acc, dtype=float),
        counters=np.array([ctrl.ticks, alloc._fast_tick is None], dtype=np.int64),
        integral=np.array([ctrl.integral], dtype=float),
        alloc_data=tick.data, f_prev=np.array(alloc.f_prev, dtype=float),
        cell_low=low, available=np.array(alloc.available[cables], dtype=bool),
        cell_reading=np.zeros(len(cables)),
        plant_mm=e((nq, nq)), plant_n=e(nq), x_e=e(2), j_e=e((2, nq)), jd=e(2), f_e=e(2),
        force=e(1), x_new=e(nx), z=e(nx), cx_e=e(2), cj_e=e((2, nq)), cjd=e(2), qdd=e(nq),
        f_q=e(nq), fq_in=e(nq), integral_next=e(1), f_a=e(na), achieved=e(nq),
        y_before=np.array(tick.data.y), jat=plant._jat.copy(), q_new=e(nq), qd_new=e(nq))
    if plant._t0 != 0.0 or plant._steps != k or any(
            getattr(m, "_dt", dt) not in (dt, -1.0) for m in inner_models(bank)):
        return "the plant or the actuators were stepped outside the loop's ticks"
    return model, data
