"""``hctctrl simulate``: the closed-loop circular force-contact task (the main demo).

Every option is checked before anything runs (argparse types of
:mod:`hctctrl.cli._systems`, then :class:`hctctrl.sim.config.SimConfig`, the output
paths and the solver name): a bad value ends in one line and exit status 2.
The outputs are written as a set, atomically (:mod:`hctctrl.sim.outputs`): Ctrl-C
during the run or the writing leaves the previous outputs as they were and
exits with status 130 and a one-line "interrupted" message.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from hctctrl.allocation.baselines import METHODS
from hctctrl.cli._arg_types import (
    CONTROL_RATE,
    CURRENT,
    DURATION,
    FORCE,
    SEED,
    SETTLE,
    int_in,
    output_dir,
    output_file,
)
from hctctrl.cli._outputs import EXIT_DIVERGED, progress_bar
from hctctrl.cli._systems import (
    add_model_args,
    add_perturb_arg,
    add_supervisor_arg,
    description_from_args,
    run_length,
)
from hctctrl.exceptions import ConfigurationError, SolverNotAvailable
from hctctrl.model.description import SystemDescription
from hctctrl.model.system import HCTSystem

#: Exit status of an interrupted run (as :mod:`hctctrl.cli` uses for Ctrl-C).
_INTERRUPTED = 130


def record_file(text: str) -> Path:
    """An argparse type: a ``.npz`` file that can be created (``output_file``).

    Parameters
    ----------
    text : str
        The option's value (a file path).
    """
    return output_file(".npz")(text)


#: The honest models (perturbed truth, real actuators, navigation sensors) are planar;
#: a spatial run defaults to the idealised ones.
_HONEST = {"truth": "perturbed", "actuators": "real", "sensors": "navigation"}
_IDEAL = {"truth": "nominal", "actuators": "lag", "sensors": "ideal"}


def _models(args: argparse.Namespace, planar: bool) -> dict[str, str]:
    """``--truth/--actuators/--sensors`` resolved: honest for planar, ideal for spatial.

    With ``--perturb`` the truth defaults to ``nominal`` (the nominal system
    with those factors only); ``--truth perturbed`` puts them on top of the draw.
    """
    chosen = {k: getattr(args, k) for k in _HONEST}
    if getattr(args, "perturb", None):
        if not planar:
            raise ConfigurationError(f"--perturb {args.perturb[0]}: the truth plant is planar "
                                     "only; a spatial system runs the nominal truth: drop "
                                     "--perturb")
        if chosen["truth"] is None:
            chosen["truth"] = "nominal"
    if planar:
        return {k: v if v is not None else _HONEST[k] for k, v in chosen.items()}
    for k, v in chosen.items():
        if v is not None and v != _IDEAL[k]:
            raise ConfigurationError(f"--{k} {v}: the {_HONEST[k]} model is planar only; a "
                                     f"spatial system runs with --{k} {_IDEAL[k]}")
    return dict(_IDEAL)


# The demo's default task force [N]: the paper system's cable-free version sustains about 169 N
# in closed loop (``hctctrl sweep-force``, docs/results/) and the
# HCT one about 875 N, so at 300 N one holds the task and the other visibly cannot. The
# paper's own 150 N task is one flag away (``--force 150``); there both systems hold it once
# the posture is re-planned, so it does not show the cables' point.
DEMO_FORCE = 300.0


def _is_demo(args: argparse.Namespace) -> bool:
    """True for the demo: the built-in paper system (no ``--file``; ``--model`` unset or paper)."""
    return getattr(args, "file", None) is None and getattr(args, "model", None) in (
        None, "paper_planar")


def _config(args: argparse.Namespace, planar: bool = True) -> Any:
    """The run's :class:`hctctrl.sim.config.SimConfig` (ConfigurationError on a bad combination).

    The task force is ``--force``; without it, :data:`DEMO_FORCE` on the
    built-in paper system (the demo) and the configuration's own 150 N (the
    paper's task) on any other system.
    """
    from hctctrl.sim.config import SimConfig
    from hctctrl.sim.environment import ContactParams, CurrentParams
    from hctctrl.sim.supervisor import SupervisorParams
    from hctctrl.sim.truth import parse_perturbations

    models = _models(args, planar)

    overrides: dict[str, Any] = {
        "seed": args.seed, "solver": args.solver, "allocator": args.allocator,
        "dt": 1.0 / args.control_rate,
        "substeps": args.plant_substeps, "integrator": args.integrator, "plant": args.plant,
        "current": CurrentParams(amplitude=args.current_variation), "settle": args.settle,
        "duration": args.duration, "truth": models["truth"],
        "actuator_model": models["actuators"], "sensor_model": models["sensors"],
        "perturb": parse_perturbations(args.perturb),
        "supervisor": None if args.no_supervisor else SupervisorParams(),
        "cable_model": getattr(args, "cable_model", "straight"),
    }
    force = args.force
    if force is None and _is_demo(args):
        force = DEMO_FORCE
    if force is not None:
        overrides["contact"] = ContactParams(force=force)
    return SimConfig(**overrides)


def _check_options(args: argparse.Namespace) -> list[Any]:
    """Every check of the options that needs no system, allocator or run; the parsed faults.

    Run first by :func:`cmd_simulate`, so a bad value is refused in the time
    the imports take, before the system is built and the allocator compiled.
    Each message names the option as typed, its value and the fix.

    Returns
    -------
    list of hctctrl.sim.faults.FaultSpec
        The ``--fault`` values, parsed (their actuator names are checked once
        the system is known).

    Raises
    ------
    ConfigurationError
        A malformed or repeated ``--fault``, one at or after the end of the
        run, ``--solver`` without ``--allocator qp``, ``--video`` without
        ``--plant mujoco``, ``--frames`` without ``--video``, a malformed,
        unknown, repeated or non-positive ``--perturb``, a run of more
        than ``MAX_TICKS`` ticks or less than one, ``--settle`` not before
        the end.
    SolverNotAvailable
        A ``--solver`` that is not available here (the API's error class), or
        no writer for the ``--video`` clip's suffix.
    """
    from hctctrl.sim.faults import FaultSpec
    from hctctrl.sim.truth import parse_perturbations

    parse_perturbations(args.perturb)
    faults = [FaultSpec.parse(f, label="--fault") for f in args.fault]
    if len({f.name for f in faults}) < len(faults):
        raise ConfigurationError(f"--fault {' --fault '.join(args.fault)}: an actuator breaks "
                                 "once; give one --fault per actuator")
    if args.solver is not None:
        if args.allocator != "qp":
            raise ConfigurationError(f"--solver {args.solver} applies to --allocator qp only; "
                                     f"--allocator {args.allocator} solves no QP: drop --solver")
        check_solver_option(args.solver)
    if args.video is not None and args.plant != "mujoco":
        raise ConfigurationError(f"--video {args.video} renders MuJoCo's scene: add --plant "
                                 "mujoco")
    if args.video is not None:  # the clip is written at the end of the run: its writer now
        from hctctrl.sim.render import require_video_writer

        require_video_writer(args.video, "--video")
    if args.frames is not None and args.video is None:
        raise ConfigurationError(f"--frames {args.frames} saves frames of the video: add "
                                 "--video FILE (and --plant mujoco)")
    total = run_length(args)
    if args.settle is not None and args.settle >= total:
        raise ConfigurationError(f"--settle {args.settle:g} s is not before the end of the "
                                 f"run ({total:g} s): give --settle below the duration")
    for f in faults:
        if f.time >= total:  # it would never happen: a slip, not an experiment
            raise ConfigurationError(
                f"--fault {f.name}@{f.time:g} is at or after the end of the run "
                f"({total:g} s), so it would never happen; give a time below "
                "the duration or a longer --duration")
    return faults


def _check_fault_names(faults: list[Any], described: SystemDescription,
                       which: str | None) -> None:
    """Each ``--fault``'s actuator is one of the system's, and of the system that runs.

    Parameters
    ----------
    faults : list of hctctrl.sim.faults.FaultSpec
        The parsed ``--fault`` values.
    described : SystemDescription
        The system's description (read, not built).
    which : str or None
        ``--only``'s system (``"hct"``, ``"cable_free"``) or None for both.

    Raises
    ------
    ConfigurationError
        An actuator the system has not, or a cable's fault when only the
        cable-free system runs.
    """
    names = ([t.name for t in described.thrusters] + [c.name for c in described.cables]
             + [j.name for j in described.joints])
    cables = {c.name for c in described.cables}
    for f in faults:
        if f.name not in names:
            raise ConfigurationError(f"--fault {f.name}@...: no actuator {f.name!r}; use one of "
                                     f"{names}")
        if which == "cable_free" and f.name in cables:
            raise ConfigurationError(f"--fault {f.name}@{f.time:g}: --no-cables runs the "
                                     f"cable-free system only, which has no {f.name}; drop "
                                     "--no-cables or the fault")


def check_solver_option(name: str) -> str:
    """``--solver NAME``: a QP backend available here (:class:`SolverNotAvailable` if not).

    Checked by name against :func:`hctctrl.allocation.backends.available_backends`,
    without building a backend; the message names ``--solver`` (the API's
    says ``solver = ``).

    Parameters
    ----------
    name : str
        The ``--solver`` value.
    """
    from hctctrl.allocation.backends import available_backends

    names = available_backends()
    if name not in names:
        raise SolverNotAvailable(
            f"--solver {name!r} is not available here; give one of {', '.join(names)} "
            "(daqp, proxsuite and osqp come with hctctrl; more qpsolvers backends with pip "
            "install 'hctctrl[benchmark]')")
    return name


def fault_lines(results: list[Any]) -> list[str]:
    """One line per fault of each run: when it broke, when the loop was told, the set-point.

    Parameters
    ----------
    results : list of RunResult
        The runs (their summaries' ``faults``).
    """
    lines = []
    for r in results:
        for rep in r.summary.get("faults", []):
            told = rep.get("told_at_s")
            how = (f"told at {told:.3f} s ({rep.get('told_by') or 'report'})" if told is not None
                   else "never told (the run ended first)")
            if rep.get("detection_delay_s") is not None and rep.get("told_by") != "report":
                how += f", detected {rep['detection_delay_s']:.3f} s after the break"
            before = rep.get("force_setpoint_before_N")
            after = rep.get("force_setpoint_after_N")
            if before is None or after is None or after == before:
                point = f"force set-point kept at {before:g} N" if before is not None else ""
            else:
                point = f"force set-point {before:g} -> {after:.1f} N from {told:.3f} s"
            lines.append(f"{r.label}: fault {rep['actuator']}: broken at "
                         f"{rep['broken_at_s']:.3f} s, {how}" + (f"; {point}" if point else ""))
    return lines


def cmd_simulate(args: argparse.Namespace) -> int:
    """Run the closed-loop circular force-contact task (see :mod:`sim`).

    Ctrl-C before the outputs are in place (during the imports, the checks,
    the runs or the staged writing) ends with one line saying that the
    previous outputs are as they were; after, with the generic
    line of :func:`hctctrl.cli.main` saying that the new set is complete.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    written: list[Path] = []
    video: list[Path] = []
    try:
        return _simulate(args, written, video)
    except KeyboardInterrupt:
        from hctctrl.cli._outputs import committed

        if written or committed():  # the new set is in place: main() says so
            raise
        what = (f"only the video {str(video[0])!r} was written" if video
                else "nothing was written")
        print(f"hctctrl simulate: error: interrupted; {what}, the outputs in "
              f"{str(args.out)!r} are those of before", file=sys.stderr)
        return _INTERRUPTED


def _simulate(args: argparse.Namespace, written: list[Path], video_written: list[Path]) -> int:
    """The body of :func:`cmd_simulate`.

    ``written`` receives the outputs once they are in place, ``video_written``
    the clip once it is (it is written at the end of the first run).
    """
    faults = _check_options(args)  # everything that needs no system, before it is built
    described = description_from_args(args)  # read, not built: the fault names checked now
    _check_fault_names(faults, described, args.which)
    from hctctrl.cli._kernels import COMPILING, said_or_cold

    if said_or_cold():  # a minute of silence otherwise (numba compiles, nothing is printed)
        print(COMPILING, file=sys.stderr, flush=True)
    from hctctrl.allocation.baselines import make_allocator
    from hctctrl.sim.runner import run, write_outputs

    hct = HCTSystem(described)
    components = None
    if not hct.planar:  # the spatial task: a horizontal circle, pressing up
        from hctctrl.sim.components import spatial_components

        components = spatial_components()
    config = _config(args, hct.planar)
    if config.plant == "mujoco":
        from hctctrl.sim.plants.mujoco import import_mujoco

        if args.video is not None:  # MuJoCo picks its GL backend when first imported
            os.environ.setdefault("MUJOCO_GL", "egl")
        import_mujoco()  # missing: one line saying what to install, before any run
        if args.video is not None:  # no OpenGL backend: said now, not after the run
            from hctctrl.sim.render import require_renderer

            require_renderer()
    # the one expensive check (numba compiles the allocator on a cold cache), so the last:
    # an allocator this system cannot have (size guard, backend) fails now, not in the run
    make_allocator(config.allocator, hct, config.solver)
    from hctctrl.sim.faults import FaultHook

    out = Path(args.out)
    if (out / "summary.json").exists():
        print(f"note: {out / 'summary.json'} exists; this run replaces the outputs of the "
              "earlier one when it has finished (they stay as they are if it is interrupted)",
              file=sys.stderr)
    if config.total_time() <= config.settle_time():
        print(f"note: the run ({config.total_time():g} s) ends before the "
              f"{config.settle_time():g} s settling time, so the error metrics will be empty "
              "(null); give --settle S with S below the duration to measure them",
              file=sys.stderr)
    systems = []
    if args.which in (None, "hct"):
        systems.append(("hct", hct))
    if args.which in (None, "cable_free"):
        systems.append(("cable_free", hct.without_cables()))
    results = []
    video = None
    for label, sysm in systems:
        hooks: list[Any] = []
        mine = [f for f in faults if f.name in sysm.actuator_names]
        if len(mine) < len(faults):
            print(f"note: {label} has no {', '.join(f.name for f in faults if f not in mine)}"
                  "; that fault is left out of its run", file=sys.stderr)
        if mine:
            hooks.append(FaultHook(mine))
        if args.video is not None and video is None:  # the first system's run
            from hctctrl.sim.render import VideoRecorder

            video = VideoRecorder(args.video, frames_dir=args.frames)
            hooks.append(video)
        with progress_bar(config.n_ticks(), f"simulate {label}", not args.no_progress,
                          unit="tick", rate_after_first=True) as bar:
            results.append(run(sysm, config, label, bar, record=args.record is not None,
                               hooks=hooks, components=components))
        if video is not None and hooks:
            print(f"video ({label}): {video.message}", file=sys.stderr)
            if video.message.startswith("wrote"):
                video_written.append(video.path)
    written += write_outputs(out, results, config, not args.no_figures, args.record)
    s_dir = "(0, -1)" if hct.planar else "(0, 0, -1)"
    print(f"task: {config.contact.force:g} N along s = {s_dir} on a {config.task.radius:g} m "
          f"circle ({config.task.period:g} s per lap), {config.total_time():.1f} s simulated, "
          f"metrics after {config.settle_time():.1f} s; allocator {config.allocator}; "
          f"plant {config.plant}")
    keys = ["status", "verdict", "force_rms_error_N", "position_rms_error_m", "max_force_error_N",
            "infeasible_ticks", "saturated_ticks", "thruster_saturated_ticks",
            "real_time_factor", "allocation_median_us", "alpha_max_min_along_path_N"]
    width = max(len(k) for k in keys)
    print(f"{'':{width}s} " + " ".join(f"{r.label:>14s}" for r in results))
    for key in keys:
        vals = []
        for r in results:
            v = r.summary[key]
            if key == "status":  # the word only; the whole status follows the table
                v = str(v).split(":", 1)[0]
            vals.append(f"{v:>14.4g}" if isinstance(v, float) else f"{str(v):>14s}")
        print(f"{key:{width}s} " + " ".join(vals))
    for r in results:
        print(f"{r.label}: {r.summary['verdict']}: {r.summary['verdict_reason']}")
    for r in results:  # the supervisor's transitions, each with its time and reason
        for tr in r.summary.get("supervisor", {}).get("transitions", []):
            print(f"{r.label}: supervisor at {tr['t_s']:.3f} s: {tr['from']} -> {tr['to']}: "
                  f"{tr['reason']}")
    for line in fault_lines(results):
        print(line)
    for r in results:  # a joint that reached a position limit stopped there
        for stop in r.summary.get("joint_limits", {}).get("stops", []):
            print(f"{r.label}: joint {stop['joint']} stopped at its {stop['side']} limit "
                  f"{stop['limit_rad']:g} rad from t = {stop['first_s']:.3f} s "
                  f"({stop['ticks']} ticks there)")
    diverged = [r for r in results if r.summary["status"] != "completed"]
    for r in diverged:
        print(f"{r.label}: {r.summary['status']} (partial log written)")
    print("wrote " + ", ".join(str(p) for p in written))
    if diverged:
        print(f"hctctrl simulate: {len(diverged)} of {len(results)} runs diverged "
              f"({', '.join(r.label for r in diverged)}); the outputs are written; exit "
              f"status {EXIT_DIVERGED}", file=sys.stderr)
        return EXIT_DIVERGED
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers action of the ``hctctrl`` parser.
    """
    p = sub.add_parser("simulate", help="closed-loop circular force-contact task (main demo)",
                       description="Run the task with and without cables; write summary.json, "
                       "a log per run and figures into --out, as a set (an interrupted run "
                       "leaves the previous set as it was). Exit status: 0 every run completed "
                       "(a run may still miss its task: see infeasible_ticks and the errors), "
                       f"{EXIT_DIVERGED} a run diverged (its partial log and the summary are "
                       "written), 2 a bad option, 130 interrupted.")
    add_model_args(p)
    p.add_argument("--out", required=True, type=output_dir, metavar="DIR",
                   help="output directory (created if needed; the files of an earlier run "
                   "there are replaced, with a note)")
    p.add_argument("--duration", type=DURATION, default=None,
                   metavar="S", help="simulated time [s] (default: hold + ramp + one lap + "
                   "2 s = 50 s; at most 1e6 control ticks)")
    p.add_argument("--settle", type=SETTLE, default=None, metavar="S",
                   help="start of the metrics window [s] (default: hold + ramp + 1 s = 7 s)")
    p.add_argument("--seed", type=SEED, default=0, help="random seed")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--cables", dest="which", action="store_const", const="hct",
                   help="only the HCT system")
    g.add_argument("--no-cables", dest="which", action="store_const", const="cable_free",
                   help="only the cable-free system")
    p.add_argument("--allocator", choices=METHODS, default="qp",
                   help="allocation method: qp (ours, default), pinv-clip (weighted pseudo-inverse "
                   "+ clipping), redistributed (redistributed pseudo-inverse), wls (weighted "
                   "least squares, active set); see hctctrl.allocation.baselines")
    p.add_argument("--solver", default=None,
                   help="QP backend of --allocator qp (default: the allocator's)")
    p.add_argument("--force", type=FORCE, default=None, metavar="N",
                   help=f"task force along s [N] (default {DEMO_FORCE:g} on the built-in "
                   "paper_planar, the demo: more than its cable-free version can hold; 150, "
                   "the paper's task, on other systems and with --force 150)")
    p.add_argument("--control-rate", type=CONTROL_RATE, default=1000.0, metavar="HZ",
                   help="control rate [Hz]")
    # 1000 substeps at 1 kHz is a 1 us plant step: finer than the dynamics ever need
    p.add_argument("--plant-substeps", type=int_in(1, 1000), default=1, metavar="N",
                   help="plant integration steps per control tick")
    p.add_argument("--plant", choices=["lightweight", "mujoco"], default="lightweight",
                   help="plant: lightweight (our equations, default) or mujoco (MuJoCo with "
                   "its fluid model and a real contact; the [mujoco] extra)")
    p.add_argument("--cable-model", choices=["straight", "catenary"], default="straight",
                   help="the plant's cables: straight (the controller's model, default) or "
                   "catenary (a 6 mm steel rope's weight, planar lightweight plant)")
    p.add_argument("--video", type=output_file(".mp4", ".gif"), default=None, metavar="FILE",
                   help="render the first run offscreen to FILE.mp4 or .gif (--plant mujoco; "
                   "needs an OpenGL backend, MUJOCO_GL=egl or osmesa)")
    p.add_argument("--frames", type=output_dir, default=None, metavar="DIR",
                   help="with --video: also save a few frames as PNG in DIR")
    p.add_argument("--integrator", choices=["rk4", "semi_implicit_euler"],
                   default="rk4", help="plant integrator (rk4: compiled, keeps the energy of "
                   "the conservative system; semi_implicit_euler gains about 7 %% in 100 s)")
    p.add_argument("--current-variation", type=CURRENT, default=0.0, metavar="M_S",
                   help="amplitude of a slow (60 s) sinusoidal current variation [m/s]")
    p.add_argument("--fault", action="append", default=[], metavar="NAME@T[:DELAY]",
                   help="break actuator NAME at T [s]; tell the controller after DELAY [s] "
                   "(it re-plans posture and force); without DELAY it is never told. T must "
                   "be before the end of the run. Repeatable, one per actuator, e.g. --fault "
                   "cable_1@20:0.05")
    p.add_argument("--truth", choices=["perturbed", "nominal"], default=None,
                   help="the plant's system: drawn from the documented dispersions with "
                   "--seed, or the controller's nominal model (default: perturbed; nominal "
                   "for a spatial system)")
    add_perturb_arg(p, "the truth is then the nominal system with these factors, unless "
                    "--truth perturbed is also given (then they multiply the random draw)")
    p.add_argument("--actuators", choices=["real", "lag"], default=None,
                   help="thrust map, winches with elastic cables and joint motors (real), "
                   "or first-order lags (default: real; lag for a spatial system)")
    p.add_argument("--sensors", choices=["navigation", "ideal"], default=None,
                   help="USBL, DVL, IMU, depth, encoders and a biased force sensor with a "
                   "disturbance-estimating filter (navigation), or the ideal pose/encoders/force "
                   "(default: navigation; ideal for a spatial system)")
    add_supervisor_arg(p)
    p.add_argument("--record", type=record_file, default=None, metavar="FILE",
                   help="save every allocation problem to this .npz file")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(func=cmd_simulate, which=None)
