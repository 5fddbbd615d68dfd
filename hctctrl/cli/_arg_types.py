"""Argument types of the command line and the physical ranges of its options.

Argument types (``type=`` of ``add_argument``) refuse a bad value while the
command line is parsed, before any work, with one line naming the value and
the fix (argparse adds the option name and exits with status 2):

* :func:`finite_float`, :func:`positive_float`, :func:`non_negative_float` and
  the factory :func:`float_in` (a finite float in a range);
* :func:`positive_int`, :func:`non_negative_int` and the factory :func:`int_in`;
* :func:`output_dir`: a directory that exists or can be created, and is
  writable (probed with a temporary file, which is removed);
* :func:`input_file`: an existing, readable regular file.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from hctctrl._validation import MAX_TASK_FORCE, MAX_TASK_RADIUS


# ------------------------------------------------------------ argument types
def _number(text: str, kind: Callable[[str], float]) -> float:
    try:
        return kind(text)
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(
            f"{text!r} is not {'an integer' if kind is int else 'a number'}"
        ) from None


def _g(x: float) -> str:
    return str(x) if isinstance(x, int) else f"{x:g}"


def _range_text(low: float | None, high: float | None, low_open: bool, unit: str) -> str:
    """``between 0 and 1e+05 N``, ``> 0 and <= 10 s``, ``>= 0``, ... (shown in --help too)."""
    u = f" {unit}" if unit else ""
    if low is not None and high is not None:
        return (f"> {_g(low)} and <= {_g(high)}{u}" if low_open
                else f"between {_g(low)} and {_g(high)}{u}")
    if low is not None:
        return f"{'>' if low_open else '>='} {_g(low)}{u}"
    if high is not None:
        return f"<= {_g(high)}{u}"
    return f"any finite number{u}"


def float_in(
    low: float | None = None, high: float | None = None, *, low_open: bool = False,
    unit: str = "",
) -> Callable[[str], float]:
    """An argparse type: a finite float with ``low <= x <= high`` (``low < x`` if ``low_open``).

    Parameters
    ----------
    low, high : float, optional
        Bounds (None: unbounded on that side).
    low_open : bool
        Exclude ``low`` itself (e.g. a strictly positive rate).
    unit : str
        Unit shown in the message and in ``--help``, e.g. ``"s"``.

    Returns
    -------
    callable
        ``str -> float``, raising :class:`argparse.ArgumentTypeError` with
        ``'X' is out of range; give a number between LOW and HIGH UNIT``. Its
        ``range_text`` attribute is that range, which :class:`HelpFormatter`
        adds to the option's help.
    """
    allowed = _range_text(low, high, low_open, unit)
    u = f" [{unit}]" if unit else ""

    def parse(text: str) -> float:
        x = _number(text, float)
        if not math.isfinite(x):
            raise argparse.ArgumentTypeError(
                f"{text!r} is not finite; give a finite number{u}" if low is None and high is None
                else f"{text!r} is not finite; give a number {allowed}")
        if (low is not None and (x < low or (low_open and x == low))) or \
                (high is not None and x > high):
            raise argparse.ArgumentTypeError(f"{text!r} is out of range; give a number {allowed}")
        return x

    parse.__name__ = "float"
    parse.range_text = allowed  # type: ignore[attr-defined]
    return parse


def int_in(low: int | None = None, high: int | None = None) -> Callable[[str], int]:
    """An argparse type: an integer with ``low <= n <= high`` (None: unbounded).

    The message of a value outside reads ``give an integer between LOW and
    HIGH``; ``range_text`` (shown in ``--help``) is that range.
    """
    allowed = _range_text(low, high, False, "")

    def parse(text: str) -> int:
        n = int(_number(text, int))
        if (low is not None and n < low) or (high is not None and n > high):
            raise argparse.ArgumentTypeError(f"{text!r} is out of range; give an integer "
                                             f"{allowed}")
        return n

    parse.__name__ = "int"
    parse.range_text = allowed  # type: ignore[attr-defined]
    return parse


#: A finite float (``nan``, ``inf`` refused).
finite_float = float_in()


#: A finite float > 0.
positive_float = float_in(0.0, low_open=True)


#: A finite float >= 0.
non_negative_float = float_in(0.0)


#: An integer >= 1.
positive_int = int_in(1)


#: An integer >= 0.
non_negative_int = int_in(0)


#: Largest task / contact force [N] (the reason: hctctrl._validation.MAX_TASK_FORCE).
MAX_FORCE = MAX_TASK_FORCE


#: Task / contact force [N], 0 to :data:`MAX_FORCE`.
FORCE = float_in(0.0, MAX_FORCE, unit="N")


#: Simulated time of a run [s]. Above 1e4 s (almost 3 h) a run is no demo; a run is
#: also limited to SimConfig's MAX_TICKS control ticks (1000 s at 1 kHz).
DURATION = float_in(0.0, 1e4, low_open=True, unit="s")


#: Start of the metrics window [s] (same ceiling as the duration; it must also be
#: before the end of the run, checked once the duration is known).
SETTLE = float_in(0.0, 1e4, unit="s")


#: Control rate [Hz]. Below 1 Hz no loop holds a contact; above 100 kHz the
#: thrusters' and winches' bandwidth (a few Hz) is irrelevant and runs only get slower.
CONTROL_RATE = float_in(1.0, 1e5, unit="Hz")


#: Amplitude of the current variation [m/s], either sign. The strongest ocean
#: currents (the Gulf Stream) are about 2.5 m/s; 5 m/s is twice that.
CURRENT = float_in(-5.0, 5.0, unit="m/s")


#: Random seed: a 32-bit unsigned integer (NumPy takes any, but a longer one is a slip).
SEED = int_in(0, 2**32 - 1)


#: Vehicle depth [m]: below the surface, above the deepest ocean floor (about 11 km).
DEPTH = float_in(0.0, 11_000.0, low_open=True, unit="m")


#: Joint angle [rad]: one turn either way; a larger one is usually degrees typed as radians.
ANGLE = float_in(-2.0 * math.pi, 2.0 * math.pi, unit="rad")


#: Radius of the task circle [m], up to hctctrl._validation.MAX_TASK_RADIUS (its reason).
RADIUS = float_in(0.0, MAX_TASK_RADIUS, low_open=True, unit="m")


#: A component of a direction (it is normalised, only ratios matter); above 1e6 is a slip.
DIRECTION = float_in(-1e6, 1e6)


#: Worker processes of a batch: more than 64 on one machine is beyond its cores.
JOBS = int_in(1, 64)


#: Workers of a local Dask cluster: more than 256 threads or processes on one machine
#: only slow it down (a remote cluster is given by --scheduler tcp://...).
WORKERS = int_in(1, 256)


def output_dir(text: str) -> Path:
    """An argparse type: a directory that exists or can be created, and that is writable.

    Nothing is created: the nearest existing ancestor is probed with a
    temporary file (removed at once). The caller creates the directory when
    it writes (``path.mkdir(parents=True, exist_ok=True)``).
    """
    if not text:
        raise argparse.ArgumentTypeError("'' is not a directory; give an output directory")
    path = Path(text).expanduser()
    probe = path
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        what = "is a file" if probe == path else f"is below {str(probe)!r}, which is a file"
        raise argparse.ArgumentTypeError(f"{text!r} {what}; give a directory")
    try:
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as exc:
        where = "" if probe == path else f" (its parent {str(probe)!r} exists)"
        raise argparse.ArgumentTypeError(
            f"{text!r} is not writable{where}: {exc.strerror or exc}; give a directory you "
            "can write to"
        ) from None
    return path


def output_file(*suffixes: str) -> Callable[[str], Path]:
    """An argparse type: a file name ending in one of ``suffixes`` that can be created.

    Its folder must exist and be writable; nothing is created (the folder is
    probed with a temporary file, removed at once).
    """
    names = " or ".join(suffixes)

    def check(text: str) -> Path:
        path = Path(text).expanduser()
        if path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(f"{text!r} does not end in {names}; give a "
                                             f"{names} file name")
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"{text!r} is a directory; give a {names} file name")
        folder = path.parent
        if not folder.is_dir():
            raise argparse.ArgumentTypeError(f"{text!r}: the folder {str(folder)!r} does not "
                                             "exist; create it or give another path")
        try:
            with tempfile.TemporaryFile(dir=folder):
                pass
        except OSError as exc:
            raise argparse.ArgumentTypeError(
                f"{text!r}: the folder {str(folder)!r} is not writable "
                f"({exc.strerror or exc}); give a path you can write to") from None
        return path

    return check


def input_file(text: str) -> Path:
    """An argparse type: an existing, readable regular file."""
    path = Path(text).expanduser()
    if not path.exists():
        raise argparse.ArgumentTypeError(f"{text!r} does not exist; give the path of a file")
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{text!r} is not a regular file (a directory?); "
                                         "give the path of a file")
    if not os.access(path, os.R_OK):
        raise argparse.ArgumentTypeError(f"{text!r} is not readable; check its permissions")
    try:
        with path.open("rb"):
            pass
    except OSError as exc:
        raise argparse.ArgumentTypeError(f"{text!r} cannot be opened: {exc.strerror or exc}"
                                         ) from None
    return path
