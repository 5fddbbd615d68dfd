"""The compiled ticks of the built-in planar loop (numba), over :mod:`hctctrl.sim.fast_model`.

:func:`run_ticks` does ticks ``k0 .. k1 - 1`` of :meth:`hctctrl.sim.loop.Loop.run`
in one call, in the reference loop's order and with its kernels (the same
numbers):

1. the plant's terms at ``(q, qd)`` (:func:`hctctrl.model._compiled.planar_terms`),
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
5. the log row; the lags ``f += alpha (command - f)`` clipped; the plant's
   RK4 step (J_a^T by :func:`hctctrl.model._compiled.planar_fill`, ``tau = J_a^T
   f_a - J_e^T f_e``, :func:`hctctrl.model._compiled.rk4_step_from`);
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
from hctctrl.model._compiled import planar_fill, planar_terms, rk4_step_from
from hctctrl.sim._compiled import motion_force_law
from hctctrl.sim._kalman import predict_kernel, update_kernel
from hctctrl.sim.fast_model import ENCODERS, FORCE, POSE

#: The allocator's compiled tick, a module global: numba compiles it in (and caches).
TICK = _tick_kernel()

#: Events returned by :func:`run_ticks` (0: the ticks asked for were done).
NONE, ALLOCATION, MODEL, DETECTION, DIVERGED = 0, 1, 2, 3, 4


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
def run_ticks(model, data, log, ref, k0, k1, rng_pose, rng_encoders, rng_force,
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
    k0, k1 : int
        First tick and one past the last.
    rng_pose, rng_encoders, rng_force, rng_cells : numpy.random.Generator
        The sensors' and the load cells' generators.
    """
    m, d = model, data
    nq, na, nv = m.n_q, m.n_a, m.n_v
    nx = d.x.shape[0]
    dt = m.dt
    axis = m.normal_axis
    s0, s1 = m.s[0], m.s[1]
    n_c = m.cables.shape[0]
    # per-tick buffers (the reference allocates them per tick; the values are the same)
    pmm, pn = np.empty((nq, nq)), np.empty(nq)
    x_e, j_e, jd = np.empty(2), np.empty((2, nq)), np.empty(2)
    f_e = np.empty(2)
    x_new = np.empty(nx)
    z = np.empty(nx)
    cx_e, cj_e, cjd = np.empty(2), np.empty((2, nq)), np.empty(2)
    no_m, no_v = np.zeros((0, 0)), np.zeros(0)
    no_shift = np.zeros(0)
    qdd, f_q, fq_in = np.empty(nq), np.empty(nq), np.empty(nq)
    f_a, achieved = np.empty(na), np.empty(nq)
    jat = m.jat0.copy()  # J_a^T with its constant entries (the plant's fill_constant)
    q_new, qd_new = np.empty(nq), np.empty(nq)
    for k in range(k0, k1):
        t = k * dt
        r = ref[k - k0]
        q, qd = d.q, d.qd
        # (1) the plant's state: its terms, the tip's velocity, the pad's force
        planar_terms(m.plant_chain, q, qd, True, pmm, pn, x_e, j_e, jd)
        v_e = j_e @ qd
        pen = r[0, axis] + m.pad_offset - x_e[axis]
        rate = r[1, axis] - v_e[axis]
        force = max(0.0, m.pad_stiffness * pen + m.pad_damping * rate)
        f_e[0] = force * s0
        f_e[1] = force * s1
        along = f_e[0] * s0 + f_e[1] * s1
        # (2) the filter: predict, the due samples, one update
        predict_kernel(d.x, d.p, m.kf_f, m.kf_b, d.last_acc, no_shift, 0.0, m.kf_q, x_new)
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
            planar_terms(m.ctrl_chain, q_est, qd_est, True, d.ctrl_mm, d.ctrl_n, cx_e, cj_e, cjd)
        else:
            planar_terms(m.ctrl_chain, q_est, qd_est, False, no_m, no_v, cx_e, cj_e, cjd)
        d.counters[0] += 1
        integral = motion_force_law(q_est, qd_est, f_est, r, d.ctrl_mm, d.ctrl_n, cx_e, cj_e,
                                    cjd, m.gains, dt, m.w_inv, m.posture, m.kp_vec,
                                    d.integral[0], qdd, f_q)
        # (4) the allocator's compiled tick, on its model and a copy of its data
        fq_in[:] = f_q
        c0 = _cycles()  # type: ignore[call-arg, var-annotated]  # a numba intrinsic
        code, _ = TICK(m.alloc_model, d.alloc_data, q_est, fq_in, d.f_prev, f_a, achieved)
        c1 = _cycles()
        log.alloc_time[k] = float(c1 - c0)  # [cycles]: the caller scales them to seconds
        if code != 0:
            return k - k0, ALLOCATION
        d.f_prev[:] = f_a
        d.integral[0] = integral  # observe(): the allocation is feasible
        d.last_acc[:] = qdd
        # (5) the log row, the lags, the plant step
        log.t[k] = t
        log.q[k] = q
        log.qd[k] = qd
        log.q_est[k] = q_est
        log.qd_est[k] = qd_est
        log.x_e[k] = x_e
        log.x_ref[k] = r[0]
        log.force[k] = along
        log.force_est[k] = f_est
        log.f_q_desired[k] = f_q
        log.f_q_achieved[k] = achieved
        log.f_a_command[k] = f_a
        log.f_a_applied[k] = d.applied
        log.status[k] = 0
        log.feasible[k] = True
        ap = d.applied
        for i in range(na):  # f += alpha (command - f), within the limits
            v = ap[i] + m.lag_alpha[i] * (f_a[i] - ap[i])
            if v < m.lag_lower[i]:
                v = m.lag_lower[i]
            elif v > m.lag_upper[i]:
                v = m.lag_upper[i]
            ap[i] = v
        if planar_fill(q, m.thruster_wrench, m.anchors, m.attach, jat) != -1:
            return k - k0 + 1, MODEL
        tau = np.dot(jat, ap)
        tau -= j_e.T @ f_e  # tau = J_a^T f_a - J_e^T f_e
        if not rk4_step_from(m.plant_chain, q, qd, tau, dt, pmm, pn, q_new, qd_new):
            return k - k0 + 1, MODEL
        d.q[:] = q_new
        d.qd[:] = qd_new
        # (6) the load cells, then the divergence guard
        if n_c:
            noise = rng_cells.standard_normal(n_c)
            found = False
            for j in range(n_c):
                c = m.cables[j]
                reading = ap[c] + m.cell_noise * noise[j]
                if reading < m.cell_threshold and f_a[c] > m.cell_threshold and d.available[j]:
                    d.cell_low[j] += 1
                else:
                    d.cell_low[j] = 0
                if d.cell_low[j] >= m.cell_ticks:
                    found = True
            if found:
                return k - k0 + 1, DETECTION
        speed2 = np.dot(d.qd, d.qd)
        moved2 = 0.0
        for i in range(m.n_position):
            dd = d.q[i] - m.origin[i]
            moved2 += dd * dd
        if not np.isfinite(speed2 + moved2 + np.dot(d.q, d.q)) or speed2 > m.max_speed2 or \
                moved2 > m.max_excursion2:
            return k - k0 + 1, DIVERGED
    return k1 - k0, NONE
