"""Files of a simulation: summary.json, one log per run, figures, the record file.

Written atomically as a set: every file is first written into a staging
directory beside its destination, then all are moved into place with
``os.replace`` while Ctrl-C (SIGINT) is held back, so an interrupted or failed
write leaves the previous outputs untouched (and no staging files), and a
finished one leaves a complete new set.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from hctctrl.sim.config import SimConfig
from hctctrl.sim.loop import RunResult
from hctctrl.sim.metrics import SATURATION_DEFINITIONS
from hctctrl.studies.engine import sigint_blocked


def _json_safe(obj: Any) -> Any:
    """NaN and inf become null (strict JSON); numpy scalars become floats."""
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(float(obj)) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def replace_set(moves: list[tuple[Path, Path]], trash: Path,
                earlier: Iterable[Path] = ()) -> None:
    """Move each ``(src, dst)`` into place, then move the earlier set's leftovers to ``trash``.

    ``earlier``: the files the earlier set of this kind wrote (old figures,
    ``log_cable_free.npz`` beside a new HCT-only summary); those the new set
    has not are moved into ``trash`` (a staging folder the caller removes), so
    the folder holds one set. An existing directory at a destination is moved
    aside first. Ctrl-C is held back meanwhile (:func:`hctctrl.studies.engine.sigint_blocked`).

    Parameters
    ----------
    moves : list of (pathlib.Path, pathlib.Path)
        Staged file -> its final place; the file that describes the set last.
    trash : pathlib.Path
        A folder on the same file system, removed by the caller.
    earlier : iterable of pathlib.Path, optional
        The files of the earlier set (those that do not exist are skipped).
    """
    new = {dst.resolve() for _, dst in moves}
    stale = [p for p in earlier if p.resolve() not in new and (p.is_file() or p.is_symlink())]
    with sigint_blocked():
        for src, dst in moves:
            if dst.is_dir():
                os.replace(dst, trash / f"{dst.name}.old")
            os.replace(src, dst)
        for k, p in enumerate(stale):
            os.replace(p, trash / f"{k}.{p.name}.stale")
        _COMMITTED[:] = [dst for _, dst in moves]  # before a held Ctrl-C is delivered


#: The files of the set :func:`replace_set` put in place last (a Ctrl-C after it: complete).
_COMMITTED: list[Path] = []


def committed_set() -> list[Path]:
    """The files of the set :func:`replace_set` put in place last (empty: none).

    In this process, since the last :func:`forget_committed_set`.
    """
    return list(_COMMITTED)


def forget_committed_set() -> None:
    """Forget the last committed set (a new command starts)."""
    _COMMITTED.clear()


def simulate_set(out: Path) -> list[Path]:
    """The files the ``summary.json`` in ``out`` says its set wrote (empty if none or unreadable).

    A log and an actuator figure per run (the runs are the summary's labels),
    the shared figures.

    Parameters
    ----------
    out : pathlib.Path
        An output folder of ``hctctrl simulate``.
    """
    try:
        doc = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    if not isinstance(doc, dict):
        return []
    labels = [k for k, v in doc.items() if k not in ("definitions", "config")
              and isinstance(v, dict) and Path(k).name == k]
    names = [f"log_{k}.npz" for k in labels] + [f"actuators_{k}.png" for k in labels]
    return [out / n for n in [*names, "path.png", "force.png", "capability.png"]]


def summary_document(results: list[RunResult], config: SimConfig) -> dict[str, Any]:
    """The content of ``summary.json``: per run metrics, definitions, the configuration.

    The configuration records the actual duration and settling time [s]
    (not ``None`` when they were left to their defaults).

    Parameters
    ----------
    results : list[RunResult]
        The runs.
    config : SimConfig
        The run's configuration.
    """
    doc: dict[str, Any] = {
        r.label: {k: v for k, v in r.summary.items() if not k.startswith("capability_")}
        for r in results
    }
    doc["definitions"] = dict(SATURATION_DEFINITIONS)
    cfg = asdict(config)
    cfg["duration"], cfg["settle"] = config.total_time(), config.settle_time()
    doc["config"] = cfg
    return doc


def write_outputs(out: Path, results: list[RunResult], config: SimConfig, figures: bool,
                  record_path: str | Path | None) -> list[Path]:
    """summary.json, one log per run (npz), figures, and the optional record file.

    Parameters
    ----------
    out : pathlib.Path
        Output directory (created if needed).
    results : list of RunResult
        The runs, in order.
    config : SimConfig
        Their configuration (recorded in summary.json).
    figures : bool
        Also write the figures (needs matplotlib).
    record_path : str or pathlib.Path, optional
        Where to write every allocation problem (a ``.npz`` file).

    Returns
    -------
    list of pathlib.Path
        The files written, at their final places.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=".staging-", dir=out))
    rec_stage: Path | None = None
    moves: list[tuple[Path, Path]] = []
    try:
        p = stage / "summary.json"
        p.write_text(json.dumps(_json_safe(summary_document(results, config)), indent=2),
                     encoding="utf-8")
        for r in results:
            q = stage / f"log_{r.label}.npz"
            np.savez_compressed(q, **r.log, **r.constants)  # type: ignore[arg-type]
            moves.append((q, out / q.name))
        if figures:
            from hctctrl.sim.figures import make_figures

            moves += [(f, out / f.name) for f in make_figures(stage, results, config)]
        if record_path:
            dest = Path(record_path)
            data: dict[str, np.ndarray] = {}
            for r in results:
                if r.record is not None:
                    data.update({f"{r.label}_{k}": v for k, v in r.record.items()})
                    data[f"{r.label}_feasible"] = r.log["feasible"]
            rec_stage = Path(tempfile.mkdtemp(prefix=".staging-", dir=dest.parent))
            q = rec_stage / "record.npz"
            np.savez_compressed(q, **data)  # type: ignore[arg-type]
            moves.append((q, dest))
        moves.append((p, out / "summary.json"))  # last: it describes the set
        replace_set(moves, stage, simulate_set(out))
    finally:
        shutil.rmtree(stage, ignore_errors=True)
        if rec_stage is not None:
            shutil.rmtree(rec_stage, ignore_errors=True)
    return [dst for _, dst in moves]
