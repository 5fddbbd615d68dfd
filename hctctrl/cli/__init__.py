"""The ``hctctrl`` command line: one module per subcommand.

This is the only package of the library that may import :mod:`sim`, and the
only one that prints. A subcommand module defines ``register(sub)``, which adds
its parser and sets ``func``; add new ones to :data:`SUBCOMMANDS`.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from hctctrl.exceptions import HCTError

#: Subcommand modules of :mod:`hctctrl.cli`, in the order ``--help`` lists them.
SUBCOMMANDS = ("model_cmd", "capability_cmd", "simulate_cmd")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``hctctrl`` command."""
    parser = argparse.ArgumentParser(
        prog="hctctrl",
        description="Hybrid cable-thruster UVMS: model, force capability, closed-loop demo.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMANDS:
        importlib.import_module(f"hctctrl.cli.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hctctrl`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except HCTError as exc:
        print(f"hctctrl {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        sys.stderr.close()
        return 0
