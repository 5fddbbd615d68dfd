"""The MuJoCo plant: the loop closed on an engine nobody here wrote (``[mujoco]`` extra).

The system becomes an MJCF model (:func:`hctctrl.sim.mjcf.to_mjcf`): the same rigid
bodies and buoyancy as hctctrl's model, with MuJoCo's own fluid model
(``fluid=True``, the default of the plant: ellipsoid drag and lift, the
current as ``wind``) instead of hctctrl's added mass and drag, and a real
contact: the tip's sphere presses a plate on a spring (:class:`hctctrl.sim.mjcf.Pad`)
whose rest point follows the task reference like
:class:`hctctrl.sim.environment.MovingContact`. The applied actuator forces go to
``ctrl``; the model's limits are the physical ones (``limits="physical"``: a
cable pulls between 0 and its maximum, so a slack or broken cable pulls 0 N;
thrusters and joint motors are not clipped, their models upstream saturate
them, a thruster's true gain included).

:class:`MujocoModel` holds the compiled model and the conversions between
hctctrl's ``(q, qd)`` (z down, roll-pitch-yaw rates) and MuJoCo's ``(qpos,
qvel)`` (z up; a free joint's quaternion, world linear and body angular
velocity), for the plant and the cross-check tests.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from hctctrl.exceptions import ConfigurationError, SimulationError, SolverNotAvailable
from hctctrl.model.rotations import euler_rate_matrix
from hctctrl.model.system import HCTSystem
from hctctrl.sim.environment import CurrentParams, MovingContact, current_at
from hctctrl.sim.frames import PLANAR, TaskFrame
from hctctrl.sim.mjcf import FLIP, TIP_RADIUS, Pad, qpos_of, to_mjcf, to_world
from hctctrl.sim.plants.base import PlantState

#: MuJoCo integrator of each :data:`hctctrl.sim.integrator.INTEGRATORS` key (fluid forces want
#: MuJoCo's implicit-in-velocity scheme).
MUJOCO_INTEGRATOR = {"semi_implicit_euler": "implicitfast", "rk4": "RK4"}


def import_mujoco() -> Any:
    """The ``mujoco`` module, or :class:`SolverNotAvailable` saying how to install it."""
    try:
        import mujoco
    except ImportError as exc:
        raise SolverNotAvailable(
            "MuJoCo is not installed: pip install -e \".[mujoco]\" (the mujoco extra; or "
            f"pip install mujoco) ({exc})") from exc
    return mujoco


def rpy_of(r: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw [rad] of ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

    Parameters
    ----------
    r : np.ndarray
        Rotation matrix (3, 3).
    """
    return np.array([np.arctan2(r[2, 1], r[2, 2]), -np.arcsin(np.clip(r[2, 0], -1.0, 1.0)),
                     np.arctan2(r[1, 0], r[0, 0])])


class MujocoModel:
    """A compiled MuJoCo model of ``system`` and the state conversions.

    Parameters
    ----------
    system : HCTSystem
        Planar or spatial.
    fluid : bool
        MuJoCo's fluid model on (see :func:`hctctrl.sim.mjcf.to_mjcf`).
    pad : Pad, optional
        The force task's pad.
    timestep : float
        Step [s].
    integrator : str
        MuJoCo's integrator name.
    limits : str
        The actuators' ``ctrlrange`` (:func:`hctctrl.sim.mjcf.to_mjcf`): ``"command"``
        here (the cross-checks compare with the allocator's bounds), ``"physical"``
        in the plant.
    """

    def __init__(self, system: HCTSystem, *, fluid: bool = False, pad: Pad | None = None,
                 timestep: float = 1e-3, integrator: str = "Euler",
                 limits: str = "command") -> None:
        self.mj = import_mujoco()
        self.system = system
        self.xml = to_mjcf(system, fluid=fluid, pad=pad, timestep=timestep,
                           integrator=integrator, limits=limits)
        self.model = self.mj.MjModel.from_xml_string(self.xml)
        self.data = self.mj.MjData(self.model)
        self.planar = system.planar
        self.n_q = system.n_q
        self.nq_robot = system.n_q if self.planar else system.n_q + 1
        self.nv_robot = system.n_q
        self.tip_site = self.model.site("tip").id
        self.tip_geom = self.model.geom("tip").id
        self.pad_geom = self.model.geom("pad").id if pad is not None else -1
        self.pad_dof = int(self.model.jnt_dofadr[self.model.joint("pad_z").id]) \
            if pad is not None else -1
        self._no_force = np.zeros(system.n_e)
        self._no_force.setflags(write=False)
        # views into mjData's arrays, made once (mj_resetData keeps the buffers): the
        # per-step read-out then indexes them instead of building wrappers each time
        d = self.data
        self._qpos_robot = d.qpos[: self.nq_robot]
        self._qvel_robot = d.qvel[: self.nv_robot]
        self._tip_xpos = d.site_xpos[self.tip_site]
        self._qfrc_constraint = d.qfrc_constraint
        self._vel6 = np.empty(6)  # mj_objectVelocity's output
        self._site_type = int(self.mj.mjtObj.mjOBJ_SITE)
        self._object_velocity = self.mj.mj_objectVelocity

    # ------------------------------------------------------------ conversions
    def velocity_map(self, q: np.ndarray) -> np.ndarray:
        """``G`` (n_q, n_q) with ``qvel = G qd`` (identity for planar systems).

        Parameters
        ----------
        q : np.ndarray
            Configuration (n_q,) [m, rad].
        """
        g = np.eye(self.n_q)
        if not self.planar:
            g[:3, :3] = FLIP
            g[3:6, 3:6] = FLIP @ euler_rate_matrix(q[3], q[4])
        return g

    def set_state(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Write hctctrl's ``(q, qd)`` into the robot's ``qpos, qvel``.

        Parameters
        ----------
        q : np.ndarray
            Configuration (n_q,) [m, rad].
        qd : np.ndarray
            Generalized velocity (n_q,) [m/s, rad/s].
        """
        d = self.data
        d.qpos[: self.nq_robot] = qpos_of(self.system, q)
        d.qvel[: self.nv_robot] = self.velocity_map(q) @ qd

    def get_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The ``(q, qd)`` of hctctrl from the robot's ``qpos, qvel``."""
        if self.planar:  # qpos = q, qvel = qd
            return self._qpos_robot.copy(), self._qvel_robot.copy()
        qp, qv = self.data.qpos, self.data.qvel
        rot = np.empty(9)
        self.mj.mju_quat2Mat(rot, qp[3:7])
        r = FLIP @ rot.reshape(3, 3) @ FLIP
        q = np.concatenate([FLIP @ qp[:3], rpy_of(r), qp[7 : self.nq_robot]])
        qd = np.linalg.solve(self.velocity_map(q), qv[: self.nv_robot])
        return q, qd

    def generalized_force(self, f_mj: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The generalized force of hctctrl, ``G^T f_mj`` of a MuJoCo one (same power).

        Parameters
        ----------
        f_mj : np.ndarray
            Forces in MuJoCo's generalized coordinates (nv,).
        q : np.ndarray
            Configuration (n_q,) [m, rad].
        """
        return self.velocity_map(q).T @ f_mj[: self.nv_robot]

    def tip(self) -> tuple[np.ndarray, np.ndarray]:
        """Tip position [m] and velocity [m/s] in hctctrl's world (n_e,) each."""
        res, xp = self._vel6, self._tip_xpos
        self._object_velocity(self.model, self.data, self._site_type, self.tip_site, res, 0)
        if self.planar:  # (x, z) of FLIP p = (p_x, -p_y, -p_z)
            return np.array((xp[0], -xp[2])), np.array((res[3], -res[5]))
        return FLIP @ xp, FLIP @ res[3:]

    def contact_force(self) -> np.ndarray:
        """World force the tip applies to the pad, hctctrl's frame (n_e,) [N].

        The generalized constraint force MuJoCo applies to the pad's slide
        joint: the tip is the only thing that touches the plate and the
        frictionless contact of a sphere on the plate's face is vertical, so it
        is the contact force (``contact_force_from_contacts`` sums
        ``mj_contactForce`` instead; a test checks that they agree).
        """
        if self.pad_dof < 0 or self.data.ncon == 0:
            return self._no_force
        out = np.zeros(self.system.n_e)
        out[-1] = self._qfrc_constraint[self.pad_dof]  # along the slide, hctctrl's +z
        return out

    def contact_force_from_contacts(self) -> np.ndarray:
        """The same force summed over MuJoCo's tip-pad contacts (``mj_contactForce``)."""
        m, d = self.model, self.data
        total = np.zeros(3)
        f6 = np.empty(6)
        for i in range(d.ncon):
            c = d.contact[i]
            if {int(c.geom1), int(c.geom2)} != {self.tip_geom, self.pad_geom}:
                continue
            self.mj.mj_contactForce(m, d, i, f6)
            # f6 is in the contact frame (rows of frame): the force geom1 exerts on geom2
            f_w = c.frame.reshape(3, 3).T @ f6[:3]
            total += f_w if c.geom1 == self.tip_geom else -f_w
        f = FLIP @ total
        return f[[0, 2]] if self.planar else f


class MujocoPlant:
    """The force task's plant on MuJoCo (implements :class:`hctctrl.sim.plants.base.Plant`).

    Parameters
    ----------
    system : HCTSystem
        The plant's system, planar or spatial (its bodies, buoyancy and actuators).
    contact : MovingContact
        The pad the tip presses (stiffness, damping, reference motion).
    current : CurrentParams
        Optional slow variation of the description's sea current (``wind``).
    integrator : str
        A key of :data:`MUJOCO_INTEGRATOR`.
    frame : TaskFrame
        Task direction of the contact force.
    fluid : bool
        MuJoCo's fluid model on (default) or off (rigid bodies and buoyancy only).
    dt : float
        MuJoCo's timestep [s] (a step of another length sets it).
    current_schedule : callable, optional
        ``t -> (x, z)`` water current [m/s] (e.g. :meth:`hctctrl.sim.truth.SlowCurrent.at`,
        the perturbed truth's slowly varying current, as the lightweight plant
        takes it); replaces ``current``'s variation (with ``fluid``).
    """

    name = "mujoco"

    def __init__(self, system: HCTSystem, contact: MovingContact, current: CurrentParams,
                 integrator: str = "semi_implicit_euler", frame: TaskFrame = PLANAR,
                 fluid: bool = True, dt: float = 1e-3,
                 current_schedule: Callable[[float], tuple[float, ...]] | None = None
                 ) -> None:
        if integrator not in MUJOCO_INTEGRATOR:
            raise ConfigurationError(f"integrator = {integrator!r} is unknown; use "
                                  f"{sorted(MUJOCO_INTEGRATOR)}")
        self.system, self.contact, self.frame = system, contact, frame
        self.current_params = current
        self.current_schedule = current_schedule
        self.fluid = fluid
        self.base_current = np.array(system.description.environment.current, dtype=float)
        z0, _ = contact.z_ref(0.0)
        tip0 = system.end_effector_position(system.default_configuration())
        # planar: a strip along x under the circle; spatial: a square under the horizontal one
        pad = Pad(x=float(tip0[0]), rest=z0 + contact.offset, stiffness=contact.p.stiffness,
                  damping=contact.p.damping, half_width=0.3 if system.planar else 3.0,
                  y=0.0 if system.planar else float(tip0[1]))
        self.mm = MujocoModel(system, fluid=fluid, pad=pad, timestep=dt,
                              integrator=MUJOCO_INTEGRATOR[integrator], limits="physical")
        m, d = self.mm.model, self.mm.data
        self._pad_q = int(m.jnt_qposadr[m.joint("pad_z").id])
        self._pad_v = int(m.jnt_dofadr[m.joint("pad_z").id])
        self._tip_radius = TIP_RADIUS
        # what step() touches, looked up once: MuJoCo's option struct, views of its
        # arrays, the bad-acceleration warning counter (the binding's wrappers reference
        # the model's and data's memory, so they stay current)
        self._opt = m.opt
        self._wind = m.opt.wind
        self._ctrl = d.ctrl
        self._qpos_spring = m.qpos_spring
        self._qfrc_applied = d.qfrc_applied
        self._bad_qacc = d.warning[self.mm.mj.mjtWarning.mjWARN_BADQACC]
        self._mj_step = self.mm.mj.mj_step
        self.reset(system.default_configuration())

    def _move_pad(self, t: float) -> None:
        """Spring rest point at the task's pad face; damping relative to its motion."""
        z, zd = self.contact.z_ref(t)
        self._qpos_spring[self._pad_q] = z + self.contact.offset
        self._qfrc_applied[self._pad_v] = self.contact.p.damping * zd

    def _set_wind(self, current: tuple[float, ...] | np.ndarray) -> None:
        """MuJoCo's ``wind`` = hctctrl's current [m/s] (:func:`hctctrl.sim.mjcf.to_world`)."""
        w = self._wind
        if self.system.planar:  # (x, z) -> F (x, 0, z) = (x, 0, -z)
            w[0], w[1], w[2] = current[0], 0.0, -current[1]
        else:
            w[:] = to_world(self.system, current)

    def reset(self, q: np.ndarray, qd: np.ndarray | None = None, t: float = 0.0) -> None:
        """Start from ``q`` [m, rad] and ``qd`` (default zero) at time ``t`` [s].

        The pad starts at rest where the tip presses it with the force of the
        spring (at the tip, or at its rest point if the tip is below it).

        Parameters
        ----------
        q : np.ndarray
            Initial configuration (n_q,) [m, rad].
        qd : np.ndarray | None, optional
            Initial velocity (n_q,) [m/s, rad/s]; None: zero.
        t : float, optional
            Simulated time [s].
        """
        mj, m, d = self.mm.mj, self.mm.model, self.mm.data
        mj.mj_resetData(m, d)
        qd = np.zeros(self.system.n_q) if qd is None else np.asarray(qd, dtype=float)
        self.mm.set_state(np.asarray(q, dtype=float), qd)
        self._t0, self._steps, self.t = float(t), 0, float(t)
        self._move_pad(self.t)
        z_tip = float(self.system.end_effector_position(q)[self.frame.normal_axis])
        d.qpos[self._pad_q] = min(float(m.qpos_spring[self._pad_q]), z_tip)
        d.time = self.t
        mj.mj_forward(m, d)
        self._state: PlantState | None = None

    def state(self) -> PlantState:
        """Configuration, tip and the force the tip applies to the pad, now."""
        if self._state is None:
            q, qd = self.mm.get_state()
            x_e, v_e = self.mm.tip()
            self._state = PlantState(self.t, q, qd, x_e, v_e, self.mm.contact_force())
        return self._state

    def step(self, applied: np.ndarray, dt: float) -> None:
        """Advance by ``dt`` [s] under the applied actuator forces (n_a,) [N, N m].

        Parameters
        ----------
        applied : np.ndarray
            Applied actuator forces (n_a,) [N, N m], in f_a order.
        dt : float
            Time step [s].
        """
        opt = self._opt
        if opt.timestep != dt:
            opt.timestep = dt
        if self.fluid and self.current_schedule is not None:
            self._set_wind(self.current_schedule(self.t))
        elif self.fluid and self.current_params.amplitude:
            self._set_wind(current_at(self.base_current, self.current_params, self.t))
        self._move_pad(self.t)
        self._ctrl[:] = applied
        self._mj_step(self.mm.model, self.mm.data)
        if self._bad_qacc.number:
            raise SimulationError(f"MuJoCo's accelerations became non-finite at t = "
                                  f"{self.t:.4g} s (the model diverged)")
        self._steps += 1
        self.t = self._t0 + self._steps * dt
        self._state = None
