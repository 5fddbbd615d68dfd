"""Compiled (numba) steps of the thruster and winch models (imported lazily)."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

#: One thruster's constants, a record of
#: :attr:`hctctrl.sim.actuators.thruster.ThrusterModel.model` (built once): the allowed
#: thrust [N], the nominal map's forward and reverse gains K_f, K_r [N], the ESC dead
#: band [-], the slew limit [1/s], the true gain [-].
THRUSTER_MODEL = np.dtype([("lower", "f8"), ("upper", "f8"), ("k_fwd", "f8"), ("k_rev", "f8"),
                           ("dead_band", "f8"), ("slew", "f8"), ("gain", "f8")])
#: What a thruster step writes, a record of
#: :attr:`hctctrl.sim.actuators.thruster.ThrusterModel.data`: the slew-limited speed
#: command and the propeller speed [-], and the lag's ``alpha = 1 - exp(-dt / tau)`` for
#: the step's ``dt`` (set by the model when ``dt`` changes).
THRUSTER_DATA = np.dtype([("u_slew", "f8"), ("speed", "f8"), ("alpha", "f8")])


@nb.njit(cache=True, nogil=True, error_model="numpy")
def thruster_step(model, data, cmd, dt, out):  # pragma: no cover - compiled
    """One step of every thruster (:mod:`hctctrl.sim.actuators.thruster`), in place; ``out`` [N].

    ``model``: one :data:`THRUSTER_MODEL` record per thruster (read); ``data``: one
    :data:`THRUSTER_DATA` record per thruster (written, ``alpha`` read).
    """
    for i in range(cmd.shape[0]):
        m, d = model[i], data[i]
        t_d = min(max(cmd[i], m.lower), m.upper)
        # the driver inverts the nominal map T = K n|n| (forward K_f, reverse K_r)
        u = math.sqrt(t_d / m.k_fwd) if t_d >= 0.0 else -math.sqrt(-t_d / m.k_rev)
        if abs(u) < m.dead_band:  # ESC dead band: the motor does not turn
            u = 0.0
        step = m.slew * dt  # slew-rate limit of the speed command
        du = min(max(u - d.u_slew, -step), step)
        d.u_slew += du
        d.speed += d.alpha * (d.u_slew - d.speed)  # motor and propeller lag
        n = d.speed
        out[i] = m.gain * (m.k_fwd * n * abs(n) if n >= 0.0 else m.k_rev * n * abs(n))


#: One cable's winch constants, a record of
#: :attr:`hctctrl.sim.actuators.winch.WinchModel.model` (built once from the description):
#: tension limit [N], axial stiffness EA [N], drum radius [m], inertia [kg m^2], viscous
#: friction [N m s], tension-loop gains K_p, K_i [1/s], K_d [s], motor torque limit [N m],
#: the winch exit A_j in the world and the attachment B_j in the vehicle frame (x, z) [m].
WINCH_MODEL = np.dtype([("upper", "f8"), ("ea", "f8"), ("radius", "f8"), ("inertia", "f8"),
                        ("friction", "f8"), ("kp", "f8"), ("ki", "f8"), ("kd", "f8"),
                        ("torque_max", "f8"), ("anchor", "f8", (2,)), ("attach", "f8", (2,))])
#: What a winch step writes, per cable (a record of
#: :attr:`~hctctrl.sim.actuators.winch.WinchModel.data`): the unstretched length paid out
#: [m], the drum rate [rad/s] (positive pays out), the tension loop's integral [N s], the
#: last tension [N], and the geometric length [m] and its rate [m/s] at the step's start.
WINCH_DATA = np.dtype([("free", "f8"), ("omega", "f8"), ("integ", "f8"), ("tension", "f8"),
                       ("length", "f8"), ("rate", "f8")])


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _cable_length(q, qd, c, s, anchor, attach):  # pragma: no cover - compiled
    """Length [m] and rate [m/s] of one planar cable (``c, s``: cos and sin of ``q[2]``)."""
    bx, bz = attach[0], attach[1]
    px = q[0] + c * bx + s * bz
    pz = q[1] - s * bx + c * bz
    vx = qd[0] + qd[2] * (-s * bx + c * bz)
    vz = qd[1] + qd[2] * (-c * bx - s * bz)
    dx, dz = anchor[0] - px, anchor[1] - pz
    length = math.sqrt(dx * dx + dz * dz)
    return length, -(dx * vx + dz * vz) / length


@nb.njit(cache=True, nogil=True, error_model="numpy")
def cable_lengths(q, qd, anchor, attach, length, rate):  # pragma: no cover - compiled
    """Geometric lengths [m] and rates [m/s] of planar cables, in place.

    Vehicle pose ``q[:3] = (x, z, theta)``; attachment ``b`` (n, 2) in the body
    frame, world point ``p + R b`` with ``R = [[c, s], [-s, c]]``; anchors (n, 2).
    """
    c, s = math.cos(q[2]), math.sin(q[2])
    for j in range(anchor.shape[0]):
        length[j], rate[j] = _cable_length(q, qd, c, s, anchor[j], attach[j])


@nb.njit(cache=True, nogil=True, error_model="numpy")
def winch_tick(model, data, q, qd, cmd, dt, substeps, out):  # pragma: no cover - compiled
    """One control tick of every winch (``sim/actuators/winch.py``), in place; ``out`` [N].

    The geometric length and its rate at ``(q, qd)`` (:func:`cable_lengths`), then
    ``substeps`` semi-implicit Euler steps over ``dt``, the length linear in time.
    ``model``: one :data:`WINCH_MODEL` record per cable (read); ``data``: one
    :data:`WINCH_DATA` record per cable (written).
    """
    c, s = math.cos(q[2]), math.sin(q[2])
    h = dt / substeps
    for j in range(cmd.shape[0]):
        m, d = model[j], data[j]
        d.length, d.rate = _cable_length(q, qd, c, s, m.anchor, m.attach)
        t_cmd = min(max(cmd[j], 0.0), m.upper)
        for k in range(substeps):
            geo = d.length + d.rate * (k * h)
            stretch = geo - d.free
            stiff = m.ea / max(d.free, 1e-3)
            t_now = stiff * stretch if stretch > 0.0 else 0.0
            e = t_cmd - t_now
            de = (d.tension - t_now) / h  # -dT/dt (T_cmd held over the step)
            d.integ += e * h
            torque = m.radius * (t_cmd + m.kp * e + m.ki * d.integ + m.kd * de)
            if abs(torque) > m.torque_max:  # saturated: clamp, and stop integrating
                torque = math.copysign(m.torque_max, torque)
                d.integ -= e * h
            acc = (m.radius * t_now - torque - m.friction * d.omega) / m.inertia
            d.omega += h * acc
            d.free += h * m.radius * d.omega
            d.tension = t_now
        stretch = d.length + d.rate * dt - d.free
        stiff = m.ea / max(d.free, 1e-3)
        d.tension = stiff * stretch if stretch > 0.0 else 0.0
        out[j] = d.tension
