"""Compiled (numba) steps of the thruster and winch models (imported lazily)."""

from __future__ import annotations

import math

import numba as nb


@nb.njit(cache=True, nogil=True, error_model="numpy")
def thruster_step(cmd, dt, lower, upper, k_fwd, k_rev, dead, slew, alpha, gain,
                  u_slew, speed, out):  # pragma: no cover - compiled
    """One step of every thruster (sim.actuators.thruster), in place; ``out`` the thrust [N]."""
    for i in range(cmd.shape[0]):
        t_d = min(max(cmd[i], lower[i]), upper[i])
        # the driver inverts the nominal map T = K n|n| (forward K_f, reverse K_r)
        u = math.sqrt(t_d / k_fwd[i]) if t_d >= 0.0 else -math.sqrt(-t_d / k_rev[i])
        if abs(u) < dead:  # ESC dead band: the motor does not turn
            u = 0.0
        step = slew * dt  # slew-rate limit of the speed command
        du = min(max(u - u_slew[i], -step), step)
        u_slew[i] += du
        speed[i] += alpha * (u_slew[i] - speed[i])  # motor and propeller lag
        n = speed[i]
        out[i] = gain[i] * (k_fwd[i] * n * abs(n) if n >= 0.0 else k_rev[i] * n * abs(n))


@nb.njit(cache=True, nogil=True, error_model="numpy")
def winch_step(cmd, dt, substeps, length, length_rate, upper, ea, radius, inertia, friction,
               kp, ki, kd, torque_max, free, omega, integ, tension, out):  # pragma: no cover
    """``substeps`` semi-implicit Euler steps of every winch (sim.actuators.winch), in place.

    ``length``/``length_rate``: geometric cable length [m] and its rate at the
    start of the step; ``free`` the unstretched length paid out [m], ``omega``
    the drum rate [rad/s] (positive pays out), ``integ`` the tension loop's
    integral [N s], ``tension`` the last tension [N]. ``out``: tension [N].
    """
    h = dt / substeps
    for j in range(cmd.shape[0]):
        t_cmd = min(max(cmd[j], 0.0), upper[j])
        for s in range(substeps):
            geo = length[j] + length_rate[j] * (s * h)
            stretch = geo - free[j]
            k = ea[j] / max(free[j], 1e-3)
            t_now = k * stretch if stretch > 0.0 else 0.0
            e = t_cmd - t_now
            de = (tension[j] - t_now) / h  # -dT/dt (T_cmd held over the step)
            integ[j] += e * h
            torque = radius[j] * (t_cmd + kp[j] * e + ki[j] * integ[j] + kd[j] * de)
            if abs(torque) > torque_max[j]:  # saturated: clamp, and stop integrating
                torque = math.copysign(torque_max[j], torque)
                integ[j] -= e * h
            acc = (radius[j] * t_now - torque - friction[j] * omega[j]) / inertia[j]
            omega[j] += h * acc
            free[j] += h * radius[j] * omega[j]
            tension[j] = t_now
        stretch = length[j] + length_rate[j] * dt - free[j]
        k = ea[j] / max(free[j], 1e-3)
        tension[j] = k * stretch if stretch > 0.0 else 0.0
        out[j] = tension[j]
