"""What the subcommands write: progress bars, staged output sets, tables and notes on stderr."""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

#: Exit status of ``simulate``, ``campaign`` and ``sweep-force`` when a run the user
#: asked for diverged (the outputs are written); see :mod:`hctctrl.cli`.
EXIT_DIVERGED = 3


@contextmanager
def progress_bar(total: int, desc: str, enable: bool = True, *, unit: str,
                 rate_after_first: bool = False) -> Iterator[Callable[[int], None]]:
    """A ``tqdm`` bar on stderr as an ``update(n)`` callable (a no-op without tqdm).

    Parameters
    ----------
    total : int
        Steps of the whole bar.
    desc : str
        Its label.
    enable : bool
        False: no bar (``--no-progress``).
    unit : str
        What a step is, shown in the bar and its rate (``run``, ``chunk``,
        ``design``, ``point``, ``tick`` of the control loop).
    rate_after_first : bool
        Time the rate (and so the estimate of the time left) from the end of
        the first step on: a loop's first tick compiles its kernels, which
        made the first estimate of a 50 s run read 41 min.
    """
    bar = None
    if enable:
        try:
            from tqdm import tqdm
        except ImportError:  # the bar is a comfort, not a requirement
            bar = None
        else:
            bar = tqdm(total=total, desc=desc, file=sys.stderr, leave=False, unit=unit)
    if bar is None:
        update: Callable[[int], None] = lambda n: None  # noqa: E731
    elif rate_after_first:
        first = [True]

        def update(n: int) -> None:
            bar.update(n)
            if first[0]:
                first[0] = False
                done = bar.n
                bar.reset()  # the clock restarts now; the steps so far count, not in the rate
                bar.initial = bar.n = done
                bar.refresh()

    else:
        update = bar.update
    try:
        yield update
    finally:
        if bar is not None:
            bar.close()


@contextmanager
def staging(out: Path) -> Iterator[Path]:
    """A staging directory inside ``out`` (created), removed with what is left in it.

    Write the outputs there, then :func:`commit` them: an interrupted or
    failed command leaves the previous outputs of ``out`` as they were and no
    partial file.
    """
    out.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=".staging-", dir=out))
    try:
        yield stage
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def commit(stage: Path, out: Path, names: Sequence[str], earlier: Sequence[str] = ()
           ) -> list[Path]:
    """Move ``stage/NAME`` to ``out/NAME`` for each name, in order, with Ctrl-C held back.

    An existing directory of that name is first moved aside into the stage
    (removed with it). Put the file that describes the set last. ``earlier``:
    the files of the set this one replaces; those it has not are removed.

    Returns
    -------
    list of pathlib.Path
        The files at their final places.
    """
    from hctctrl.sim.outputs import replace_set

    replace_set([(stage / name, out / name) for name in names], stage,
                [out / name for name in earlier])
    return [out / name for name in names]


def committed() -> list[Path]:
    """The files of the set put in place last in this command (empty: none).

    Every set is committed by :func:`hctctrl.sim.outputs.replace_set`, which
    records it; a command that never imported that module committed nothing
    (so a Ctrl-C during the imports does not import it).
    """
    outputs = sys.modules.get("hctctrl.sim.outputs")
    return [] if outputs is None else outputs.committed_set()


def forget_commits() -> None:
    """Forget the commits of an earlier command (:func:`hctctrl.cli.main` starts with it)."""
    outputs = sys.modules.get("hctctrl.sim.outputs")
    if outputs is not None:
        outputs.forget_committed_set()


def interrupted_after_commit(command: str) -> str | None:
    """The line of a Ctrl-C after the new set was committed (None: nothing was committed).

    Parameters
    ----------
    command : str
        The subcommand, e.g. ``"campaign"``.
    """
    paths = committed()
    if not paths:
        return None
    return (f"hctctrl {command}: error: interrupted after the new set was written; it is "
            f"complete in {str(paths[-1].parent)!r} ({paths[-1].name} and "
            f"{len(paths) - 1} other file{'s' if len(paths) != 2 else ''})")


def write_result_set(out: Path, stem: str, write_csv: Callable[[Path], Path],
                     figure: Callable[[Path], Path] | None, doc: dict,
                     tables: Sequence[tuple[str, Callable[[Path], Path]]] = ()) -> list[Path]:
    """``STEM.csv``, ``tables``, ``STEM.png`` (unless ``figure`` is None), ``STEM.json`` as a set.

    Staged and committed (:func:`staging`, :func:`commit`), the JSON
    document last, so an interrupted write leaves the previous set.

    Parameters
    ----------
    out : pathlib.Path
        Output directory (created if needed).
    stem : str
        File name stem, e.g. ``"campaign"``.
    write_csv, figure : callable
        ``path -> path`` writers of the table and of the figure.
    doc : dict
        Content of the JSON file.
    tables : sequence of (str, callable)
        ``(file name, path -> path writer)`` of further files of the set
        (e.g. Parquet tables).
    """
    with staging(out) as stage:
        names = [write_csv(stage / f"{stem}.csv").name]
        names += [write(stage / name).name for name, write in tables]
        if figure is not None:
            names.append(figure(stage / f"{stem}.png").name)
        # an earlier set's figure does not stay beside a new set without one
        earlier = [f"{stem}.png"] if (out / f"{stem}.json").exists() else []
        return commit_with_json(stage, out, names, f"{stem}.json", doc, earlier)


def commit_with_json(stage: Path, out: Path, names: Sequence[str], json_name: str,
                     doc: dict, earlier: Sequence[str] = ()) -> list[Path]:
    """Write ``doc`` to ``stage/json_name``, then :func:`commit` ``names`` and it, the JSON last.

    Parameters
    ----------
    stage : pathlib.Path
        The staging directory of :func:`staging`, holding ``names``.
    out : pathlib.Path
        Output directory.
    names : sequence of str
        Files (or directories) already written in ``stage``.
    json_name : str
        Name of the JSON document that describes the set, e.g. ``"design.json"``.
    doc : dict
        Its content.
    earlier : sequence of str, optional
        Files of the set this one replaces, removed unless the new set has them.

    Returns
    -------
    list of pathlib.Path
        The files at their final places, the JSON document last.
    """
    (stage / json_name).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return commit(stage, out, [*names, json_name], earlier)


def note_if_shorter_than_settling(total: float, settle: float) -> None:
    """Say on stderr that runs of ``total`` [s] end before the ``settle`` [s] metrics window.

    Parameters
    ----------
    total: Simulated time of each run [s].
    settle: Start of the metrics window [s].
    """
    if total <= settle:
        print(f"note: each run ({total:g} s) ends before the {settle:g} s settling time, so "
              f"the error metrics will be empty; give --duration above {settle:g} s to "
              "measure them", file=sys.stderr)


def fmt_row(values: Sequence[float], width: int = 8) -> str:
    """Numbers in fixed-width columns with three decimals."""
    return " ".join(f"{v:{width}.3f}" for v in values)
