"""``hctctrl import``: a vehicle file (URDF, xacro, SDF, PX4) and an overlay to hctctrl's TOML."""

from __future__ import annotations

import argparse

from hctctrl.cli._arg_types import input_file, output_file


def cmd_import(args: argparse.Namespace) -> int:
    """Import SOURCE with the overlay, write the description, say what it holds.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from hctctrl.io import load_description
    from hctctrl.model.system import HCTSystem
    from hctctrl.model.toml_io import write_description

    desc = load_description(args.source, args.overlay)
    system = HCTSystem(desc)  # every check of the model before anything is written
    out = write_description(desc, args.out)
    print(f"wrote {out}: {desc.name} from {args.source} ({system.n_t} thrusters, "
          f"{system.n_c} cables, {system.n_m} joints), z down; read it with --file {out}")
    for line in desc.notes.splitlines():
        print(f"  note: {line}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``import`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    p = sub.add_parser(
        "import", help="turn a URDF, xacro, SDF or PX4 parameter file into a description",
        description="Read a vehicle description (URDF/xacro with Gazebo Thruster and "
        "Hydrodynamics plugins, SDF, a PX4 .params file or airframe script), turn it from "
        "REP 103 (z up) to hctctrl's frames (z down), add the overlay (what the format cannot "
        "say: cables, limits, water, the default configuration) and write hctctrl's TOML. A "
        "value neither gives is named, with its overlay key, in one message (docs/guide/"
        "import.md).")
    p.add_argument("source", type=input_file, metavar="SOURCE",
                   help="the vehicle file (.urdf, .xacro, .sdf, .params, PX4 airframe script, "
                   "a TAM .yaml)")
    p.add_argument("--out", required=True, type=output_file(".toml"), metavar="FILE",
                   help="the .toml description to write")
    p.add_argument("--with", dest="overlay", type=input_file, metavar="OVERLAY",
                   help="the overlay .toml merged on top of the file")
    p.set_defaults(func=cmd_import)
