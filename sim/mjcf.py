"""An :class:`~hctctrl.HCTSystem` as a MuJoCo model (MJCF text); no MuJoCo import here.

:func:`to_mjcf` writes the vehicle and the arm links as bodies (mass, COM,
rotational inertia), the thrusters as site actuators, the cables as spatial
tendons pulled by tension-only actuators, the joint motors, buoyancy, and
optionally MuJoCo's fluid model, the current and the compliant pad of the
force task. The text loads with ``mujoco.MjModel.from_xml_string`` and in
MuJoCo's own viewer unchanged.

**Frames.** hctctrl's world has z pointing **down**; MuJoCo's gravity points
along -z. The MJCF world is hctctrl's turned by 180 degrees about x,
``p_mj = F p``, ``F = diag(1, -1, -1)`` (a proper rotation), so the
generated file is z-up with gravity ``(0, 0, -g)``. Every body-frame vector
maps the same way and a rotation as ``R_mj = F R F``. A planar point
``(x, z)`` is ``(x, 0, z)`` in hctctrl's 3-D frame, ``(x, 0, -z)`` in MuJoCo.
Planar systems ride on a slide joint along x (``qpos = x``), a slide along
``(0, 0, -1)`` (``qpos = z``, depth) and a hinge about ``(0, -1, 0)``
(``qpos = theta``, nose up): the planar pitch about hctctrl's +y is a turn
about MuJoCo's -y. Arm hinges likewise use ``F axis``; the joint ``offset`` is
built into the child body's rest orientation, so ``qpos = q`` for every planar
coordinate and every joint. Spatial vehicles use a free joint (see
:mod:`hctctrl.sim.plants.mujoco` for the quaternion and velocity conversions).

**Actuators** (order of ``f_a``): one ``motor`` per thruster on a site at its
position with ``gear`` = its direction; one per cable on a spatial tendon
from the attachment site B_j to the anchor site A_j with ``gear = -1`` (a
positive control is a tension that shortens the tendon: it only pulls); one
per joint. Their ``ctrlrange`` is chosen by ``limits``: ``"command"`` (the
default, what ``hctctrl export-mjcf`` writes) the allocator's bounds
``[f_min, f_max]`` [N, N m]; ``"physical"`` (the MuJoCo plant's) only what the
physics imposes, a cable's tension in ``[0, f_max]`` (a slack or broken cable
pulls 0 N, not the allocator's minimum) and thrusters and joint motors
unclipped (the actuator models upstream saturate them, a thruster's true gain
included).

**Buoyancy** (each body with a displaced volume): MuJoCo applies gravity at a
body's COM, buoyancy must act at its COB. Each such body carries a welded
child body at its COB with a small share ``m_s`` of its mass and
``gravcomp = rho V / m_s`` (MuJoCo's gravity compensation, an upward force at
that child's COM, ``gravcomp > 1`` is allowed); the parent keeps the rest of
the mass with its COM and inertia moved so that the pair has exactly the
body's mass, COM and inertia. The cross-check tests verify it (the allocator's
static forces hold MuJoCo's model still).

**Fluid** (``fluid=True``): MuJoCo's ellipsoid model on every body's geom
(``fluidshape="ellipsoid"``), ``density = rho``, water viscosity and
``wind`` = the current; this is MuJoCo's drag and added-mass-like model, not
hctctrl's (the design notes compare them). ``fluid=False`` (default) leaves the
medium out: rigid bodies, gravity and buoyancy only.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from hctctrl.exceptions import ConfigurationError
from hctctrl.model.description import Arm, Body, Thruster
from hctctrl.model.dynamics import rotational_inertia
from hctctrl.model.rotations import axis_angle, rpy_matrix
from hctctrl.model.system import HCTSystem

#: The actuators' ``ctrlrange`` choices of :func:`to_mjcf` (module notes).
LIMITS = ("command", "physical")
#: hctctrl world (z down) to MuJoCo world (z up): a half turn about x.
FLIP = np.diag([1.0, -1.0, -1.0])
#: Share of a body's mass moved to its buoyancy child [-].
BUOYANCY_MASS_SHARE = 1e-3
#: Dynamic viscosity of sea water [Pa s] (MuJoCo's ``viscosity`` with ``fluid=True``).
WATER_VISCOSITY = 1.08e-3
#: Radius of the tip's contact sphere [m].
TIP_RADIUS = 0.02
#: Mass of the pad plate of the force task [kg] (its weight is compensated).
PAD_MASS = 1.0


@dataclass(frozen=True)
class Pad:
    """The compliant pad of the force task: a plate on a vertical spring.

    The plate is a body on a slide joint along hctctrl's z (``qpos`` = the
    depth of the point of the tip's sphere that touches it); its spring
    ``stiffness`` [N/m] and ``damping`` [N s/m] pull it to ``rest`` [m] (the
    plant moves the rest point with the task reference). Touched from below
    by the tip's sphere (frictionless), it pushes back ``k (rest - z_e)``
    like :class:`hctctrl.sim.environment.MovingContact`.

    Parameters
    ----------
    x : float
        Horizontal centre of the plate [m].
    y : float
        Its centre along y (spatial systems) [m].
    rest : float
        Unloaded depth of the plate's lower face plus the tip radius [m].
    stiffness, damping : float
        Spring of the plate [N/m, N s/m].
    half_size, half_width : float
        Half extent of the plate along x and y [m].
    """

    x: float
    rest: float
    stiffness: float
    damping: float
    half_size: float = 3.0
    half_width: float = 0.3
    y: float = 0.0


def to_world(system: HCTSystem, v: object) -> np.ndarray:
    """A point or vector of hctctrl (planar (x, z) or spatial) in MuJoCo's frame (3,).

    Parameters
    ----------
    system : HCTSystem
        The system.
    v : object
        A point or vector in hctctrl's world frame (z down).
    """
    a = np.asarray(v, dtype=float)
    if system.planar:
        a = np.array([a[0], 0.0, a[1]])
    return FLIP @ a


def mat_to_quat(r: np.ndarray) -> np.ndarray:
    """Unit quaternion ``(w, x, y, z)`` of a rotation matrix (Shepperd's method) [-].

    Parameters
    ----------
    r : np.ndarray
        Rotation matrix (3, 3).
    """
    t = float(np.trace(r))
    if t > 0.0:
        s = 2.0 * math.sqrt(t + 1.0)
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + r[i, i] - r[j, j] - r[k, k], 1e-300))
        q = [0.0, 0.0, 0.0, 0.0]
        q[0] = (r[k, j] - r[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + k] = (r[k, i] + r[i, k]) / s
    out = np.array(q)
    return out / np.linalg.norm(out) * (1.0 if out[0] >= 0 else -1.0)


def _fmt(values: object) -> str:
    return " ".join(f"{float(v):.12g}" for v in np.atleast_1d(np.asarray(values, dtype=float)))


def _inertia(system: HCTSystem, body: Body) -> np.ndarray:
    """Rotational inertia about the COM in the body frame (3, 3) [kg m^2], hctctrl axes."""
    if system.planar:
        # planar motion turns about y only: I_xx and I_zz never enter; isotropic keeps
        # MuJoCo's triangle inequality
        i_y = body.inertia if body.inertia is not None else \
            body.mass * (body.length**2 + body.width**2) / 12.0
        return np.eye(3) * float(i_y)  # type: ignore[arg-type]
    return np.diag(rotational_inertia(body))


def _shift(d: np.ndarray) -> np.ndarray:
    """``|d|^2 I - d d^T``: the parallel-axis term of a unit mass at offset ``d``."""
    return float(d @ d) * np.eye(3) - np.outer(d, d)


def _add_body(system: HCTSystem, parent: ET.Element, body: Body, rho: float) -> ET.Element:
    """Inertial, buoyancy child and a visual geom of ``body`` under ``parent`` (its element)."""
    com = to_world(system, body.com)
    inertia = FLIP @ _inertia(system, body) @ FLIP
    mass = body.mass
    if body.volume > 0.0 and rho > 0.0:
        cob = to_world(system, body.cob)
        m_s = BUOYANCY_MASS_SHARE * mass
        i_s = m_s * TIP_RADIUS**2 * 0.4  # a small sphere
        m_p = mass - m_s
        com_p = (mass * com - m_s * cob) / m_p
        # pair (m_p at com_p with I_p, m_s at cob with i_s) = (mass at com with inertia)
        i_p = inertia - m_p * _shift(com_p - com) - m_s * _shift(cob - com) - i_s * np.eye(3)
        ET.SubElement(parent, "inertial", pos=_fmt(com_p), mass=_fmt(m_p),
                      fullinertia=_fmt([i_p[0, 0], i_p[1, 1], i_p[2, 2], i_p[0, 1], i_p[0, 2],
                                        i_p[1, 2]]))
        gravcomp = rho * body.volume / m_s
        child = ET.SubElement(parent, "body", name=f"{body.name}_buoyancy", pos=_fmt(cob),
                              gravcomp=_fmt(gravcomp))
        ET.SubElement(child, "inertial", pos="0 0 0", mass=_fmt(m_s), diaginertia=_fmt([i_s] * 3))
    else:
        ET.SubElement(parent, "inertial", pos=_fmt(com), mass=_fmt(mass),
                      fullinertia=_fmt([inertia[0, 0], inertia[1, 1], inertia[2, 2],
                                        inertia[0, 1], inertia[0, 2], inertia[1, 2]]))
    return parent


def _visual(parent: ET.Element, body: Body, vehicle: bool, fluid: bool) -> None:
    w = max(body.width, 0.05)
    if vehicle:
        attrib = {"type": "box", "size": _fmt([max(body.length, 0.05) / 2, w / 2, w / 4]),
                  "rgba": "0.95 0.75 0.1 1"}
    else:
        attrib = {"type": "capsule", "fromto": _fmt([0, 0, 0, body.length, 0, 0]),
                  "size": _fmt(w / 2), "rgba": "0.6 0.6 0.65 1"}
    if fluid:
        attrib["fluidshape"] = "ellipsoid"
    ET.SubElement(parent, "geom", {"name": f"{body.name}_geom", **attrib})


def _gear(system: HCTSystem, t: Thruster) -> list[float]:
    """A thruster motor's gear: its unit force (and, for a wrench column, moment) in MuJoCo's frame.

    The site frame is the vehicle frame turned by :data:`FLIP`, so a column's
    force and moment both turn by ``FLIP`` (a rotation); planar ``M_y`` is the
    moment ``(0, M_y, 0)``.
    """
    if t.column is None:
        return [*to_world(system, t.direction), 0.0, 0.0, 0.0]
    col = np.asarray(t.column, dtype=float)
    if system.planar:
        force, moment = np.array([col[0], 0.0, col[1]]), np.array([0.0, col[2], 0.0])
    else:
        force, moment = col[:3], col[3:]
    return [*(FLIP @ force), *(FLIP @ moment)]


def _add_arm(system: HCTSystem, veh: ET.Element, arm: Arm, rho: float, fluid: bool
             ) -> tuple[ET.Element, float]:
    """Add the arm's bodies under ``veh``; return the last link's element and its length [m].

    A joint with position limits gets MuJoCo's ``range`` (its coordinate is
    hctctrl's ``q_j``; the offset is in the body's rest orientation).
    """
    if system.planar:
        mount_rot = axis_angle(np.array([0.0, 1.0, 0.0]), float(arm.mount_orientation[0]))
    else:
        roll, pitch, yaw = (float(a) for a in arm.mount_orientation)
        mount_rot = rpy_matrix(roll, pitch, yaw)
    parent, pos, rot = veh, to_world(system, arm.mount_position), FLIP @ mount_rot @ FLIP
    prev_len = 0.0
    for i, link in enumerate(arm.links):
        if i > 0:
            pos, rot = np.array([prev_len, 0.0, 0.0]), np.eye(3)
        axis = np.array([0.0, -1.0, 0.0]) if system.planar else \
            FLIP @ np.asarray(link.joint.axis if link.joint else (0.0, 1.0, 0.0))
        if link.joint is not None and link.joint.offset:
            rot = rot @ axis_angle(axis, link.joint.offset)
        el = ET.SubElement(parent, "body", name=link.name, pos=_fmt(pos),
                           quat=_fmt(mat_to_quat(rot)))
        if link.joint is not None:
            attrib = {"name": link.joint.name, "type": "hinge", "axis": _fmt(axis)}
            lo, hi = link.joint.limits
            if math.isfinite(lo) or math.isfinite(hi):
                big = 1e6  # MuJoCo's range needs both sides; a free side is far away
                attrib.update(limited="true", range=_fmt([
                    lo if math.isfinite(lo) else -big, hi if math.isfinite(hi) else big]))
            ET.SubElement(el, "joint", attrib)
        _add_body(system, el, link, rho)
        _visual(el, link, False, fluid)
        parent, prev_len = el, link.length
    return parent, prev_len


def to_mjcf(system: HCTSystem, *, fluid: bool = False, pad: Pad | None = None,
            timestep: float = 1e-3, integrator: str = "Euler",
            limits: str = "command") -> str:
    """The MJCF text of ``system`` (frames, actuators, buoyancy: see the module notes).

    Parameters
    ----------
    system : HCTSystem
        A planar or spatial system.
    fluid : bool
        Turn MuJoCo's fluid model (ellipsoid geoms, water density and
        viscosity, the current as ``wind``) on.
    pad : Pad, optional
        The force task's compliant pad (a body ``pad`` on a slide joint
        ``pad_z``, after the robot's joints); none by default.
    timestep : float
        MuJoCo's ``option timestep`` [s].
    integrator : str
        MuJoCo's ``option integrator`` (``Euler``, ``implicitfast``, ``RK4``).
    limits : str
        The actuators' ``ctrlrange``: ``"command"`` (the allocator's bounds) or
        ``"physical"`` (cables in ``[0, f_max]``, thrusters and joints unclipped;
        module notes).

    Returns
    -------
    str
        The MJCF document; ``nu = n_a`` actuators in the order of ``f_a``
        (thrusters, cables, joints), one spatial tendon per cable, and a
        keyframe ``default`` at the default configuration.
    """
    d = system.description
    env = d.environment
    rho = env.water_density
    root = ET.Element("mujoco", model=d.name)
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false",
                  autolimits="true")
    opt = {"timestep": _fmt(timestep), "integrator": integrator,
           "gravity": _fmt([0.0, 0.0, -env.gravity])}
    if fluid:
        opt.update(density=_fmt(rho), viscosity=_fmt(WATER_VISCOSITY),
                   wind=_fmt(to_world(system, env.current)))
    ET.SubElement(root, "option", opt)
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth="640", offheight="480")
    ET.SubElement(visual, "map", znear="0.01", zfar="500", force="0.004")
    ET.SubElement(visual, "scale", forcewidth="0.04", contactwidth="0.1", contactheight="0.02")
    ET.SubElement(visual, "rgba", contactforce="1 0.1 0.1 1")
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", contype="0", conaffinity="0", condim="1")
    ET.SubElement(default, "site", size="0.03", rgba="0.9 0.2 0.2 1")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 5", dir="0 0 -1", directional="true")
    for c in d.cables:
        ET.SubElement(world, "site", name=f"{c.name}_anchor", pos=_fmt(to_world(system, c.anchor)))
    # the vehicle
    veh = ET.SubElement(world, "body", name=d.vehicle.name, pos="0 0 0")
    if system.planar:
        ET.SubElement(veh, "joint", name="x", type="slide", axis="1 0 0")
        ET.SubElement(veh, "joint", name="z", type="slide", axis="0 0 -1")
        ET.SubElement(veh, "joint", name="pitch", type="hinge", axis="0 -1 0")
    else:
        ET.SubElement(veh, "freejoint", name="vehicle_pose")
    _add_body(system, veh, d.vehicle, rho)
    _visual(veh, d.vehicle, True, fluid)
    for t in d.thrusters:
        # a thruster given by its wrench column acts at the vehicle origin (gear below)
        where = t.position if t.position is not None else (0.0,) * len(d.vehicle.com)
        ET.SubElement(veh, "site", name=t.name, pos=_fmt(to_world(system, where)),
                      rgba="0.2 0.4 0.9 1")
    for c in d.cables:
        ET.SubElement(veh, "site", name=f"{c.name}_attachment",
                      pos=_fmt(to_world(system, c.attachment)))
    # the arm; without one the tip is the vehicle origin
    parent, prev_len = veh, 0.0
    if d.arm is not None:
        parent, prev_len = _add_arm(system, veh, d.arm, rho, fluid)
    ET.SubElement(parent, "site", name="tip", pos=_fmt([prev_len, 0.0, 0.0]), size="0.01")
    ET.SubElement(parent, "geom", name="tip", type="sphere", size=_fmt(TIP_RADIUS),
                  pos=_fmt([prev_len, 0.0, 0.0]), contype="1", conaffinity="0",
                  rgba="0.9 0.1 0.1 1")
    if pad is not None:
        thick = 0.05
        pb = ET.SubElement(world, "body", name="pad", pos=_fmt([pad.x, -pad.y, 0.0]),
                           gravcomp="1")
        ET.SubElement(pb, "joint", name="pad_z", type="slide", axis="0 0 -1",
                      stiffness=_fmt(pad.stiffness), damping=_fmt(pad.damping),
                      springref=_fmt(pad.rest))
        ET.SubElement(pb, "inertial", pos="0 0 0", mass=_fmt(PAD_MASS),
                      diaginertia=_fmt([PAD_MASS * pad.half_size**2 / 3] * 3))
        # lower face at depth qpos - TIP_RADIUS: the tip's centre touches it at depth qpos
        ET.SubElement(pb, "geom", name="pad", type="box",
                      size=_fmt([pad.half_size, pad.half_width, thick / 2]),
                      pos=_fmt([0.0, 0.0, TIP_RADIUS + thick / 2]), contype="0",
                      conaffinity="1", rgba="0.3 0.8 0.4 0.35",
                      # in the ellipsoid fluid model with every coefficient zero: the plate
                      # stands for the environment, not a body in the water
                      fluidshape="ellipsoid", fluidcoef="0 0 0 0 0")
    if d.cables:
        tendons = ET.SubElement(root, "tendon")
        for c in d.cables:
            sp = ET.SubElement(tendons, "spatial", name=c.name, width="0.01",
                               rgba="0.1 0.1 0.1 1")
            ET.SubElement(sp, "site", site=f"{c.name}_attachment")
            ET.SubElement(sp, "site", site=f"{c.name}_anchor")
    if limits not in LIMITS:
        raise ConfigurationError(f"limits = {limits!r}: use one of {LIMITS}")
    physical = limits == "physical"
    act = ET.SubElement(root, "actuator")

    def limited(lower: float, upper: float) -> dict[str, str]:
        if physical:
            return {"ctrllimited": "false"}
        return {"ctrlrange": _fmt([lower, upper])}

    for t in d.thrusters:
        ET.SubElement(act, "motor", {"name": t.name, "site": t.name,
                                     "gear": _fmt(_gear(system, t)),
                                     **limited(t.f_min, t.f_max)})
    for c in d.cables:
        low = 0.0 if physical else c.f_min
        ET.SubElement(act, "motor", name=c.name, tendon=c.name, gear="-1",
                      ctrlrange=_fmt([low, c.f_max]))
    for j in d.joints:
        ET.SubElement(act, "motor", {"name": j.name, "joint": j.name,
                                     **limited(j.torque_min, j.torque_max)})
    key = ET.SubElement(root, "keyframe")
    qpos = list(qpos_of(system, system.default_configuration()))
    if pad is not None:
        qpos.append(pad.rest)
    ET.SubElement(key, "key", name="default", qpos=_fmt(qpos))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def qpos_of(system: HCTSystem, q: np.ndarray) -> np.ndarray:
    """MuJoCo's ``qpos`` of the robot (no pad) at hctctrl's configuration ``q``.

    Parameters
    ----------
    system : HCTSystem
        The system.
    q : np.ndarray
        Configuration (n_q,) [m, rad].
    """
    q = np.asarray(q, dtype=float)
    if system.planar:
        return q.copy()
    r = FLIP @ rpy_matrix(q[3], q[4], q[5]) @ FLIP
    return np.concatenate([FLIP @ q[:3], mat_to_quat(r), q[6:]])
