"""Which system a subcommand works on (``--model``/``--file``), its task direction, run length."""

from __future__ import annotations

import argparse

from hctctrl.exceptions import ConfigurationError, ModelError
from hctctrl.model.description import SystemDescription
from hctctrl.model.system import HCTSystem
from hctctrl.model.toml_io import read_description


def description_from_args(args: argparse.Namespace) -> SystemDescription:
    """The description named by ``--model NAME`` or ``--file FILE`` (default: paper_planar).

    Read and checked without building the system (no kernel is loaded or
    compiled), so that a check which needs only names, such as ``--fault``'s
    actuator, answers in the time the file takes to read.

    Raises
    ------
    ModelError
        For an unknown built-in name, or anything :func:`hctctrl.load_system`
        refuses in the file (the same error as from the Python API).
    """
    from hctctrl import models

    file = getattr(args, "file", None)
    if file == "":  # Path("") is the current directory: say what was given
        raise ModelError("--file '' is empty; give the path of a .toml description file")
    if file is not None:  # the file's own problems name the option the user typed
        from hctctrl.io import format_of

        if format_of(file) is not None:
            raise ModelError(
                f"--file {file!r} is a vehicle file to import, not a hctctrl description; "
                f"import it first: hctctrl import {file} --out FILE.toml --with OVERLAY.toml "
                "(docs/guide/import.md), then give --file FILE.toml")
        return read_description(file, label=f"--file {file!r}")
    name = getattr(args, "model", None)
    name = "paper_planar" if name is None else name
    if name not in models.BUILTIN:
        raise ModelError(
            f"--model {name!r} is unknown; built-in models: {sorted(models.BUILTIN)} "
            "(or give a description file with --file FILE)"
        )
    described = {"paper_planar": models.paper_planar_description,
                 "spatial_example": models.spatial_example_description,
                 "work_class": models.work_class_description}
    if name in described:
        return described[name]()
    return read_description(models.builtin_toml(name))


def system_from_args(args: argparse.Namespace) -> HCTSystem:
    """The system named by ``--model NAME`` or ``--file FILE`` (default: paper_planar).

    Raises
    ------
    ModelError
        For an unknown built-in name, or anything :func:`hctctrl.load_system`
        refuses (the same error as from the Python API).
    """
    return HCTSystem(description_from_args(args))


def model_option(args: argparse.Namespace) -> str:
    """How the command line named the system: ``--file 'PATH'`` or ``--model 'NAME'``."""
    file = getattr(args, "file", None)
    if file is not None:
        return f"--file {file!r}"
    name = getattr(args, "model", None)
    return f"--model {'paper_planar' if name is None else name!r}"


def system_with_cables(args: argparse.Namespace, command: str, *, planar: bool) -> HCTSystem:
    """The system of :func:`system_from_args` for a command that compares it cable-free.

    Parameters
    ----------
    args : argparse.Namespace
        With ``model`` and ``file`` (:func:`add_model_args`).
    command : str
        The subcommand, named in the message (e.g. ``"campaign"``).
    planar : bool
        Refuse a spatial system too (the perturbed truth and the real
        actuator and sensor models are planar).

    Raises
    ------
    ConfigurationError
        Naming the option and its value, what the command needs and a model
        that has it.
    """
    system = system_from_args(args)
    given = model_option(args)
    if getattr(args, "file", None) is not None:  # a file: say which system it holds
        given += f" ({system.name!r})"
    if planar and not system.planar:
        raise ConfigurationError(
            f"{given} is a spatial system; {command} runs the perturbed truth "
            "and the real actuator and sensor models, which are planar only: give a planar "
            "model with cables, e.g. --model paper_planar")
    if system.n_c == 0:
        raise ConfigurationError(
            f"{given} has no cables; {command} compares a system with cables "
            "with its cable-free version: give a model with cables, e.g. --model paper_planar")
    return system


def task_direction(args: argparse.Namespace, system: HCTSystem) -> list[float]:
    """The ``--direction`` s of the task force (capability, workspace): n_e numbers, not all 0.

    Parameters
    ----------
    args : argparse.Namespace
        With ``direction`` (a list of :data:`DIRECTION` numbers, or None).
    system : HCTSystem
        The system, for ``n_e``.

    Returns
    -------
    list of float
        The direction as given (it is normalised where it is used), or the
        default "up" (``0 -1`` planar, ``0 0 -1`` spatial: z points down).

    Raises
    ------
    ConfigurationError
        For a wrong count or the zero vector, naming the value and an example.
    """
    up = [0.0] * (system.n_e - 1) + [-1.0]
    if args.direction is None:
        return up
    s = [float(v) for v in args.direction]
    if len(s) != system.n_e or not any(s):
        raise ConfigurationError(
            f"--direction {' '.join(f'{v:g}' for v in s)} must be {system.n_e} numbers for "
            f"{system.name} (n_e = {system.n_e}), not all zero; e.g. "
            f"{' '.join(f'{v:g}' for v in up)} (up: z points down)")
    return s


def run_length(args: argparse.Namespace) -> float:
    """The simulated time of each run [s] from ``--duration`` (and ``--control-rate``), checked.

    A run has at most :data:`hctctrl.sim.config.MAX_TICKS` control ticks and at least
    one; :class:`hctctrl.sim.config.SimConfig` refuses more or less too, but names its
    fields (``dt``), so the command line checks first and names the options.
    Without ``--control-rate`` (campaign, sweep-force) the rate is the
    configuration's.

    Parameters
    ----------
    args : argparse.Namespace
        With ``duration`` [s] (None: the default run) and, optionally,
        ``control_rate`` [Hz].

    Returns
    -------
    float
        The duration of each run [s].

    Raises
    ------
    ConfigurationError
        Naming ``--duration`` (and ``--control-rate``), the tick count and the
        longest or shortest duration allowed.
    """
    from hctctrl.sim.config import MAX_TICKS, SimConfig

    base = SimConfig()
    total = base.total_time() if args.duration is None else float(args.duration)
    rate = getattr(args, "control_rate", None)
    hz = 1.0 / base.dt if rate is None else float(rate)
    given = (f"--duration {total:g} s" if args.duration is not None
             else f"the default duration ({total:g} s)")
    at = f"at --control-rate {hz:g} Hz" if rate is not None else f"at the {hz:g} Hz control rate"
    n = total * hz
    if n > MAX_TICKS:
        raise ConfigurationError(
            f"{given} {at} is {n:.3g} control ticks, more than a run's {MAX_TICKS:.0e}; give "
            f"--duration {MAX_TICKS / hz:g} or less"
            + (" or a lower --control-rate" if rate is not None else ""))
    if round(n) < 1:
        raise ConfigurationError(
            f"{given} {at} is shorter than one control period ({1.0 / hz:g} s); give "
            f"--duration {1.0 / hz:g} or more" + (" or a higher --control-rate" if rate is not None
                                                   else ""))
    return total


def add_model_args(p: argparse.ArgumentParser, default: str | None = "paper_planar",
                   default_text: str | None = None) -> None:
    """``--model NAME | --file FILE``, the same in every subcommand.

    ``default=None`` with ``default_text`` (e.g. ``"the study file's model"``):
    neither option given leaves both None, and the help says ``default_text``.
    """
    from hctctrl import models

    g = p.add_mutually_exclusive_group()
    g.add_argument("--model", default=default, metavar="NAME",
                   help=f"built-in model: {', '.join(sorted(models.BUILTIN))} "
                        f"(default {default_text or default})")
    g.add_argument("--file", metavar="FILE",
                   help="a system description .toml file (instead of --model)")


#: The names ``--perturb`` takes (:data:`hctctrl.sim.truth.PERTURBATIONS`, for the help
#: without importing the simulator; a test checks they agree).
PERTURB_NAMES = ("vehicle.volume", "vehicle.mass", "vehicle.added_mass", "vehicle.damping",
                 "links.volume", "links.mass", "thruster_gain", "cable.stiffness")


def add_perturb_arg(p: argparse.ArgumentParser, truth: str) -> None:
    """``--perturb NAME=FACTOR`` (repeatable), checked by the command before anything is built.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    truth : str
        What the factors multiply in this command (the end of the help).
    """
    p.add_argument("--perturb", action="append", default=[], metavar="NAME=FACTOR",
                   help="a specific plant error: multiply the truth's NAME by FACTOR (> 0) in "
                   "the plant only (the controller, the filter and the allocator keep the "
                   f"nominal system); NAME one of {', '.join(PERTURB_NAMES)}. Repeatable, one "
                   "per NAME, e.g. --perturb vehicle.volume=0.96 --perturb thruster_gain=0.9; "
                   f"{truth}; recorded in the summary's truth")


def add_supervisor_arg(p: argparse.ArgumentParser) -> None:
    """``--no-supervisor``: run the controller without the supervisor (on by default).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("--no-supervisor", action="store_true",
                   help="run without the supervisor (hctctrl.sim.supervisor: lowers the force "
                   "set-point to what fits, gives up contact in a controlled way, allocator "
                   "priorities attitude and depth first; on by default)")
