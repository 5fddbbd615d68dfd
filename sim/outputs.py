"""Files of a simulation: summary.json, one log per run, figures, the record file."""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from sim.config import SimConfig
from sim.loop import RunResult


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


def write_outputs(out: Path, results: list[RunResult], config: SimConfig, figures: bool,
                  record_path: str | None) -> list[Path]:
    """summary.json, one log per run (npz), figures, and the optional record file."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    summary: dict[str, Any] = {
        r.label: {k: v for k, v in r.summary.items() if not k.startswith("capability_")}
        for r in results
    }
    summary["config"] = asdict(config)
    p = out / "summary.json"
    p.write_text(json.dumps(_json_safe(summary), indent=2), encoding="utf-8")
    written.append(p)
    for r in results:
        p = out / f"log_{r.label}.npz"
        np.savez_compressed(p, **r.log)  # type: ignore[arg-type]
        written.append(p)
    if record_path:
        data: dict[str, np.ndarray] = {}
        for r in results:
            if r.record is not None:
                data.update({f"{r.label}_{k}": v for k, v in r.record.items()})
                data[f"{r.label}_feasible"] = r.log["feasible"]
        p = Path(record_path)
        np.savez_compressed(p, **data)  # type: ignore[arg-type]
        written.append(p)
    if figures:
        from sim.figures import make_figures

        written += make_figures(out, results, config)
    return written
