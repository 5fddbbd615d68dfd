"""Built-in systems: the paper's planar case study and an illustrative spatial system.

Both are also shipped as TOML files in ``hctctrl/data`` (written from these
functions; a test checks that the two agree), so they can be copied and edited.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

from hctctrl.model.description import (
    Arm,
    Cable,
    Environment,
    Joint,
    Link,
    SystemDescription,
    Thruster,
    Vehicle,
)
from hctctrl.model.system import HCTSystem

#: Horizontal position of the vehicle between the anchors at x = 0 and x = 50 m [m].
PAPER_VEHICLE_X = 25.0
#: Depth of the vehicle origin below the winch exits (z = 0) [m].
PAPER_VEHICLE_DEPTH = 10.0

PAPER_NOTES = """\
El-Ghazaly, Gouttefarde, Creuze, IROS 2015, Section V, Tables I-IV.
Choices the paper leaves open (see hctctrl.models.paper_planar):
axis convention z down; cables run from the vehicle top up to winch exits on the
platform at z = 0; vehicle at mid-span x = 25 m, depth 10 m (cables at 21.8 deg);
Link 0 is a fixed mount hanging down from the vehicle's front face; joint zero =
link aligned with the previous one; default q = (25, 10, 0, pi/4, -pi/4)."""


def paper_planar_description(cables: bool = True) -> SystemDescription:
    """Description of the paper's planar HCT-UVMS (Tables I-IV); see :func:`paper_planar`."""
    rho, g = 1024.0, 9.81
    vehicle = Vehicle(
        name="vehicle", length=0.347, width=1.0, mass=145.0, volume=0.1534,
        com=(0.035, 0.0), cob=(-0.005, 0.0), damping=(-76.8088, -56.3654, -76.7628),
    )
    thrusters = (
        Thruster("thruster_1", (0.25, -0.25), (1.0, 0.0), -75.0, 75.0),
        Thruster("thruster_2", (0.25, -0.25), (0.0, -1.0), -75.0, 75.0),
        Thruster("thruster_3", (-0.25, 0.25), (-1.0, 0.0), -75.0, 75.0),
        Thruster("thruster_4", (-0.25, 0.25), (0.0, 1.0), -75.0, 75.0),
    )
    cable_list = (
        Cable("cable_1", (0.0, 0.0), (-0.5, -0.5), 20.0, 1000.0),
        Cable("cable_2", (50.0, 0.0), (0.5, -0.5), 20.0, 1000.0),
    )
    links = (
        Link(
            name="link_0", length=0.315, width=0.2, mass=17.82, volume=0.013609,
            com=(0.1825, 0.0), cob=(0.18055, 0.0), damping=(-22.567, -29.4246, -0.7299),
        ),
        Link(
            name="link_1", length=0.450, width=0.15, mass=9.86, volume=0.007128,
            com=(0.30, 0.0), cob=(0.3273, 0.0), damping=(-9.757, -29.934, -1.3635),
            joint=Joint("joint_1", -171.2, 171.2),
        ),
        Link(
            name="link_2", length=0.500, width=0.10, mass=6.28, volume=0.004547,
            com=(0.3243, 0.0), cob=(0.32142, 0.0), damping=(-5.5542, -22.579, -1.4112),
            joint=Joint("joint_2", -73.3, 73.3),
        ),
    )
    arm = Arm(mount_position=(0.5 * 0.347, 0.0), mount_orientation=(-0.5 * math.pi,), links=links)
    desc = SystemDescription(
        name="paper_planar",
        dimension="planar",
        vehicle=vehicle,
        thrusters=thrusters,
        cables=cable_list,
        arm=arm,
        environment=Environment(water_density=rho, gravity=g, current=(0.25, 0.0)),
        default_configuration=(
            PAPER_VEHICLE_X, PAPER_VEHICLE_DEPTH, 0.0, 0.25 * math.pi, -0.25 * math.pi,
        ),
        notes=PAPER_NOTES,
    )
    return desc if cables else desc.without_cables()


def paper_planar(cables: bool = True) -> HCTSystem:
    """The planar HCT-UVMS of the paper's case study (Section V, Tables I-IV).

    Four thrusters (+-75 N), two cables (20-1000 N), a 2-DOF arm
    (+-171.2 N m, +-73.3 N m), rho = 1024 kg/m^3, g = 9.81 m/s^2, current
    (0.25, 0) m/s. ``n_q = 5``, ``n_a = 8`` (6 without cables), ``n_e = 2``.

    Choices the paper leaves open, with their reasons:

    * **Axis convention: z points down** (the marine convention of the paper's
      references). Cable anchors at z = 0 are then the winch exits on the
      platform above the vehicle, and the vehicle attachments ``r_b`` at
      z = -0.5 m are on the top of the vehicle, so the cables pull up: they
      raise the *lifting* capability the paper's introduction is about. The
      task direction ``s = (0, -1)`` is then "up": the end-effector holds or
      lifts a load of 150 N.
    * **Where the vehicle sits**: at mid-span, x = 25 m between the anchors at
      x = 0 and 50 m (symmetric: equal cable tensions at rest), at 10 m depth
      (cables 21.8 degrees above horizontal). Not 25 m: at 45 degrees both
      cable lines pass exactly through the vehicle origin at level attitude,
      so the cables give no pitch moment at all, a degenerate special case of
      this geometry. :data:`PAPER_VEHICLE_X` and :data:`PAPER_VEHICLE_DEPTH`
      hold these numbers; the README shows how the results move with depth.
    * **Vehicle frame origin** at its geometric centre; Table IV's COM and COB
      are offsets from it. Table IV's L and W are used only for the default
      inertia and added mass.
    * **Link 0 is a fixed mount** (the paper has n_m = 2 joints but three
      links): rigidly attached at the vehicle's front face (x = L/2 =
      0.1735 m, z = 0) and hanging straight down (mount pitch -90 deg), as
      an ROV manipulator under the front of the vehicle.
    * **Joint zero**: q_i = 0 when link i is aligned with the previous link;
      positive q_i turns the link like a positive (nose-up) pitch.
    * **Default configuration** (start of the case-study path):
      ``q = (25, 10, 0, pi/4, -pi/4)``: vehicle level, upper arm reaching
      forward-down at 45 degrees, forearm vertical below the elbow.
    * **Added mass**: strip theory (see :mod:`hctctrl.model.dynamics`).
    * Table IV link volumes ``0.0.013609`` etc. are read as 0.013609 m^3 etc.

    Parameters
    ----------
    cables : bool
        ``False`` returns the cable-free version (eq. 9).
    """
    return HCTSystem(paper_planar_description(cables))


def spatial_example_description() -> SystemDescription:
    """Description of the illustrative spatial system; see :func:`spatial_example`."""
    body_damping = (-60.0, -80.0, -90.0, -20.0, -25.0, -20.0)
    vehicle = Vehicle(
        name="vehicle", length=1.0, width=0.8, mass=150.0, volume=0.152,
        com=(0.0, 0.0, 0.05), cob=(0.0, 0.0, -0.05), damping=body_damping,
    )
    lim = 50.0
    thrusters = (
        Thruster("surge_left", (-0.45, -0.3, 0.0), (1.0, 0.0, 0.0), -lim, lim),
        Thruster("surge_right", (-0.45, 0.3, 0.0), (1.0, 0.0, 0.0), -lim, lim),
        Thruster("sway_front", (0.35, 0.0, 0.0), (0.0, 1.0, 0.0), -lim, lim),
        Thruster("heave_front", (0.4, 0.0, 0.0), (0.0, 0.0, 1.0), -lim, lim),
        Thruster("heave_rear_left", (-0.4, -0.3, 0.0), (0.0, 0.0, 1.0), -lim, lim),
        Thruster("heave_rear_right", (-0.4, 0.3, 0.0), (0.0, 0.0, 1.0), -lim, lim),
    )
    cables = (
        Cable("cable_1", (0.0, 0.0, 0.0), (-0.5, -0.4, -0.3), 20.0, 1000.0),
        Cable("cable_2", (50.0, 0.0, 0.0), (0.5, -0.4, -0.3), 20.0, 1000.0),
        Cable("cable_3", (50.0, 30.0, 0.0), (0.5, 0.4, -0.3), 20.0, 1000.0),
        Cable("cable_4", (0.0, 30.0, 0.0), (-0.5, 0.4, -0.3), 20.0, 1000.0),
    )
    link_damping = (-10.0, -30.0, -30.0, -1.0, -1.4, -1.4)
    links = (
        Link(
            name="base", length=0.2, width=0.15, mass=8.0, volume=0.006,
            com=(0.1, 0.0, 0.0), cob=(0.1, 0.0, 0.0), damping=link_damping,
            joint=Joint("shoulder_yaw", -120.0, 120.0, axis=(0.0, 0.0, 1.0)),
        ),
        Link(
            name="upper_arm", length=0.45, width=0.15, mass=9.86, volume=0.007128,
            com=(0.30, 0.0, 0.0), cob=(0.3273, 0.0, 0.0), damping=link_damping,
            joint=Joint("shoulder_pitch", -171.2, 171.2, axis=(0.0, 1.0, 0.0)),
        ),
        Link(
            name="forearm", length=0.5, width=0.10, mass=6.28, volume=0.004547,
            com=(0.3243, 0.0, 0.0), cob=(0.32142, 0.0, 0.0), damping=link_damping,
            joint=Joint("elbow", -73.3, 73.3, axis=(0.0, 1.0, 0.0)),
        ),
    )
    arm = Arm(mount_position=(0.5, 0.0, 0.2), mount_orientation=(0.0, 0.0, 0.0), links=links)
    return SystemDescription(
        name="spatial_example",
        dimension="spatial",
        vehicle=vehicle,
        thrusters=thrusters,
        cables=cables,
        arm=arm,
        environment=Environment(water_density=1025.0, gravity=9.81, current=(0.25, 0.1, 0.0)),
        default_configuration=(25.0, 15.0, 20.0, 0.0, 0.0, 0.0, 0.0, 0.6, 0.9),
        notes="Illustrative only: in the spirit of the paper's announced prototype "
        "(six thrusters, four cables), not a real machine.",
    )


def spatial_example() -> HCTSystem:
    """An illustrative spatial HCT-UVMS: six thrusters, four cables, a 3-joint arm.

    Not a real machine: numbers in the spirit of the prototype the paper announces
    (six thrusters, four cables). Three vertical thrusters give heave, roll and
    pitch, two rear thrusters surge and yaw, one front thruster sway (+-50 N each).
    Four cables (20-1000 N) run from the top corners of the vehicle up to winch
    exits at the corners of a 50 m x 30 m platform at z = 0; the vehicle sits
    under its centre at 20 m depth. The arm (shoulder yaw, shoulder pitch, elbow)
    reuses the paper's link data. ``n_q = 9``, ``n_a = 13``, ``n_e = 3``.
    """
    return HCTSystem(spatial_example_description())


BUILTIN = {"paper_planar": paper_planar, "spatial_example": spatial_example}


def builtin_toml(name: str) -> Path:
    """Path of the shipped TOML file of a built-in model (``paper_planar``, ...)."""
    return Path(str(resources.files("hctctrl") / "data" / f"{name}.toml"))
