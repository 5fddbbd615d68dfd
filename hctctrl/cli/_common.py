"""Helpers shared by the subcommands: model selection, progress bar, number checks."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

from hctctrl.exceptions import HCTError
from hctctrl.model.system import HCTSystem, load_system


@contextmanager
def progress_bar(total: int, desc: str, enable: bool = True) -> Iterator[Callable[[int], None]]:
    """A ``tqdm`` bar on stderr as an ``update(n)`` callable (a no-op without tqdm)."""
    bar = None
    if enable:
        try:
            from tqdm import tqdm
        except ImportError:  # the bar is a comfort, not a requirement
            bar = None
        else:
            bar = tqdm(total=total, desc=desc, file=sys.stderr, leave=False, unit="tick")
    try:
        yield (bar.update if bar is not None else (lambda n: None))
    finally:
        if bar is not None:
            bar.close()


def system_from_args(args: argparse.Namespace) -> HCTSystem:
    """The system named by ``--model NAME`` or ``--file FILE`` (default: paper_planar)."""
    from hctctrl import models

    if getattr(args, "file", None):
        return load_system(args.file)
    name = getattr(args, "model", None) or "paper_planar"
    if name not in models.BUILTIN:
        raise HCTError(f"--model {name!r} is unknown; built-in models: {sorted(models.BUILTIN)}")
    return models.BUILTIN[name]()


def fmt_row(values: Sequence[float], width: int = 8) -> str:
    return " ".join(f"{v:{width}.3f}" for v in values)


def add_model_args(p: argparse.ArgumentParser, default: str = "paper_planar") -> None:
    """``--model NAME | --file FILE``, the same in every subcommand."""
    from hctctrl import models

    g = p.add_mutually_exclusive_group()
    g.add_argument("--model", default=default,
                   help=f"built-in model: {', '.join(sorted(models.BUILTIN))} (default {default})")
    g.add_argument("--file", help="a system description .toml file (instead of --model)")


