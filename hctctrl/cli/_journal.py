"""The journal of a batch of runs (``campaign``, ``sweep-force``): kept run by run, resumable.

``OUT/STEM.partial.jsonl`` holds one JSON document per line: first the
settings of the batch (``{"command": ..., "settings": {...}}``), then the row
of each run as it finishes. Ctrl-C or a crash leaves it behind, readable (a
last line cut short is ignored); ``--resume OUT`` reads it, makes the runs
that are missing and commits the set, then removes the journal (the set's
CSV holds every row). A new batch into the same folder is refused while the
journal is there, so it is never overwritten by accident.
"""

from __future__ import annotations

import argparse
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hctctrl.exceptions import ConfigurationError


def journal_path(out: Path, stem: str) -> Path:
    """``OUT/STEM.partial.jsonl``."""
    return Path(out) / f"{stem}.partial.jsonl"


def read_journal(path: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The settings and the rows of a journal; a last line cut short is left out.

    Raises
    ------
    ConfigurationError
        When the first line is not a journal's header.
    """
    lines = path.read_text(encoding="utf-8").splitlines()
    try:
        head = json.loads(lines[0]) if lines else None
    except json.JSONDecodeError:
        head = None
    if not isinstance(head, dict) or "settings" not in head:
        raise ConfigurationError(f"{str(path)!r} is not the journal of an interrupted batch "
                                 "(its first line has no settings); remove it to start anew")
    rows = []
    for i, line in enumerate(lines[1:], start=2):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            if i == len(lines):  # written when the run was stopped: that run is made again
                break
            raise ConfigurationError(f"{str(path)!r}, line {i}, is not a run's row; remove "
                                     "the file to start anew") from None
    return head["settings"], rows


class Journal:
    """Appends each finished run's row to ``path`` (a line, flushed and synced).

    Parameters
    ----------
    path : pathlib.Path
        ``OUT/STEM.partial.jsonl``.
    rows : sequence of dict
        The rows it holds already (a resumed batch).
    header : dict, optional
        A new batch's header: written with the first row, so that a batch
        stopped before any run finished leaves no journal.
    """

    def __init__(self, path: Path, rows: Sequence[dict[str, Any]] = (),
                 header: dict[str, Any] | None = None) -> None:
        self.path = path
        self.rows = list(rows)
        self.header = header

    def __call__(self, row: dict[str, Any]) -> None:
        """Keep ``row`` (one line, on disk before the next run is started)."""
        text = json.dumps(row) + "\n"
        if self.header is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            text = json.dumps(self.header) + "\n" + text
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        self.header = None
        self.rows.append(row)

    def remove(self) -> None:
        """Remove the journal (its set is committed)."""
        self.path.unlink(missing_ok=True)


def open_journal(args: argparse.Namespace, command: str, stem: str,
                 settings: Sequence[str]) -> Journal:
    """The journal of this batch: a new one at ``--out``, or the one of ``--resume DIR``.

    With ``--resume DIR`` the journal's settings are put into ``args`` (so
    the remaining runs are those of the interrupted batch) and ``args.out``
    becomes ``DIR``; a setting given on the command line too must agree.

    Parameters
    ----------
    args : argparse.Namespace
        With ``out``, ``resume``, ``batch_defaults`` (the parser's defaults of
        ``settings``) and each of ``settings``.
    command : str
        The subcommand, in the messages.
    stem : str
        Name stem of the set (``campaign``, ``sweep``).
    settings : sequence of str
        The options that define the batch (its rows), stored in the header.

    Raises
    ------
    ConfigurationError
        Neither ``--out`` nor ``--resume``, both for different folders,
        ``--resume`` of a folder without a journal (or of another command's),
        an option that disagrees with the journal's, or ``--out`` of a folder
        that holds an interrupted batch.
    """
    if getattr(args, "file", None):  # kept and compared as an absolute path
        args.file = str(Path(args.file).resolve())
    if args.resume is None:
        if args.out is None:
            raise ConfigurationError(f"{command} needs --out DIR or --resume DIR (the folder "
                                     "of an interrupted one)")
        path = journal_path(args.out, stem)
        if path.exists():
            _, rows = read_journal(path)
            raise ConfigurationError(
                f"--out {str(args.out)!r} holds an interrupted {command} ({len(rows)} runs "
                f"done, {path.name}): continue it with --resume {args.out}, or remove "
                f"{path.name} to start anew")
        return Journal(path, header={"command": command,
                                     "settings": {k: getattr(args, k) for k in settings}})
    if args.out is not None and Path(args.out).resolve() != Path(args.resume).resolve():
        raise ConfigurationError(f"--out {str(args.out)!r} and --resume {str(args.resume)!r}: "
                                 "a resumed batch is written where it was started; drop --out")
    path = journal_path(args.resume, stem)
    if not path.is_file():
        raise ConfigurationError(f"--resume {str(args.resume)!r}: no interrupted {command} "
                                 f"there (no {path.name}); give the --out folder of one")
    stored, rows = read_journal(path)
    for key in settings:
        given, default = getattr(args, key), args.batch_defaults.get(key)
        if key not in stored:
            raise ConfigurationError(f"--resume {str(args.resume)!r}: {path.name} has no "
                                     f"{key!r}; remove it to start anew")
        if given != default and given != stored[key]:
            raise ConfigurationError(
                f"--{key.replace('_', '-')} {_shown(given)} disagrees with the interrupted "
                f"{command} in {str(args.resume)!r} ({_shown(stored[key])}); drop the option "
                "to continue it as it was started")
        setattr(args, key, stored[key])
    args.out = Path(args.resume)
    return Journal(path, rows)


def _shown(value: Any) -> str:
    if isinstance(value, list):
        return ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


def interrupted_message(command: str, journal: Journal, total: int | None) -> str:
    """The line of an interrupted batch: runs kept, where, and the command that resumes it.

    After the batch's set was committed (the interrupt came later) the set is
    complete: the journal is removed and the line says so.

    Parameters
    ----------
    command : str
        The subcommand (``campaign``, ``sweep-force``).
    journal : Journal
        The batch's journal.
    total : int or None
        Runs of the whole batch (None: not known, a sweep).
    """
    from hctctrl.cli._outputs import interrupted_after_commit

    after = interrupted_after_commit(command)
    if after is not None:
        journal.remove()
        return after
    out = journal.path.parent
    of = "" if total is None else f" of {total}"
    stem = journal.path.name.split(".", 1)[0]
    earlier = (f"the earlier set in {str(out)!r} is as it was" if (out / f"{stem}.json").exists()
               else "no set was written")
    if not journal.rows:
        return (f"hctctrl {command}: error: interrupted before the first run finished; nothing "
                f"was kept, {earlier}")
    return (f"hctctrl {command}: error: interrupted; {len(journal.rows)}{of} runs are "
            f"kept in {str(journal.path)!r} ({earlier}); continue with hctctrl {command} "
            f"--resume {out}")


#: A planar run of the honest loop (real actuators, navigation sensors, the filter, the
#: load-cell monitor) runs at about 5x real time on a core of its own (the closed-loop
#: benchmark's CPU real-time factor of that loop is about 6.6, before each run's set-up): the
#: rough figure of an estimate made before any run has been timed.
TYPICAL_REAL_TIME_FACTOR = 5.0
#: Batches estimated to take less [s] start without a word.
LONG_BATCH_S = 30.0


def estimate_line(command: str, n_runs: int, simulated_s: float, jobs: int,
                  done: Sequence[dict[str, Any]] = (), load: float | None = None,
                  cores: int | None = None) -> str | None:
    """The time a batch will take, said before its first run (None for a short one).

    Parameters
    ----------
    command : str
        The subcommand, in the line.
    n_runs : int
        Runs still to make.
    simulated_s : float
        Simulated time of each [s].
    jobs : int
        Worker processes.
    done : sequence of dict
        Rows already made (a resumed batch): their median ``real_time_factor``
        is the speed of the estimate; without any, :data:`TYPICAL_REAL_TIME_FACTOR`.
    load : float, optional
        Load average of the machine that makes the runs (None: unknown, a
        remote cluster). Without finished runs, a load above what the cores
        leave to the ``jobs`` workers slows the typical speed by
        ``cores / (load + jobs)``: each worker gets that share of a core.
    cores : int, optional
        Cores of that machine (with ``load``).
    """
    import statistics

    rtf = [float(r["real_time_factor"]) for r in done
           if isinstance(r.get("real_time_factor"), (int, float)) and r["real_time_factor"] > 0]
    workers = max(1, min(jobs, n_runs))
    if rtf:
        speed = statistics.median(rtf)
        how = f"at the {speed:.3g}x real time its {len(rtf)} finished runs had"
    else:
        speed = TYPICAL_REAL_TIME_FACTOR
        how = f"at about {speed:g}x real time, a typical run on a core of its own"
        share = 1.0 if load is None or not cores else min(1.0, cores / (load + workers))
        if share < 0.9:
            speed *= share
            how += (f", slowed to {speed:.2g}x by the machine's load ({load:.0f} on "
                    f"{cores} cores)")
    seconds = n_runs * simulated_s / speed / workers
    if seconds < LONG_BATCH_S:
        return None
    return (f"{command}: {n_runs} runs of {simulated_s:g} s simulated on {jobs} worker"
            f"{'s' if jobs > 1 else ''}: about {_duration(seconds)} {how} (Ctrl-C keeps the "
            "finished runs; --resume continues)")


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"
