"""``hctctrl model``: a readable summary of a system."""

from __future__ import annotations

import argparse

import numpy as np

from hctctrl.cli._outputs import fmt_row
from hctctrl.cli._systems import add_model_args, system_from_args


def cmd_model(args: argparse.Namespace) -> int:
    """Print a readable summary of a system.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    sysm = system_from_args(args)
    d = sysm.description
    q = sysm.default_configuration()
    lo, hi = sysm.actuator_bounds()
    print(f"{d.name}  ({d.dimension})")
    print(f"  n_q = {sysm.n_q}   n_a = {sysm.n_a} (thrusters {sysm.n_t}, cables {sysm.n_c}, "
          f"joints {sysm.n_m})   n_e = {sysm.n_e}")
    env = d.environment
    print(f"  water density {env.water_density} kg/m^3, g = {env.gravity} m/s^2, "
          f"current {list(env.current)} m/s")
    print("  actuators (order of f_a):")
    units = {"thruster": "N", "cable": "N", "joint": "N m"}
    for i, (name, kind) in enumerate(zip(sysm.actuator_names, sysm.actuator_kinds)):
        print(f"    {i:2d} {name:18s} {kind:8s} [{lo[i]:9.2f}, {hi[i]:9.2f}] {units[kind]}")
    print(f"  default configuration q = {np.round(q, 4).tolist()}")
    print(f"  end-effector at {np.round(sysm.end_effector_position(q), 4).tolist()} m")
    print(f"  static bias h(q) = {np.round(sysm.bias(q), 3).tolist()}")
    print("  J_a^T(q) (rows: generalized coordinates, columns: actuators):")
    for row in sysm.actuation_matrix(q):
        print("    " + fmt_row(row))
    if d.notes:
        print("  notes:")
        for line in d.notes.splitlines():
            print(f"    {line}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``model`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    p = sub.add_parser("model", help="print a summary of a system",
                       description="Print actuators and bounds, dimensions, the default "
                       "configuration and J_a^T there.")
    add_model_args(p)
    p.set_defaults(func=cmd_model)
