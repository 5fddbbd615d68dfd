"""The ``hctctrl`` command line: one module per subcommand.

This is the only package of the library that may import :mod:`sim`, and the
only one that prints. A subcommand module defines ``register(sub)``, which adds
its parser and sets ``func``; add new ones to :data:`SUBCOMMANDS`.

Errors end in one line on stderr, ``hctctrl <command>: error: ...``, and a
non-zero exit status (a traceback only with ``--debug``, before or after the
subcommand):

====  ==========================================================================
2     bad input: a bad option value (argparse) or any
      :class:`~hctctrl.exceptions.HCTError` (bad model file, bad parameter,
      :class:`~hctctrl.exceptions.ConfigurationError`, ...), before any work
1     an operating-system error on an input or output path (missing, not
      writable, disk full, ...)
3     ``simulate``, ``campaign``: a run diverged; ``sweep-force``: a run diverged
      at a force its force set allows (F <= alpha_M predicted; above it, failing
      is what the sweep looks for). The outputs are written and say which.
70    an unexpected exception: a bug in hctctrl; rerun with ``--debug`` and report it
130   interrupted (Ctrl-C); ``serve`` ends with 0 on Ctrl-C or SIGTERM (that is how a
      node is stopped)
====  ==========================================================================

Help texts show each option's default (:class:`HelpFormatter`).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
from collections.abc import Sequence
from typing import Any, NoReturn

from hctctrl import __version__
from hctctrl.exceptions import HCTError

#: Subcommand modules of :mod:`hctctrl.cli`, in the order ``--help`` lists them.
SUBCOMMANDS = ("model_cmd", "capability_cmd", "simulate_cmd", "export_mjcf_cmd", "import_cmd",
               "export_tam_cmd", "export_c_cmd", "campaign_cmd", "workspace_cmd", "design_cmd",
               "sweep_force_cmd", "serve_cmd")

#: Exit statuses (see the module docstring; EXIT_DIVERGED = 3 is in ``_outputs``).
EXIT_INPUT, EXIT_OS, EXIT_BUG, EXIT_INTERRUPTED = 2, 1, 70, 130


class HelpFormatter(argparse.HelpFormatter):
    """Appends ``(range: ...)`` and ``(default: ...)`` to an option's help.

    The range is the ``range_text`` of the option's type (the argparse types
    of :mod:`hctctrl.cli._arg_types`). The default is left out when the help
    already names it, and for flags (``store_true``) and options whose
    default is ``None`` or empty (a repeatable option's ``[]``).
    """

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        allowed = getattr(action.type, "range_text", None)
        if allowed and "range" not in text.lower():
            text = f"{text} (range: {allowed})"
        default = action.default
        if (
            "default" in text.lower()
            or default is None
            or default is argparse.SUPPRESS
            or isinstance(default, bool)
            or (isinstance(default, (list, tuple)) and not default)
            or not action.option_strings
            or action.nargs == 0
        ):
            return text
        shown = " ".join(map(str, default)) if isinstance(default, (list, tuple)) else default
        return f"{text} (default: {str(shown).replace('%', '%%')})"


class Parser(argparse.ArgumentParser):
    """An ArgumentParser with :class:`HelpFormatter` whose errors are one line.

    Subparsers inherit both. A bad option value ends in
    ``hctctrl <command>: error: argument --x: ... (see hctctrl <command> --help)``
    and exit status 2.

    Parameters
    ----------
    *args
        Passed to :class:`argparse.ArgumentParser`.
    **kwargs
        Passed to :class:`argparse.ArgumentParser` (``formatter_class`` defaults
        to :class:`HelpFormatter`).
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None,
    ) -> tuple[argparse.Namespace, list[str]]:
        """As argparse's, but an unrecognized argument is an error of this parser.

        argparse hands a subcommand's unknown options up to the top parser,
        whose message then names ``hctctrl`` and its ``--help``; here the
        subcommand's own parser refuses them (``hctctrl model: error:
        unrecognized arguments: --x (see 'hctctrl model --help')``).

        Parameters
        ----------
        args : Sequence[str] | None, optional
            Arguments; None: ``sys.argv[1:]``.
        namespace : argparse.Namespace | None, optional
            Namespace to fill; None: a new one.
        """
        ns, extra = super().parse_known_args(args, namespace)
        if extra:
            self.error(f"unrecognized arguments: {' '.join(extra)}")
        return ns, extra

    def error(self, message: str) -> NoReturn:
        """Print one line and exit with status 2.

        Parameters
        ----------
        message : str
            What is wrong.
        """
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``hctctrl`` command."""
    parser = Parser(
        prog="hctctrl",
        description="Hybrid cable-thruster UVMS: model, force capability, closed-loop demo.",
    )
    parser.add_argument("--debug", action="store_true",
                        help="show the full traceback of an error")
    parser.add_argument("--version", action="version", version=f"hctctrl {__version__}",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for name in SUBCOMMANDS:
        importlib.import_module(f"hctctrl.cli.{name}").register(sub)
    for p in sub.choices.values():  # ``hctctrl CMD --debug`` works too
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show the full traceback of an error")
    return parser


def _os_message(exc: OSError) -> str:
    what = exc.strerror or str(exc) or type(exc).__name__
    names = [n for n in (exc.filename, exc.filename2) if n is not None]
    return f"{what}: " + " -> ".join(repr(str(n)) for n in names) if names else what


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hctctrl`` console script; returns the exit status.

    As the console script (``argv`` None), Ctrl-C is ignored once the command
    has ended: its outputs and its last line are out and its status is
    decided, and a Ctrl-C during the interpreter's teardown (joining threads,
    exit handlers) ended it silently with 130 or with a traceback. Called with
    ``argv`` (tests, embedding), SIGINT is left as it is.

    Parameters
    ----------
    argv : Sequence[str] | None, optional
        Arguments (without the program name); None: ``sys.argv[1:]``.
    """
    try:
        return _main(argv)
    finally:
        if argv is None:
            _ignore_sigint()


def _ignore_sigint() -> None:
    """SIGINT ignored from now on (main thread only; elsewhere Python refuses)."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _main(argv: Sequence[str] | None = None) -> int:
    """The body of :func:`main`.

    Everything, the imports of the subcommands and the parsing included, runs
    inside the error handling, so Ctrl-C at any moment after the interpreter
    has started ``hctctrl`` ends in one line and status 130 (``import hctctrl``
    itself loads nothing heavy, see :mod:`hctctrl`).

    Parameters
    ----------
    argv : Sequence[str] | None, optional
        Arguments (without the program name); None: ``sys.argv[1:]``.
    """
    where, debug = "hctctrl", "--debug" in (sys.argv[1:] if argv is None else argv)

    def fail(message: str, status: int) -> int:
        if debug:
            traceback.print_exc()
        print(f"{where}: error: {' '.join(message.split())}", file=sys.stderr)
        return status

    try:
        from hctctrl.cli._outputs import forget_commits

        forget_commits()  # an earlier main() in this process (tests) committed its own set
        from hctctrl.cli._kernels import say_first_run

        say_first_run(sys.argv[1:] if argv is None else list(argv))  # before numpy is imported
        if not (sys.argv[1:] if argv is None else list(argv)):  # bare hctctrl: the help
            build_parser().print_help()
            return EXIT_INPUT  # a command is missing: a usage error, as argparse's
        args = build_parser().parse_args(argv)
        debug = bool(getattr(args, "debug", False))
        where = f"hctctrl {args.command}"
        return int(args.func(args))
    except HCTError as exc:
        return fail(str(exc), EXIT_INPUT)
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        sys.stderr.close()
        return 0
    except OSError as exc:
        return fail(_os_message(exc), EXIT_OS)
    except MemoryError:
        return fail("out of memory; try a smaller problem (fewer actuators or points)",
                    EXIT_OS)
    except KeyboardInterrupt:
        from hctctrl.cli._outputs import interrupted_after_commit

        after = interrupted_after_commit(where.removeprefix("hctctrl").strip() or "hctctrl")
        if after is not None:  # the new set is in place: say so, not "interrupted" alone
            print(after, file=sys.stderr)
            return EXIT_INTERRUPTED
        return fail("interrupted", EXIT_INTERRUPTED)
    except Exception as exc:  # a bug: one line, the traceback on request
        return fail(
            f"internal error {type(exc).__name__}: {exc} (this is a bug in hctctrl; rerun with "
            "--debug for the traceback and report it)", EXIT_BUG,
        )
