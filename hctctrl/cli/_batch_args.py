"""The options of the studies (``--scheduler``, ``--workers``) and of batches of runs."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import TYPE_CHECKING

from hctctrl.cli._arg_types import DURATION, SEED, WORKERS, output_dir
from hctctrl.cli._systems import add_perturb_arg, add_supervisor_arg
from hctctrl.exceptions import ConfigurationError, HCTError

if TYPE_CHECKING:
    from hctctrl.sim.supervisor import SupervisorParams


def add_study_args(p: argparse.ArgumentParser) -> None:
    """``--out DIR --scheduler --workers --no-progress`` of the Dask studies (workspace, design).

    Read back with :func:`study_scheduler` (then :func:`require_study_engine`); the
    outputs go into ``--out`` as a set (:func:`staging`, :func:`commit_with_json`).
    """
    p.add_argument("--out", required=True, type=output_dir, metavar="DIR",
                   help="output directory (created if needed; the set of an earlier run there "
                   "is replaced as a whole)")
    p.add_argument("--scheduler", default="local",
                   help="local (a LocalCluster of worker threads), processes (worker "
                   "processes), synchronous (this process, no Dask) or a scheduler address "
                   "tcp://HOST:PORT")
    p.add_argument("--workers", type=WORKERS, default=None,
                   help="workers of a local cluster (default: the number of cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def study_scheduler(args: argparse.Namespace) -> str:
    """The ``--scheduler`` of :func:`add_study_args`, checked by name only (nothing imported).

    Raises
    ------
    HCTError
        For a scheduler that is neither a known name nor an address (the
        class of :func:`hctctrl.studies.engine.check_scheduler`), naming
        ``--scheduler``, the value and the choices.
    """
    from hctctrl.studies.engine import SCHEDULERS, check_scheduler

    text = args.scheduler
    try:
        check_scheduler(text)
        if text not in SCHEDULERS:
            _check_address(text)
        return text
    except HCTError as exc:  # the API's message names its argument, scheduler
        raise type(exc)(f"--scheduler {text!r} is not one of {', '.join(SCHEDULERS)} "
                        "nor an address like tcp://host:8786; e.g. --scheduler synchronous (this "
                        "process, no Dask)") from None


#: The schemes of a Dask scheduler address.
ADDRESS_SCHEMES = ("tcp", "tls", "ucx", "inproc")


def _check_address(text: str) -> None:
    """``[SCHEME://]HOST[:PORT]`` with a known scheme, a host and a port 1-65535 (HCTError)."""
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    host, colon, port = rest.rpartition(":") if ":" in rest else (rest, "", "")
    if (scheme not in ADDRESS_SCHEMES or not host or "/" in rest
            or (colon and not (port.isdigit() and 1 <= int(port) <= 65535))):
        raise ConfigurationError(f"scheduler address {text!r}")


def require_study_engine(scheduler: str) -> None:
    """Dask, unless ``scheduler`` is ``synchronous``; checked after the cheap checks.

    Raises
    ------
    EngineNotAvailable
        When Dask, the ``scale`` extra, is not installed; the message names
        the fix.
    """
    if scheduler != "synchronous":
        from hctctrl.studies.engine import require_dask

        require_dask()


def add_batch_args(p: argparse.ArgumentParser) -> None:
    """``--out DIR | --resume DIR --seed S --duration S --no-progress --no-figures``, more.

    Also ``--perturb NAME=FACTOR`` and ``--no-supervisor`` (every run of the
    batch has the supervisor unless it is given, as ``simulate``'s).

    The options of a batch of runs (``campaign``, ``sweep-force``); its journal
    and ``--resume`` are :mod:`hctctrl.cli._journal`'s, where its runs are made
    (``--scheduler``, ``--workers``) :mod:`hctctrl.cli._batch`'s.
    """
    p.add_argument("--out", type=output_dir, default=None, metavar="DIR",
                   help="output directory (created if needed); each finished run is kept there "
                   "as it completes (STEM.partial.jsonl) until the set is written")
    p.add_argument("--resume", type=output_dir, default=None, metavar="DIR",
                   help="continue the interrupted batch of --out DIR: its settings, the runs it "
                   "has not made yet, the set written there")
    p.add_argument("--seed", type=SEED, default=0, help="(first) seed")
    p.add_argument("--duration", type=DURATION, default=None,
                   metavar="S", help="simulated time per run [s] (default: one lap, 50 s)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="skip the figure")
    add_perturb_arg(p, "they multiply each run's random draw of the truth")
    add_supervisor_arg(p)


def batch_supervisor(args: argparse.Namespace) -> SupervisorParams | None:
    """The supervisor of every run of a batch: ``SupervisorParams()``; None: ``--no-supervisor``.

    Parameters
    ----------
    args : argparse.Namespace
        With ``no_supervisor``.
    """
    if args.no_supervisor:
        return None
    from hctctrl.sim.supervisor import SupervisorParams

    return SupervisorParams()


def batch_defaults(p: argparse.ArgumentParser, settings: Sequence[str]) -> dict[str, object]:
    """The parser's defaults of ``settings``, converted by their types as argparse does.

    ``--resume`` tells an option given on the command line from its default
    by them (:func:`hctctrl.cli._journal.open_journal`).
    """
    out: dict[str, object] = {}
    for action in p._actions:
        if action.dest in settings:
            value = action.default
            if isinstance(value, str) and callable(action.type):
                value = action.type(value)
            out[action.dest] = value
    return out
