"""``hctctrl export-tam``: the thruster (and cable) allocation matrix in a peer's format."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from hctctrl.cli._arg_types import finite_float, output_file
from hctctrl.cli._systems import add_model_args, system_from_args
from hctctrl.exceptions import ConfigurationError

#: Formats and the file suffixes they are written to.
FORMATS = {"auv_controllers": (".yaml", ".yml"), "thruster_manager": (".yaml", ".yml"),
           "px4": (".params", ".txt", ".sh", "")}


def cmd_export_tam(args: argparse.Namespace) -> int:
    """Write the allocation matrix of the chosen system in ``--format``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from hctctrl.io.px4 import to_params
    from hctctrl.io.tam_yaml import to_yaml

    system = system_from_args(args)
    if args.out.suffix.lower() not in FORMATS[args.format]:
        raise ConfigurationError(f"--out {str(args.out)!r}: a {args.format} file ends in "
                                 f"{' or '.join(s or '(no suffix)' for s in FORMATS[args.format])}")
    q = system.default_configuration()
    if args.q is not None:
        if len(args.q) != system.n_q:
            raise ConfigurationError(
                f"--q gives {len(args.q)} numbers; {system.name} has {system.n_q} coordinates "
                f"({', '.join(system.coordinate_names)}): give {system.n_q} numbers [m, rad]")
        q = system.check_q(np.array(args.q, dtype=float), "--q")
    if args.format == "px4":
        text = to_params(system.description)
        if system.n_c:
            print(f"note: {system.n_c} cables not written: PX4's allocation has rotors only",
                  file=sys.stderr)
    else:
        text = to_yaml(system, args.format, q)
    args.out.write_text(text, encoding="utf-8")
    at = f" (cables at q = {np.round(q, 6).tolist()})" if system.n_c and args.format != "px4" \
        else ""
    print(f"wrote {args.out}: {system.name}, {system.n_t} thrusters{at}, {args.format} format")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``export-tam`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    p = sub.add_parser(
        "export-tam", help="write the thruster allocation matrix for auv_controllers, "
        "thruster_manager or PX4",
        description="Write the thrusters' wrench columns (and the cables' at a configuration) "
        "as an auv_controllers TAM (x forward, y right, z down), a thruster_manager TAM.yaml "
        "(REP 103, z up) or PX4 CA_ROTOR parameters (see hctctrl.io.tam_yaml, hctctrl.io.px4).")
    add_model_args(p)
    p.add_argument("--format", required=True, choices=sorted(FORMATS),
                   help="the file layout to write")
    p.add_argument("--out", required=True, type=output_file(".yaml", ".yml", ".params", ".txt",
                                                            ".sh"), metavar="FILE",
                   help="the file to write (.yaml for the TAM formats, .params for px4)")
    p.add_argument("--q", nargs="+", type=finite_float, metavar="Q",
                   help="the configuration of the cable columns [m, rad] (default: the "
                   "system's default configuration)")
    p.set_defaults(func=cmd_export_tam)
