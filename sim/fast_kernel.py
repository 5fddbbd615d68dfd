"""The compiled ticks of the built-in planar loop (numba), over :mod:`hctctrl.sim.fast_model`.

:func:`run_ticks` does ticks ``k0 .. k1 - 1`` of :meth:`hctctrl.sim.loop.Loop.run`
in one call, in the reference loop's order and with its kernels (the same
numbers):

1. the plant's terms at ``(q, qd)`` (:func:`hctctrl.model._compiled_planar.planar_terms`;
   a varying water current set first, the row the caller passes),
   the tip's velocity and the pad's force ``F = max(0, k p + c dp/dt)``;
2. the filter's prediction with the controller's last acceleration
   (:func:`hctctrl.sim._kalman.predict_kernel`), the sensors that are due
   (pose, encoders, force: the entries plus ``standard_normal * std`` from each
   sensor's own generator) and one Joseph update with their stacked ``H, R``
   (:func:`hctctrl.sim._kalman.update_kernel`);
3. the controller (its model refreshed every ``model_every`` ticks, then
   :func:`hctctrl.sim._compiled.motion_force_law`);
4. the allocator's compiled tick (:func:`hctctrl.allocation.tick.kernel`) on the
   allocator's model and a copy of its data (its warm start included), timed by
   the CPU's cycle counter (``alloc_time`` in cycles; the caller scales a
   chunk's to seconds by the wall clock);
5. the log row; the actuator bank (:func:`hctctrl.sim.fast_actuators.bank_step`:
   lags, thruster and winch models, the truth's gains, broken entries); the plant's
   RK4 step (J_a^T by :func:`hctctrl.model._compiled.planar_fill`, ``tau = J_a^T
   f_a - J_e^T f_e``, :func:`hctctrl.model._compiled_dynamics.rk4_step_from`);
6. the load cells (:class:`hctctrl.sim.fault_detection.CableMonitor`) and the
   divergence guard (:class:`hctctrl.sim.hooks.DivergenceGuard`).

It returns ``(ticks done, event)``. An event is what the compiled ticks do
not handle themselves: :data:`ALLOCATION` (the compiled tick did not certify
an optimum: the allocator's general path is Python; nothing of that tick is
logged), :data:`MODEL` (a cable of zero length or a mass matrix not positive
definite), :data:`DETECTION` (a load cell found a cable lost: the allocator
must be told), :data:`DIVERGED` (the guard's limits). The caller
(:mod:`hctctrl.sim.fast_loop`) then runs the reference loop.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from hctctrl.allocation.tick import kernel as _tick_kernel
from hctctrl.model._compiled import planar_fill
from hctctrl.model._compiled_dynamics import rk4_step_from
from hctctrl.model._compiled_planar import planar_terms
from hctctrl.sim._compiled import motion_force_law
from hctctrl.sim._kalman import predict_kernel, update_kernel
from hctctrl.sim.fast_actuators import bank_step
from hctctrl.sim.fast_model import ENCODERS, FORCE, POSE

#: The allocator's compiled tick, a module global: numba compiles it in (and caches).
TICK = _tick_kernel()

#: Events returned by :func:`run_ticks` (0: the ticks asked for were done).
NONE, ALLOCATION, MODEL, DETECTION, DIVERGED, HOOK = 0, 1, 2, 3, 4, 5


@intrinsic
def _cycles(typingctx):  # pragma: no cover - numba hook
    """The CPU's cycle counter (``llvm.readcyclecounter``): a clock numba can cache."""
    def codegen(context, builder, signature, args):
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.IntType(64), []),
                                            "llvm.readcyclecounter")
        return builder.call(fn, [])

    return types.uint64(), codegen


@nb.njit(cache=True, nogil=True)
def cycles():  # pragma: no cover - compiled
    """The cycle counter now (:func:`run_ticks` writes ``alloc_time`` in these units)."""
    return _cycles()  # type: ignore[call-arg]  # a numba intrinsic


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _sense_and_control(m, d, r, w, k, rng_pose, rng_encoders, rng_force):  # pragma: no cover
    """Steps 1-3 of tick ``k``: the plant's terms and pad, the filter, the controller's f_q.

    ``w``: the tick's water current (used when ``m.water``). Writes the tick's plant
    terms (``d.plant_mm``, ``d.plant_n``, ``d.x_e``, ``d.j_e``,
    ``d.f_e``, ``d.force``), the filter's ``x`` and ``P``, and the controller's
    ``d.f_q``, ``d.qdd`` and ``d.integral_next``.
    """
    nq, nv = m.n_q, m.n_v
    q, qd = d.q, d.qd
    axis = m.normal_axis
    s0, s1 = m.s[0], m.s[1]
    # (1) the plant's state: its terms, the tip's velocity, the pad's force
    if m.water:  # the tick's current, in the plant chain's own copy
        cur = m.plant_chain.current
        cur[0] = w[0]
        cur[1] = w[1]
    planar_terms(m.plant_chain, q, qd, True, d.plant_mm, d.plant_n, d.x_e, d.j_e, d.jd)
    v_e = d.j_e @ qd
    pen = r[0, axis] + m.pad_offset - d.x_e[axis]
    rate = r[1, axis] - v_e[axis]
    force = max(0.0, m.pad_stiffness * pen + m.pad_damping * rate)
    d.f_e[0] = force * s0
    d.f_e[1] = force * s1
    along = d.f_e[0] * s0 + d.f_e[1] * s1
    d.force[0] = along
    # (2) the filter: predict, the due samples, one update
    x_new, z = d.x_new, d.z
    predict_kernel(d.x, d.p, m.kf_f, m.kf_b, d.last_acc, m.no_shift, 0.0, m.kf_q, x_new)
    d.x[:] = x_new
    mask, nz = 0, 0
    if k % m.every[POSE] == 0:
        noise = rng_pose.standard_normal(nv) * m.pose_std
        for i in range(nv):
            z[nz + i] = q[i] + noise[i]
        nz += nv
        mask |= 1 << POSE
    if k % m.every[ENCODERS] == 0:
        noise = rng_encoders.standard_normal(nq - nv) * m.encoder_std
        for i in range(nq - nv):
            z[nz + i] = q[nv + i] + noise[i]
        nz += nq - nv
        mask |= 1 << ENCODERS
    if k % m.every[FORCE] == 0:
        noise = rng_force.standard_normal(1) * m.force_std
        z[nz] = along + noise[0]
        nz += 1
        mask |= 1 << FORCE
    if mask:
        update_kernel(d.x, d.p, z[:nz], m.kf_h[mask], m.kf_r[mask], x_new, -1)
        d.x[:] = x_new
    q_est, qd_est = d.x[:nq], d.x[nq: 2 * nq]
    f_est = d.x[m.i_force]
    # (3) the controller
    if d.counters[0] % m.model_every == 0:
        planar_terms(m.ctrl_chain, q_est, qd_est, True, d.ctrl_mm, d.ctrl_n, d.cx_e, d.cj_e,
                     d.cjd)
    else:
        planar_terms(m.ctrl_chain, q_est, qd_est, False, m.no_m, m.no_v, d.cx_e, d.cj_e, d.cjd)
    d.counters[0] += 1
    d.integral_next[0] = motion_force_law(q_est, qd_est, f_est, r, d.ctrl_mm, d.ctrl_n, d.cx_e,
                                          d.cj_e, d.cjd, m.gains, m.dt, m.w_inv, m.posture,
                                          m.kp_vec, d.integral[0], d.qdd, d.f_q)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _act(m, d, log, r, k, status, feasible, rng_cells, guard):  # pragma: no cover - compiled
    """Steps 5-6 of tick ``k`` once ``d.f_a`` and ``d.achieved`` hold its allocation.

    Returns the event (:data:`NONE` when the tick completed); ``guard`` False
    leaves the divergence guard to the caller (a Python hook runs before it).
    """
    nq = m.n_q
    q, qd = d.q, d.qd
    nqv = d.x[:nq]
    log.t[k] = k * m.dt
    log.q[k] = q
    log.qd[k] = qd
    log.q_est[k] = nqv
    log.qd_est[k] = d.x[nq: 2 * nq]
    log.x_e[k] = d.x_e
    log.x_ref[k] = r[0]
    log.force[k] = d.force[0]
    log.force_est[k] = d.x[m.i_force]
    log.f_q_desired[k] = d.f_q
    log.f_q_achieved[k] = d.achieved
    log.f_a_command[k] = d.f_a
    log.f_a_applied[k] = d.applied
    log.status[k] = status
    log.feasible[k] = feasible
    ap, f_a = d.applied, d.f_a
    bank_step(m.bank, d.bank, f_a, q, qd, ap)  # the actuator models, then gains, broken ones
    if planar_fill(q, m.thruster_wrench, m.anchors, m.attach, d.jat) != -1:
        return MODEL
    tau = np.dot(d.jat, ap)
    tau -= d.j_e.T @ d.f_e  # tau = J_a^T f_a - J_e^T f_e
    if not rk4_step_from(m.plant_chain, q, qd, tau, m.dt, d.plant_mm, d.plant_n, d.q_new,
                         d.qd_new):
        return MODEL
    d.q[:] = d.q_new
    d.qd[:] = d.qd_new
    # (6) the load cells, then the divergence guard
    n_c = m.cables.shape[0]
    if n_c:
        noise = rng_cells.standard_normal(n_c)
        found = False
        for j in range(n_c):
            c = m.cables[j]
            reading = ap[c] + m.cell_noise * noise[j]
            d.cell_reading[j] = reading
            if reading < m.cell_threshold and f_a[c] > m.cell_floor[j] and d.available[j]:
                d.cell_low[j] += 1
            else:
                d.cell_low[j] = 0
            if d.cell_low[j] >= m.cell_ticks:
                found = True
        if found:
            return DETECTION
    if not guard:
        return NONE
    speed2 = np.dot(d.qd, d.qd)
    moved2 = 0.0
    for i in range(m.n_position):
        dd = d.q[i] - m.origin[i]
        moved2 += dd * dd
    if not np.isfinite(speed2 + moved2 + np.dot(d.q, d.q)) or speed2 > m.max_speed2 or \
            moved2 > m.max_excursion2:
        return DIVERGED
    return NONE


@nb.njit(cache=True, nogil=True, error_model="numpy")
def finish_tick(model, data, log, r, k, status, feasible, rng_cells,
                guard):  # pragma: no cover - compiled
    """Steps 5-6 of tick ``k`` after the caller allocated it (``data.f_a``, ``data.achieved``).

    Parameters
    ----------
    model : FastModel
        The run's constants.
    data : FastData
        The state; ``f_a`` and ``achieved`` hold the tick's allocation.
    log : FastLog
        The log channels.
    r : numpy.ndarray
        (3, 2) the task reference at ``k dt``.
    k : int
        The tick.
    status : int
        The allocation's status code (the log's ``status``).
    feasible : bool
        Whether the allocation produces f_q.
    rng_cells : numpy.random.Generator
        The load cells' generator.
    guard : bool
        Run the divergence guard (False: the caller runs it after its hooks).
    """
    return _act(model, data, log, r, k, status, feasible, rng_cells, guard)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def run_ticks(model, data, log, ref, water, k0, k1, k_hook, rng_pose, rng_encoders, rng_force,
              rng_cells):  # pragma: no cover - compiled
    """Ticks ``k0 .. k1 - 1`` (module notes); ``(ticks done, event)``.

    Parameters
    ----------
    model : FastModel
        The run's constants.
    data : FastData
        The state, updated in place.
    log : FastLog
        The log channels; row ``k`` written at tick ``k``.
    ref : numpy.ndarray
        (k1 - k0, 3, 2) the task reference at ``k dt``.
    water : numpy.ndarray
        (k1 - k0, 2) the plant's water current at each tick
        (:func:`hctctrl.sim.fast_model.water_rows`; read when ``model.water``).
    k0, k1 : int
        First tick and one past the last.
    k_hook : int
        A tick after which a Python hook runs (:data:`HOOK` returned after its
        load cells, the guard left to the caller); -1 for none.
    rng_pose, rng_encoders, rng_force, rng_cells : numpy.random.Generator
        The sensors' and the load cells' generators.
    """
    m, d = model, data
    nq = m.n_q
    for k in range(k0, k1):
        r = ref[k - k0]
        _sense_and_control(m, d, r, water[k - k0] if m.water else ref[0, 0], k, rng_pose,
                           rng_encoders, rng_force)
        if d.counters[1]:  # the allocator's compiled tick is not bound: its general path
            return k - k0, ALLOCATION
        # (4) the allocator's compiled tick, on its model and a copy of its data
        d.fq_in[:] = d.f_q
        y = d.alloc_data.y
        d.y_before[:] = y  # the warm start Allocator.allocate would start this tick from
        c0 = _cycles()  # type: ignore[call-arg, var-annotated]  # a numba intrinsic
        code, _ = TICK(m.alloc_model, d.alloc_data, d.x[:nq], d.fq_in, d.f_prev, d.f_a,
                       d.achieved)
        c1 = _cycles()
        if code != 0:
            y[:] = d.y_before
            return k - k0, ALLOCATION
        log.alloc_time[k] = float(c1 - c0)  # [cycles]: the caller scales them to seconds
        d.f_prev[:] = d.f_a
        d.integral[0] = d.integral_next[0]  # observe(): the allocation is feasible
        d.last_acc[:] = d.qdd
        event = _act(m, d, log, r, k, 0, True, rng_cells, k != k_hook)
        if event != NONE:
            return k - k0 + 1, event
        if k == k_hook:
            return k - k0 + 1, HOOK
    return k1 - k0, NONE
