"""``hctctrl export-mjcf``: a system as a MuJoCo model file (MJCF), see :mod:`hctctrl.sim.mjcf`."""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from hctctrl.cli._arg_types import output_file
from hctctrl.cli._systems import add_model_args, system_from_args


def _check_loads(text: str, name: str) -> None:
    """Refuse an MJCF that MuJoCo refuses (when MuJoCo is installed), before anything is written.

    Without MuJoCo the text is written unchecked (writing needs no MuJoCo).
    """
    from hctctrl.exceptions import ModelError

    try:
        import mujoco
    except ImportError:
        return
    try:
        mujoco.MjModel.from_xml_string(text)
    except ValueError as exc:
        why = " ".join(str(exc).split())
        raise ModelError(f"MuJoCo refuses the MJCF of {name!r}: {why}; nothing written. Fix "
                         "the description (a link or body too small for MuJoCo's geometry, "
                         "e.g. a length of at least 1e-6 m) and export again") from None


def _write_staged(out: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``out``, then rename it over ``out``.

    A full disk or Ctrl-C leaves the previous ``out`` as it was (no truncated file).
    """
    from hctctrl.studies.engine import sigint_blocked

    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent or ".")
    if out.exists():
        mode = out.stat().st_mode & 0o777
    else:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    try:
        os.fchmod(fd, mode)
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        with sigint_blocked():
            os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def cmd_export_mjcf(args: argparse.Namespace) -> int:
    """Write the MJCF of the chosen system (no MuJoCo needed to write it).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from hctctrl.sim.environment import ContactParams
    from hctctrl.sim.mjcf import Pad, to_mjcf

    system = system_from_args(args)
    pad = None
    if not args.no_pad:
        # the task's pad above the tip at the default configuration, at its design penetration
        c = ContactParams()
        x_e = system.end_effector_position(system.default_configuration())
        pad = Pad(x=float(x_e[0]), rest=float(x_e[-1]) + c.force / c.stiffness,
                  stiffness=c.stiffness, damping=c.damping)
    text = to_mjcf(system, fluid=args.fluid, pad=pad)
    _check_loads(text, system.name)
    out = Path(args.out)
    _write_staged(out, text)
    n_a = system.n_a
    print(f"wrote {out}: {system.name}, {n_a} actuators ({system.n_t} thrusters, {system.n_c} "
          f"cables as tendons, {system.n_m} joints), fluid {'on' if args.fluid else 'off'}, "
          f"pad {'off' if pad is None else 'on'}; MuJoCo's world is z up (hctctrl's z down "
          "turned 180 degrees about x)")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``export-mjcf`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    p = sub.add_parser("export-mjcf", help="write a system as a MuJoCo model (MJCF)",
                       description="Write the system as an MJCF file that MuJoCo loads "
                       "(python -m mujoco.viewer --mjcf FILE): bodies, thrusters as site "
                       "actuators, cables as tendons, buoyancy; see hctctrl.sim.mjcf.")
    add_model_args(p)
    p.add_argument("--out", required=True, type=output_file(".xml"), metavar="FILE",
                   help="the .xml file to write")
    p.add_argument("--fluid", action="store_true",
                   help="turn MuJoCo's fluid model on (water density, viscosity, the current)")
    p.add_argument("--no-pad", action="store_true", help="leave the force task's pad out")
    p.set_defaults(func=cmd_export_mjcf)
