"""Rerun every benchmark and rebuild the results pages (``docs/results/``).

Run: ``python -m benchmarks.report [--quick] [--only A,B] [--skip A,B] [--out DIR]``.
Each benchmark of :data:`BENCHMARKS` runs in its own process (as ``python -m
benchmarks.NAME``) and writes ``NAME.md`` and ``NAME.csv`` (:mod:`benchmarks._results`);
then ``index.md`` lists every page with its date, load and headline numbers. A full run
(tens of minutes: methods, workspace and dualnewton take several minutes each at full
size) also rewrites the headline table of the README
(between ``<!-- results:start -->`` and ``<!-- results:end -->``); ``--quick`` runs each
benchmark at tiny sizes (seconds to about two minutes each, all of them about 15 minutes
on a loaded 2-core machine: a smoke run whose pages say so) and leaves the README alone.
A benchmark whose optional dependency is missing (pycapacity, MuJoCo, Dask, cyclonedds)
fails alone and is listed as failed; the others run. ``--index-only`` rebuilds the
index and the README table from the pages without running anything.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from benchmarks._results import RESULTS_DIR, read_meta

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Benchmark:
    """A registered benchmark: its module, and the arguments of a full and a quick run.

    ``{tmp}`` in the arguments is replaced by a scratch folder (for the benchmarks that
    also write their own tables and figures).
    """

    name: str
    full: tuple[str, ...] = ()
    #: the page's name when it is not the module's (a variant of a benchmark)
    page: str = ""
    quick: tuple[str, ...] = ("--quick",)
    #: the README's headline table takes these headline numbers of the page (by position)
    readme: tuple[int, ...] = ()

    @property
    def key(self) -> str:
        """The page's name: ``page`` if given, else the module's."""
        return self.page or self.name


#: Every benchmark of ``benchmarks/``, in the order of the report (fast ones first).
BENCHMARKS: tuple[Benchmark, ...] = (
    Benchmark("demo", readme=(0, 1)),
    Benchmark("capability", readme=(0,)),
    Benchmark("spatial_dynamics"),
    Benchmark("allocation", readme=(0, 1)),
    Benchmark("dualnewton", readme=(0,)),
    Benchmark("solvers", full=("--out", "{tmp}"), quick=("--quick", "--out", "{tmp}")),
    Benchmark("methods", full=("--out", "{tmp}"),
              quick=("--quick", "--out", "{tmp}", "--forces", "600", "--cable-free-forces"),
              readme=(0,)),
    Benchmark("methods", page="methods_ideal",
              full=("--out", "{tmp}", "--loop", "ideal"),
              quick=("--quick", "--out", "{tmp}", "--loop", "ideal", "--forces", "600",
                     "--cable-free-forces")),
    Benchmark("methods_diagnosis"),
    Benchmark("fig9", full=("--out", "docs/img"), quick=("--quick", "--out", "{tmp}"),
              readme=(0,)),
    Benchmark("closed_loop", readme=(0,)),
    Benchmark("mujoco_plant", readme=(0,)),
    Benchmark("spatial_disturbance"),
    Benchmark("workspace", readme=(0,)),
    Benchmark("design_study", readme=(0,)),
    Benchmark("campaign"),
    Benchmark("serve_latency"),
    Benchmark("export_c"),
)


@dataclass
class Outcome:
    """How one benchmark's run ended."""

    name: str
    status: int
    seconds: float


def run_one(bench: Benchmark, quick: bool, out: Path, tmp: Path) -> Outcome:
    """Run one benchmark in its own process, writing its page into ``out``."""
    args = [a.replace("{tmp}", str(tmp / bench.key)) for a in
            (bench.quick if quick else bench.full)]
    if bench.page:
        args += ["--results-name", bench.page]
    if quick and "--quick" not in args:
        args.append("--quick")
    cmd = [sys.executable, "-m", f"benchmarks.{bench.name}", *args, "--results", str(out)]
    env = dict(os.environ, MPLBACKEND="Agg")
    print(f"report: {' '.join(cmd[1:])}", flush=True)
    t0 = time.perf_counter()
    status = subprocess.run(cmd, cwd=ROOT, env=env, check=False).returncode
    return Outcome(bench.key, status, time.perf_counter() - t0)


def _headlines(meta: dict) -> str:
    return "; ".join(f"{w}: {v}" for w, v in meta.get("headlines", [])) or "-"


def _load(meta: dict) -> str:
    a, b = meta.get("load_start"), meta.get("load_end")
    return "-" if a is None else f"{a:.2f} / {b:.2f}"


def index_page(out: Path, outcomes: list[Outcome]) -> str:
    """The Markdown of ``index.md``: every page in ``out`` with its run and headlines."""
    failed = {o.name for o in outcomes if o.status != 0}
    lines = ["# Results", "",
             "Every page here is written by a benchmark of `benchmarks/`, with the machine, "
             "its load average and the date in its header; `python -m benchmarks.report` "
             "reruns them all and rebuilds this index (`--quick`: tiny sizes, a smoke run "
             "whose pages say so). Numbers from a shared machine move with its load: "
             "compare the rows of one page, which ran in the same sitting.", "",
             "| page | mode | date | load (start / end) | headline numbers |",
             "|---|---|---|---|---|"]
    for bench in BENCHMARKS:
        path = out / f"{bench.key}.md"
        meta = read_meta(path) if path.exists() else None
        if meta is None:
            state = "failed" if bench.key in failed else "not run"
            lines.append(f"| {bench.key} ({state}) | - | - | - | - |")
            continue
        mode = "quick" if meta.get("quick") else "full"
        if bench.key in failed:
            mode += ", last run failed"
        lines.append(f"| [{meta['title']}]({bench.key}.md) | {mode} | {meta['date']} | "
                     f"{_load(meta)} | {_headlines(meta)} |")
    others = sorted(p.name for p in out.glob("*.md")
                    if p.name != "index.md" and read_meta(p) is None)
    if others:
        lines += ["", "Other pages (not written by a benchmark): "
                  + ", ".join(f"[{n}]({n})" for n in others) + "."]
    return "\n".join(lines) + "\n"


def readme_table(out: Path) -> str:
    """The README's headline table, from the pages' headline numbers."""
    rows = ["| what | result | page | load average (start / end) |", "|---|---|---|---|"]
    for bench in BENCHMARKS:
        path = out / f"{bench.key}.md"
        meta = read_meta(path) if path.exists() else None
        if meta is None or meta.get("quick"):
            continue
        heads = meta.get("headlines", [])
        for k in bench.readme:
            if k < len(heads):
                what, value = heads[k]
                rows.append(f"| {what} | {value} | "
                            f"[{bench.key}](docs/results/{bench.key}.md) | "
                            f"{_load(meta)} |")
    return "\n".join(rows)


def update_readme(readme: Path, table: str) -> bool:
    """Replace the README's block between the results markers; False if it has none."""
    start, end = "<!-- results:start -->", "<!-- results:end -->"
    text = readme.read_text(encoding="utf-8")
    if start not in text or end not in text:
        return False
    head, rest = text.split(start, 1)
    tail = rest.split(end, 1)[1]
    readme.write_text(f"{head}{start}\n{table}\n{end}{tail}", encoding="utf-8")
    return True


def _names(value: str, parser: argparse.ArgumentParser, option: str) -> set[str]:
    names = {n.strip() for n in value.split(",") if n.strip()}
    unknown = names - {b.key for b in BENCHMARKS}
    if unknown:
        parser.error(f"{option} {','.join(sorted(unknown))}: not a benchmark; give some of "
                     + ", ".join(b.key for b in BENCHMARKS))
    return names


def main(argv: list[str] | None = None) -> int:
    """Run the benchmarks, then write the index (and, after a full run, the README table)."""
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true",
                        help="tiny sizes: a smoke run of every benchmark (CI)")
    parser.add_argument("--only", default="", help="comma-separated benchmarks to run")
    parser.add_argument("--skip", default="", help="comma-separated benchmarks not to run")
    parser.add_argument("--out", default=str(RESULTS_DIR),
                        help="results folder (default docs/results)")
    parser.add_argument("--index-only", action="store_true",
                        help="run nothing; rebuild the index (and the README table) from the "
                             "pages")
    args = parser.parse_args(argv)
    only = _names(args.only, parser, "--only")
    skip = _names(args.skip, parser, "--skip")
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    chosen = [b for b in BENCHMARKS if (not only or b.key in only) and b.key not in skip]
    outcomes: list[Outcome] = []
    if not args.index_only:
        with tempfile.TemporaryDirectory(prefix="hctctrl-report-") as tmp:
            for bench in chosen:
                outcomes.append(run_one(bench, args.quick, out, Path(tmp)))
    (out / "index.md").write_text(index_page(out, outcomes), encoding="utf-8")
    if not args.quick and out == RESULTS_DIR.resolve():
        update_readme(ROOT / "README.md", readme_table(out))
    for o in outcomes:
        print(f"report: {o.name}: {'ok' if o.status == 0 else f'FAILED ({o.status})'}, "
              f"{o.seconds:.0f} s")
    failed = [o.name for o in outcomes if o.status != 0]
    if failed:
        print(f"report: failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
