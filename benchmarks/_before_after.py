"""``allocate()``, the compiled tick and the loop of two checkouts, interleaved process by process.

Run: ``python -m benchmarks._before_after --before /path/to/other/venv/bin/python
[--rounds N] [--loop-rounds M]``. "After" is this interpreter (this checkout),
"before" the other interpreter (another checkout's editable install, e.g. a
worktree at an older commit). Each round starts one worker process per side,
in the order before/after, then after/before in the next round (ABBA), so
that a shared machine's load hits both sides alike. A worker
(``--worker``, run by path: it imports whichever ``hctctrl`` its interpreter
has installed) builds the allocators (kernels from numba's disk cache, built
outside the clock), then times, ``--repeat`` times each, on the same seeded
problems in both checkouts:

- ``allocate()`` along the paper system's circle (the benchmark's feasible
  requests, J_a^T new every tick) and on the spatial example drifting around
  its default pose: median per call;
- ``allocate()`` on requests outside F_q (the general path: the front,
  the pre-check, least squares), paper system: median per call;
- the compiled tick from a numba loop (``Allocator.compiled_tick()``),
  paper and spatial: median of 50-tick chunks, per tick;
- ``allocate_many``: median 200-row batch, per row.

Before timing, a worker runs every sequence once untimed and hashes what it
answered (commands, achieved forces, statuses, iterations, the compiled loop's
commands and codes): the two sides must agree byte for byte, which the report
checks. ``--loop-rounds`` adds ``hctctrl simulate --duration 9`` per side
per round (the same ABBA order): the tick loop's wall time from its
``summary.json`` (``real_time_factor``) per run, and whether its logs equal
the other side's (``alloc_time``, a wall clock, left out).

The report gives, per measure, the median over rounds of each side's worker
median, the ratio after / before of those, the median and range of the
per-round ratios, and the load average at the start and the end.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from typing import Any

import numpy as np

CHUNK = 50


# ----------------------------------------------------------------------------- worker


def _requests(ticks: int) -> tuple[Any, np.ndarray, np.ndarray]:
    """The paper system's circle at 1 kHz (20 s per lap), feasible requests (80 % of the box)."""
    from hctctrl import models
    from hctctrl.capability import circle_path

    paper = models.paper_planar()
    path = circle_path(paper, n_points=max(ticks, 20000), substeps=1)
    qs = np.ascontiguousarray(path.q[:ticks])
    lo, hi = paper.actuator_bounds()
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    t = np.arange(ticks) * 1e-3
    f = mid + 0.8 * half * np.sin(2.0 * np.pi * t[:, None] + np.arange(float(paper.n_a)))
    fqs = np.array([paper.actuation_matrix(q) @ fi for q, fi in zip(qs, f)])
    return paper, qs, fqs


def _drift(system: Any, ticks: int) -> tuple[np.ndarray, np.ndarray]:
    """``system`` drifting around its default pose with feasible requests."""
    lo, hi = system.actuator_bounds()
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    t = np.arange(ticks) * 1e-3
    drift = np.sin(2.0 * np.pi * 0.05 * t[:, None] + np.arange(float(system.n_q)))
    qs = np.ascontiguousarray(np.array(system.default_configuration()) + 0.05 * drift)
    f = mid + 0.8 * half * np.sin(2.0 * np.pi * t[:, None] + np.arange(float(system.n_a)))
    fqs = np.array([system.actuation_matrix(q) @ fi for q, fi in zip(qs, f)])
    return qs, fqs


def _infeasible(system: Any, n: int, seed: int = 13) -> tuple[np.ndarray, np.ndarray]:
    """``n`` random configurations with requests 1.5-4x a point of the box image plus noise."""
    rng = np.random.default_rng(seed)
    lo, hi = system.actuator_bounds()
    qs = system.default_configuration() + rng.uniform(-0.3, 0.3, (n, system.n_q))
    fqs = np.array([system.actuation_matrix(q) @ rng.uniform(lo, hi) for q in qs])
    fqs *= rng.uniform(1.5, 4.0, (n, 1))
    fqs += rng.standard_normal((n, system.n_q)) * 200.0
    return np.ascontiguousarray(qs), fqs


def _tick_state(ct: Any) -> tuple[Any, ...]:
    """The compiled tick's state arguments: ``(model, data)``, or an older checkout's workspace."""
    return (ct.model, ct.data) if hasattr(ct, "data") else (ct.workspace,)


_LOOPS = """
import numba as nb
from hctctrl.allocation import tick as _codes

TICK = _codes.kernel()


@nb.njit(cache=True)
def loop_pair(model, data, qs, fqs, f_prev, f_a, achieved, start, stop, out, codes):
    bad = 0
    for i in range(start, stop):
        code, _ = TICK(model, data, qs[i], fqs[i], f_prev, f_a, achieved)
        bad += code
        codes[i] = code
        out[i] = f_a
        f_prev[:] = f_a
    return bad


@nb.njit(cache=True)
def loop_ws(ws, qs, fqs, f_prev, f_a, achieved, start, stop, out, codes):
    bad = 0
    for i in range(start, stop):
        code, _ = TICK(ws, qs[i], fqs[i], f_prev, f_a, achieved)
        bad += code
        codes[i] = code
        out[i] = f_a
        f_prev[:] = f_a
    return bad
"""


def _loops() -> tuple[Any, Any]:
    """Numba loops over the tick for both state conventions, cached per version of the package.

    numba's disk cache of a function does not notice edits to the functions it
    calls, so the loops live in a module named after a hash of the installed
    ``hctctrl``'s sources (a new module, compiled once, for every version).
    """
    import importlib.util

    import hctctrl

    root = os.path.dirname(hctctrl.__file__)
    digest = hashlib.sha256()
    for folder, _, files in sorted(os.walk(root)):
        for name in sorted(files):
            if name.endswith(".py"):
                with open(os.path.join(folder, name), "rb") as fh:
                    digest.update(fh.read())
    where = os.path.join(tempfile.gettempdir(), "hctctrl_before_after")
    os.makedirs(where, exist_ok=True)
    path = os.path.join(where, f"loops_{digest.hexdigest()[:16]}.py")
    if not os.path.exists(path):
        with open(path + ".part", "w") as fh:
            fh.write(_LOOPS)
        os.replace(path + ".part", path)
    spec = importlib.util.spec_from_file_location(os.path.basename(path)[:-3], path)
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    sys.modules[spec.name] = module  # type: ignore[union-attr] # numba's cache imports it
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module.loop_pair, module.loop_ws


def _run_loop(alloc: Any, loops: tuple[Any, Any], qs: np.ndarray, fqs: np.ndarray,
              timed: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The compiled tick over the sequence from a fresh ``compiled_tick()``: times, f_a, codes."""
    ct = alloc.compiled_tick()
    state = _tick_state(ct)
    loop = loops[0] if len(state) == 2 else loops[1]
    f_prev, f_a, achieved = ct.buffers()
    out = np.empty((len(qs), ct.n_a))
    codes = np.empty(len(qs), dtype=np.int64)
    times = []
    clock = time.perf_counter
    step = CHUNK if timed else len(qs)
    for start in range(0, len(qs) - step + 1, step):
        t0 = clock()
        loop(*state, qs, fqs, f_prev, f_a, achieved, start, start + step, out, codes)
        times.append((clock() - t0) / step)
    return np.array(times), out, codes


def _time_allocate(alloc: Any, qs: np.ndarray, fqs: np.ndarray) -> np.ndarray:
    clock = time.perf_counter
    times = np.empty(len(qs))
    for i in range(len(qs)):
        q, fq = qs[i], fqs[i]
        t0 = clock()
        alloc.allocate(q, fq)
        times[i] = clock() - t0
    return times


def _answers(alloc: Any, qs: np.ndarray, fqs: np.ndarray, digest: Any) -> None:
    for q, fq in zip(qs, fqs):
        res = alloc.allocate(q, fq)
        digest.update(np.ascontiguousarray(res.f_a, dtype=float).tobytes())
        digest.update(np.ascontiguousarray(res.achieved, dtype=float).tobytes())
        digest.update(f"{res.status.value}/{res.iterations}".encode())


def worker(ticks: int, repeat: int, n_infeasible: int) -> dict[str, Any]:
    """Every measure of the module docstring in this interpreter's checkout."""
    from hctctrl import models
    from hctctrl.allocation import Allocator

    paper, qs, fqs = _requests(ticks)
    spatial = models.spatial_example()
    sq, sfq = _drift(spatial, ticks)
    iq, ifq = _infeasible(paper, n_infeasible)
    loops = _loops()
    digest = hashlib.sha256()
    # the answers, untimed (this also compiles the worker's loops)
    for system, q_, f_ in ((paper, qs, fqs), (spatial, sq, sfq), (paper, iq, ifq)):
        _answers(Allocator(system), q_, f_, digest)
    for system, q_, f_ in ((paper, qs, fqs), (spatial, sq, sfq)):
        _, out, codes = _run_loop(Allocator(system), loops, q_, f_, timed=False)
        if codes.any():
            raise SystemExit(f"compiled tick: {int((codes != 0).sum())} ticks not optimal")
        digest.update(out.tobytes())
        digest.update(codes.tobytes())
    many = Allocator(paper).allocate_many(qs, fqs)
    digest.update(np.ascontiguousarray(many.f_a).tobytes())
    res: dict[str, list[float]] = {k: [] for k in (
        "allocate paper", "allocate spatial", "allocate infeasible (general path) paper",
        "compiled tick loop paper", "compiled tick loop spatial", "allocate_many per row paper")}
    allocs = {"paper": Allocator(paper), "spatial": Allocator(spatial)}
    for _ in range(repeat):
        for name, q_, f_ in (("paper", qs, fqs), ("spatial", sq, sfq)):
            a = allocs[name]
            a.reset()
            res[f"allocate {name}"].append(float(np.median(_time_allocate(a, q_, f_))))
        gen = Allocator(paper)
        res["allocate infeasible (general path) paper"].append(
            float(np.median(_time_allocate(gen, iq, ifq))))
        for name, q_, f_ in (("paper", qs, fqs), ("spatial", sq, sfq)):
            t, _, _ = _run_loop(allocs[name], loops, q_, f_, timed=True)
            res[f"compiled tick loop {name}"].append(float(np.median(t)))
        a = allocs["paper"]
        a.reset()
        per_row = []
        for start in range(0, len(qs), 200):
            t0 = time.perf_counter()
            a.allocate_many(qs[start:start + 200], fqs[start:start + 200])
            per_row.append((time.perf_counter() - t0) / 200)
        res["allocate_many per row paper"].append(float(np.median(per_row)))
    return {"digest": digest.hexdigest(),
            "median": {k: float(np.median(v)) for k, v in res.items()},
            "min": {k: float(np.min(v)) for k, v in res.items()}}


# ----------------------------------------------------------------------------- driver


def _simulate(python: str, out: str) -> dict[str, Any]:
    """``hctctrl simulate --duration 9`` by ``python``'s checkout; the summary's loop figures."""
    cli = [python, "-c", "import sys; from hctctrl.cli import main; sys.exit(main(sys.argv[1:]))",
           "simulate", "--duration", "9", "--out", out]
    subprocess.run(cli, check=True, capture_output=True, cwd=tempfile.gettempdir())
    with open(os.path.join(out, "summary.json")) as fh:
        summary = json.load(fh)
    runs = summary.get("runs", summary)
    return {name: float(r["real_time_factor"]) for name, r in runs.items()
            if isinstance(r, dict) and "real_time_factor" in r}


def _logs_equal(a: str, b: str) -> str:
    """'same' when every log channel but ``alloc_time`` is byte-identical, else the others."""
    diff = []
    for name in sorted(f for f in os.listdir(a) if f.startswith("log_") and f.endswith(".npz")):
        x, y = np.load(os.path.join(a, name)), np.load(os.path.join(b, name))
        for key in sorted(set(x.files) | set(y.files)):
            if key == "alloc_time":
                continue
            if key not in x.files or key not in y.files:
                diff.append(f"{name}:{key} (missing)")
            elif x[key].tobytes() != y[key].tobytes() or x[key].shape != y[key].shape:
                diff.append(f"{name}:{key}")
    return "same" if not diff else ", ".join(diff)


def _table(rows: list[dict[str, Any]], key: str) -> list[str]:
    lines = ["| measure | before [us] | after [us] | after / before | per-round ratio, "
             "median (range) |", "|---|---|---|---|---|"]
    names = list(rows[0]["before"][key])
    for name in names:
        b = np.array([r["before"][key][name] for r in rows])
        a = np.array([r["after"][key][name] for r in rows])
        ratio = a / b
        lines.append(f"| {name} | {1e6 * np.median(b):.3f} | {1e6 * np.median(a):.3f} | "
                     f"{np.median(a) / np.median(b):.3f} | {np.median(ratio):.3f} "
                     f"({ratio.min():.3f}-{ratio.max():.3f}) |")
    return lines


def main(argv: list[str] | None = None) -> int:
    """Run the interleaved comparison and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--before", help="the other checkout's Python interpreter")
    parser.add_argument("--rounds", type=int, default=10, help="worker pairs (ABBA order)")
    parser.add_argument("--repeat", type=int, default=3, help="repetitions inside a worker")
    parser.add_argument("--ticks", type=int, default=4000, help="requests per sequence")
    parser.add_argument("--infeasible", type=int, default=300, help="requests outside F_q")
    parser.add_argument("--loop-rounds", type=int, default=0,
                        help="hctctrl simulate --duration 9 pairs (0: none)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.ticks, args.repeat, args.infeasible)))
        return 0
    if not args.before:
        parser.error("--before: give the other checkout's Python interpreter")
    sides = {"before": args.before, "after": sys.executable}
    load0 = os.getloadavg()
    rows = []
    for k in range(args.rounds):
        order = ("before", "after") if k % 2 == 0 else ("after", "before")
        row: dict[str, Any] = {}
        for side in order:
            cmd = [sides[side], os.path.abspath(__file__), "--worker", "--ticks",
                   str(args.ticks), "--repeat", str(args.repeat), "--infeasible",
                   str(args.infeasible)]
            out = subprocess.run(cmd, capture_output=True, text=True, cwd=tempfile.gettempdir())
            if out.returncode:
                raise SystemExit(f"{side} worker failed:\n{out.stderr}")
            row[side] = json.loads(out.stdout.strip().splitlines()[-1])
        rows.append(row)
        print(f"round {k + 1}/{args.rounds} done, load {os.getloadavg()[0]:.1f}", file=sys.stderr)
    load1 = os.getloadavg()
    if rows:
        digests = {side: {r[side]["digest"] for r in rows} for side in sides}
        print(f"{args.rounds} rounds (ABBA), {args.repeat} repetitions per worker, {args.ticks} "
              f"requests per sequence; load average {load0[0]:.1f} / {load0[1]:.1f} at the start, "
              f"{load1[0]:.1f} / {load1[1]:.1f} at the end; {os.cpu_count()} cores\n")
        same = digests["before"] == digests["after"] and len(digests["after"]) == 1
        print(f"answers: {'byte-identical' if same else 'DIFFERENT'} "
              f"(before {sorted(digests['before'])}, after {sorted(digests['after'])})\n")
        print("medians over rounds of each worker's median of its repetitions\n")
        print("\n".join(_table(rows, "median")))
        print("\nthe same with each worker's minimum of its repetitions\n")
        print("\n".join(_table(rows, "min")))
    if args.loop_rounds:
        with tempfile.TemporaryDirectory() as tmp:
            rtf: dict[str, list[dict[str, float]]] = {"before": [], "after": []}
            verdicts = []
            for k in range(args.loop_rounds):
                order = ("before", "after") if k % 2 == 0 else ("after", "before")
                for side in order:
                    rtf[side].append(_simulate(sides[side], os.path.join(tmp, f"{side}{k}")))
                verdicts.append(_logs_equal(os.path.join(tmp, f"before{k}"),
                                            os.path.join(tmp, f"after{k}")))
            print(f"\nhctctrl simulate --duration 9, {args.loop_rounds} pairs (ABBA): real-time "
                  f"factor (simulated / wall time of the tick loop), medians; load "
                  f"{os.getloadavg()[0]:.1f} at the end\n")
            print("| run | before | after | after / before (higher: faster) | per-pair ratio "
                  "range |\n|---|---|---|---|---|")
            for name in rtf["after"][0]:
                b = np.array([r[name] for r in rtf["before"]])
                a = np.array([r[name] for r in rtf["after"]])
                print(f"| {name} | {np.median(b):.3f} | {np.median(a):.3f} | "
                      f"{np.median(a) / np.median(b):.3f} | {(a / b).min():.3f}-"
                      f"{(a / b).max():.3f} |")
            print(f"\nlogs (every channel but alloc_time), per pair: {verdicts}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
