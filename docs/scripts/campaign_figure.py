"""The figure of the campaigns guide: the distributions of a campaign, HCT against cable-free.

Run: ``python docs/scripts/campaign_figure.py DIR [--out docs/img/campaign_1000.png]``
where ``DIR`` is the ``--out`` folder of ``hctctrl campaign``. It reads the
campaign's rows from ``DIR/campaign.parquet`` (a finished campaign) or, when
the set has not been written, from ``DIR/campaign.partial.jsonl`` (the runs an
interrupted or still running campaign has finished so far; the figure's title
says how many), and draws, per system, histograms of the force RMS error, the
path RMS error and the largest force error after the settling time, and the
counts of the verdicts. It prints the medians and 95th percentiles it drew.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

COLOURS = {"hct": "tab:blue", "cable_free": "tab:orange"}
PANELS = (("force_rms_error_N", "force RMS error [N]"),
          ("position_rms_error_m", "path RMS error [m]"),
          ("max_force_error_N", "largest force error [N]"))


def read_rows(folder: Path) -> tuple[list[dict], str, int | None]:
    """The rows of the campaign in ``folder``, where they were read from, the seeds planned."""
    parquet = folder / "campaign.parquet"
    if parquet.is_file():
        import pyarrow.parquet as pq

        return pq.read_table(parquet).to_pylist(), parquet.name, None
    journal = folder / "campaign.partial.jsonl"
    if journal.is_file():
        lines = journal.read_text(encoding="utf-8").splitlines()
        rows = []
        for line in lines[1:]:
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:  # a last line cut short
                break
        return rows, journal.name, json.loads(lines[0])["settings"]["runs"]
    sys.exit(f"campaign_figure: no campaign.parquet nor campaign.partial.jsonl in {folder}")


def _finite(rows: list[dict], system: str, key: str) -> np.ndarray:
    vals = [r.get(key) for r in rows if r["system"] == system]
    return np.array([float(v) for v in vals if isinstance(v, (int, float)) and math.isfinite(v)
                     and v > 0])


def main(argv: list[str] | None = None) -> int:
    """Draw the figure (module notes).

    Parameters
    ----------
    argv : list of str, optional
        Command line (None: ``sys.argv``).
    """
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", type=Path, help="the --out folder of hctctrl campaign")
    parser.add_argument("--out", type=Path, default=Path("docs/img/campaign_1000.png"))
    args = parser.parse_args(argv)
    rows, source, planned = read_rows(args.folder)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    systems = [s for s in ("hct", "cable_free") if any(r["system"] == s for r in rows)]
    seeds = sorted({r["seed"] for r in rows})
    both = [s for s in seeds if sum(r["seed"] == s for r in rows) == 2]
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.8))
    for ax, (key, label) in zip(axes, PANELS):
        data = {s: _finite(rows, s, key) for s in systems}
        pooled = np.concatenate([d for d in data.values() if d.size] or [np.ones(1)])
        bins = np.geomspace(pooled.min(), pooled.max() * 1.0001, 40) if pooled.min() > 0 else 40
        for s in systems:
            d = data[s]
            if not d.size:
                continue
            ax.hist(d, bins=bins, alpha=0.55, color=COLOURS[s],
                    label=f"{s} (median {np.median(d):.3g})")
            print(f"{s:>10s} {key}: median {np.median(d):.4g}, p95 {np.percentile(d, 95):.4g} "
                  f"({d.size} runs)")
        ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        ax.legend(fontsize=8)
    verdicts = sorted({r.get("verdict") for r in rows if r.get("verdict")})
    x = np.arange(len(verdicts))
    for i, s in enumerate(systems):
        counts = [sum(r["system"] == s and r.get("verdict") == v for r in rows) for v in verdicts]
        axes[3].bar(x + (i - 0.5) * 0.4, counts, 0.4, color=COLOURS[s], label=s)
        print(f"{s:>10s} verdicts: " + ", ".join(f"{v} {c}" for v, c in zip(verdicts, counts)))
    axes[3].set_xticks(x, [v.replace("task_", "") for v in verdicts])
    axes[3].set_ylabel("runs")
    axes[3].set_title("verdicts", fontsize=9)
    axes[3].legend(fontsize=8)
    force = {r.get("force_N") for r in rows} - {None}
    duration = {r.get("duration_s") for r in rows} - {None}
    of = "" if planned is None else f" (the first finished of {planned} seeds)"
    fig.suptitle(f"campaign: {len(both)} seeds{of} x {len(systems)} systems ({len(rows)} "
                 f"runs, from {source}), {'/'.join(f'{d:g}' for d in sorted(duration))} s per run, "
                 f"{'/'.join(f'{f:g}' for f in sorted(force))} N task, perturbed truth")
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out} from {len(rows)} rows of {args.folder / source}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
