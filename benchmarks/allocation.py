"""Time ``Allocator.allocate`` per backend along a path where J_a^T changes every tick.

Run: ``python -m benchmarks.allocation [--ticks N] [--lap S]``. The paper system
follows the case-study circle at 1 kHz, one lap in ``--lap`` seconds (20 s by
default: 0.31 m/s at the end-effector, a brisk ROV arm); each tick asks for
``f_q = J_a^T(q) f(t)`` with ``f(t)`` a smooth command inside 80 % of the
bounds (feasible by construction). Per backend: median and p99 of the whole
``allocate()`` call (model evaluation and pre-check included); in the same
run, on the same QPs, ``qpsolvers.solve_qp(..., solver="proxqp")`` (what a user
would write) and the bare persistent DAQP call (the floor); the compiled tick
called from a numba loop (``Allocator.compiled_tick()``) and from Python (through
numba's dispatcher and through the overload's entry point, as ``allocate()``
calls it: ``allocate()`` minus the latter is its Python), ``allocate_many``'s
throughput, the spatial example, and a spatial system with 40 actuators
(construction time and tick). Issue 15's targets are checked at the end of
the run ("met" / "MISSED" with the numbers).
"""

from __future__ import annotations

import argparse
import os
import time

import numba as nb
import numpy as np

from benchmarks._results import add_results_options, headline, quick_sizes, results_page
from benchmarks._timing import machine, us
from hctctrl import models
from hctctrl.allocation import Allocator, available_backends
from hctctrl.allocation import tick as tick_codes
from hctctrl.allocation.precheck import FqPrecheck
from hctctrl.capability import circle_path
from hctctrl.model.system import HCTSystem


def requests(ticks: int, lap: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
    """Configurations along the circle (one lap in ``lap`` s) and feasible requests."""
    paper = models.paper_planar()
    per_lap = max(ticks, int(round(lap * 1000)))
    path = circle_path(paper, n_points=per_lap, substeps=1, first=min(ticks, per_lap))
    path_q = path.q
    lo, hi = paper.actuator_bounds()
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    t = np.arange(ticks) * 1e-3
    f = mid + 0.8 * half * np.sin(2.0 * np.pi * t[:, None] + np.arange(8.0))
    fq = np.array([paper.actuation_matrix(q) @ fi for q, fi in zip(path_q, f)])
    return path_q, fq


def spatial_requests(ticks: int) -> tuple[np.ndarray, np.ndarray]:
    """The spatial example drifting around its default pose, with feasible requests."""
    return drift_requests(models.spatial_example(), ticks)


#: The compiled tick as a global of the loop below (numba compiles it in and caches).
TICK = tick_codes.kernel()
#: Ticks per timed call of the numba loop (the call's own overhead is spread over them).
CHUNK = 50


@nb.njit(cache=True)
def _numba_loop(model, data, qs, fqs, f_prev, f_a, achieved, start, stop
                ):  # pragma: no cover
    """A user's compiled control loop: the tick on rows ``start:stop``; returns the codes' sum."""
    bad = 0
    for i in range(start, stop):
        code, _ = TICK(model, data, qs[i], fqs[i], f_prev, f_a, achieved)
        bad += code
        f_prev[:] = f_a
    return bad


def time_compiled_tick(alloc: Allocator, qs: np.ndarray, fqs: np.ndarray) -> np.ndarray:
    """Per-tick time [s] of the compiled tick in a numba loop: each 50-tick chunk's mean.

    The loop is timed from Python around chunks of :data:`CHUNK` ticks (numba
    has no clock); every tick must be OPTIMAL.
    """
    ct = alloc.compiled_tick()
    f_prev, f_a, achieved = ct.buffers()
    _numba_loop(ct.model, ct.data, qs, fqs, f_prev, f_a, achieved, 0, 1)  # compile or load
    ct = alloc.compiled_tick()
    f_prev, f_a, achieved = ct.buffers()
    clock = time.perf_counter
    out = []
    for start in range(0, len(qs) - CHUNK + 1, CHUNK):
        t0 = clock()
        bad = _numba_loop(ct.model, ct.data, qs, fqs, f_prev, f_a, achieved, start,
                          start + CHUNK)
        out.append((clock() - t0) / CHUNK)
        if bad:
            raise SystemExit(f"compiled tick: a tick in {start}..{start + CHUNK} not optimal")
    return np.array(out)


def time_tick_from_python(alloc: Allocator, qs: np.ndarray, fqs: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray]:
    """Per-call time [s] of the compiled tick called from Python, interleaved two ways.

    Tick ``i`` is made through numba's dispatcher on ``(model, data)`` (which
    types and unboxes every argument) with one data of the allocator's model,
    and through the entry point ``allocate()`` uses (the overload's own,
    :func:`hctctrl.allocation.tick.direct_entry`, of
    :func:`hctctrl.allocation._tick.tick_at` on the pair's addresses) with
    another; both data see the same sequence. ``allocate()`` minus the second
    is the Python around the kernel.
    """
    from hctctrl.allocation import _tick
    from hctctrl.allocation._tick_model import addresses
    from hctctrl.allocation.tick import direct_entry

    pair = [alloc.compiled_tick(), alloc.compiled_tick()]
    bufs = [ct.buffers() for ct in pair]
    func = pair[0].function
    spare = alloc.compiled_tick()  # compile or load these types' overloads, on a third data
    func(spare.model, spare.data, qs[0], fqs[0], *spare.buffers())
    where = addresses(pair[1].model, pair[1].data)
    _tick.tick_at(addresses(spare.model, spare.data), qs[0], fqs[0], *spare.buffers())
    entry = direct_entry(_tick.tick_at, where, qs[0], fqs[0], *bufs[1])
    if entry is _tick.tick_at:
        raise SystemExit("compiled tick from Python: numba gave no entry point to time")
    args = [(pair[0].model, pair[0].data), (where,)]
    calls = [func, entry]
    clock = time.perf_counter
    out = np.empty((2, len(qs)))
    for i in range(len(qs)):
        q, fq = qs[i], fqs[i]
        for k in (0, 1):
            f_prev, f_a, achieved = bufs[k]
            call, state = calls[k], args[k]
            t0 = clock()
            code, _ = call(*state, q, fq, f_prev, f_a, achieved)
            out[k, i] = clock() - t0
            if code != tick_codes.OPTIMAL:
                raise SystemExit(f"compiled tick from Python: tick {i} not optimal ({code})")
            f_prev[:] = f_a
    return out[0], out[1]


def time_allocate_many(alloc: Allocator, qs: np.ndarray, fqs: np.ndarray, rows: int = 200
                       ) -> tuple[float, float]:
    """``allocate_many`` over the sequence in consecutive batches of ``rows``.

    Returns ``(allocations per second, from the median batch; the same from
    the whole sequence's wall time)``. Batches continue each other (the
    allocator's state carries over), so together they are the whole sequence;
    the median batch is what a loaded machine's preemptions spare.
    """
    alloc.allocate_many(qs[:2], fqs[:2])  # compile or load the batch loop
    alloc.reset()
    clock = time.perf_counter
    per_row = []
    t_all = clock()
    for start in range(0, len(qs), rows):
        t0 = clock()
        res = alloc.allocate_many(qs[start:start + rows], fqs[start:start + rows])
        per_row.append((clock() - t0) / len(res.status))
        if not res.compiled.all():
            raise SystemExit("allocate_many: some rows left the compiled tick")
    total = clock() - t_all
    return 1.0 / float(np.median(per_row)), len(qs) / total


def spatial_many_actuators(n_a: int = 40, seed: int = 0) -> HCTSystem:
    """The spatial example with vectored thrusters added up to ``n_a`` actuators (9 coordinates).

    The extra thrusters sit at random points of the hull (+-0.5 m) along random
    unit directions, +-50 N each (seeded): a vehicle with many vectored
    thrusters; at 40 actuators F_q (C(37, 5) = 435,897 hyperplane-shifting
    combinations) is beyond the pre-check's budget, so the QP's certificates
    decide every request.
    """
    import dataclasses

    from hctctrl.model.description import Thruster

    base = models.spatial_example()
    desc = base.description
    rng = np.random.default_rng(seed)
    extra = []
    for i in range(n_a - base.n_a):
        v = rng.standard_normal(3)
        extra.append(Thruster(f"vectored{i}", tuple(rng.uniform(-0.5, 0.5, 3)),
                              tuple(v / np.linalg.norm(v)), -50.0, 50.0))
    return HCTSystem(dataclasses.replace(desc, name=f"spatial_{n_a}",
                                         thrusters=desc.thrusters + tuple(extra)))


def build_in_fresh_process(n_a: int = 40) -> float:
    """Wall time [s] of ``Allocator(spatial_many_actuators(n_a))`` in a new interpreter.

    What a user's program pays at start-up: the kernels come from numba's
    disk cache (compiled by an earlier run), the system is built before the
    clock starts.
    """
    import subprocess
    import sys

    code = ("import time; from benchmarks.allocation import spatial_many_actuators; "
            "from hctctrl.allocation import Allocator; "
            f"s = spatial_many_actuators({n_a}); t = time.perf_counter(); Allocator(s); "
            "print(time.perf_counter() - t)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def precheck_scaling_table(sizes: tuple[int, ...] = (8, 13, 16, 20, 25, 30, 40)) -> str:
    """How the F_q refresh and the per-tick test grow with the number of actuators.

    ``8``: the paper system (5 coordinates); the others: the spatial example
    with vectored thrusters added (:func:`spatial_many_actuators`, 9
    coordinates). Per size: hyperplane-shifting combinations, facets, one
    refresh's wall time and the per-tick test (Hausdorff bound and slacks,
    compiled) when it is built, and whether the allocator's pre-check is on
    (:data:`hctctrl.allocation.precheck.MAX_COMBINATIONS`).
    """
    from hctctrl.allocation import _compiled as kernels
    from hctctrl.allocation.precheck import MAX_COMBINATIONS
    from hctctrl.capability.hyperplane_shifting import shifting_size, zonotope_hrep

    lines = ["| actuators | coordinates | combinations | facets (bound) | refresh [ms] | "
             "per-tick test [us] | allocator's pre-check |", "|---|---|---|---|---|---|---|"]
    for n_a in sizes:
        system = models.paper_planar() if n_a == 8 else spatial_many_actuators(n_a)
        q = system.default_configuration()
        jat = np.array(system.actuation_matrix(q))
        lo, hi = system.actuator_bounds()
        size = shifting_size(jat, lo, hi)
        on = size.combinations <= MAX_COMBINATIONS
        if size.combinations <= 100_000:
            t0 = time.perf_counter()
            poly = zonotope_hrep(jat, lo, hi, max_combinations=None)
            refresh = f"{1e3 * (time.perf_counter() - t0):.1f}"
            normals = np.ascontiguousarray(poly.normals)
            offsets = np.ascontiguousarray(poly.offsets)
            slack = np.empty(offsets.shape[0])
            fq = jat @ (0.5 * (lo + hi))
            bmax = np.maximum(np.abs(lo), np.abs(hi))
            kernels.min_slack(normals, offsets, fq, slack)
            kernels.hausdorff_bound(jat, jat, bmax)
            times = np.empty(200)
            for k in range(200):
                t0 = time.perf_counter()
                kernels.hausdorff_bound(jat, jat, bmax)
                kernels.min_slack(normals, offsets, fq, slack)
                times[k] = time.perf_counter() - t0
            test = us(float(np.median(times)))
            facets = f"{offsets.shape[0]:,} ({size.facets:,})"
        else:
            refresh, test = f"not built (estimated {1e3 * size.seconds:.0f})", "-"
            facets = f"- ({size.facets:,})"
        lines.append(f"| {n_a} | {system.n_q} | {size.combinations:,} | {facets} | {refresh} | "
                     f"{test} | {'on' if on else 'off'} |")
    return "\n".join(lines)


def drift_requests(system: HCTSystem, ticks: int) -> tuple[np.ndarray, np.ndarray]:
    """``system`` drifting around its default pose, with feasible requests (as the spatial set)."""
    lo, hi = system.actuator_bounds()
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    t = np.arange(ticks) * 1e-3
    drift = np.sin(2.0 * np.pi * 0.05 * t[:, None] + np.arange(float(system.n_q)))
    qs = np.array(system.default_configuration()) + 0.05 * drift  # +-5 cm, +-0.05 rad
    f = mid + 0.8 * half * np.sin(2.0 * np.pi * t[:, None] + np.arange(float(system.n_a)))
    fqs = np.array([system.actuation_matrix(q) @ fi for q, fi in zip(qs, f)])
    return qs, fqs


def _stats(times: np.ndarray) -> tuple[float, float]:
    return float(np.median(times)), float(np.percentile(times, 99))


def _time_allocate(alloc: Allocator, qs: np.ndarray, fqs: np.ndarray) -> np.ndarray:
    """Wall time [s] of each ``allocate`` call; every request must come out feasible."""
    clock = time.perf_counter
    alloc.allocate(qs[0], fqs[0])  # set-up outside the timing
    times = np.empty(len(qs))
    for i, (q, fq) in enumerate(zip(qs, fqs)):
        t0 = clock()
        res = alloc.allocate(q, fq)
        times[i] = clock() - t0
        if not res.feasible:
            raise SystemExit(f"{alloc.solver}: tick {i} not feasible ({res.note})")
    return times


def _solve_qp_baseline(system: HCTSystem, qs: np.ndarray, fqs: np.ndarray
                       ) -> tuple[list, np.ndarray]:
    """The QPs a daqp allocator solves along the sequence, and ``solve_qp(proxqp)`` on each."""
    import qpsolvers

    alloc = Allocator(system, "daqp")
    probs = []
    for q, fq in zip(qs, fqs):
        probs.append(alloc.problem(q, fq))
        alloc.allocate(q, fq)  # keeps f_prev (hence g) as in the timed runs
    clock = time.perf_counter
    times = np.empty(len(probs))
    for i, p in enumerate(probs):
        t0 = clock()
        qpsolvers.solve_qp(p.H, p.g, None, None, p.A, p.b, p.lower, p.upper, solver="proxqp",
                           eps_abs=1e-9)
        times[i] = clock() - t0
    return probs, times


def _time_model_and_allocate(system: HCTSystem, qs: np.ndarray, fqs: np.ndarray
                             ) -> tuple[np.ndarray, np.ndarray]:
    """Wall times [s] of the full dynamics evaluation alone, and of evaluation + allocation.

    The velocity is the drift's own (finite differences of ``qs`` at 1 kHz); the
    requests stay the feasible ``fqs`` (the evaluation's cost is what is measured).
    """
    clock = time.perf_counter
    ev = system.dynamics_evaluator()  # compiles or loads the kernels outside the timing
    qds = np.gradient(qs, 1e-3, axis=0)
    alloc = Allocator(system, "daqp")
    alloc.allocate(qs[0], fqs[0])
    t_ev, t_tick = np.empty(len(qs)), np.empty(len(qs))
    for i, (q, qd) in enumerate(zip(qs, qds)):
        t0 = clock()
        ev.evaluate(q, qd)
        t_ev[i] = clock() - t0
    for i, (q, qd, fq) in enumerate(zip(qs, qds, fqs)):
        t0 = clock()
        ev.evaluate(q, qd)
        res = alloc.allocate(q, fq)
        t_tick[i] = clock() - t0
        if not res.feasible:
            raise SystemExit(f"spatial tick {i} not feasible ({res.note})")
    return t_ev, t_tick


def infeasible_requests(system: HCTSystem, n: int, seed: int = 13
                        ) -> tuple[np.ndarray, np.ndarray]:
    """``n`` random configurations and requests outside F_q (1.5-4x a point of the box image).

    A few may be feasible by chance; the table counts what each backend said.
    """
    rng = np.random.default_rng(seed)
    lo, hi = system.actuator_bounds()
    q0 = system.default_configuration()
    qs = q0 + rng.uniform(-0.3, 0.3, (n, system.n_q))
    fqs = np.array([system.actuation_matrix(q) @ rng.uniform(lo, hi) for q in qs])
    fqs *= rng.uniform(1.5, 4.0, (n, 1))
    fqs += rng.standard_normal((n, system.n_q)) * 200.0
    return qs, fqs


def infeasible_table(n: int) -> str:
    """p50, p99 and max of ``allocate()`` on ``n`` infeasible requests, per built-in backend.

    Each backend alone (``fallback=False``), in both infeasible modes, on the
    paper system and the spatial example; the status counts say how the
    requests ended (LS = least squares, S = scaled, H = hold, O = optimal).
    Times are the calling thread's CPU time (``time.thread_time``): on a shared
    machine the wall time's tail is the scheduler's (a preempted call waits
    for a time slice); the wall-time maximum is printed beside it.
    """
    clock, wall = time.thread_time, time.perf_counter
    lines = ["| system | backend | mode | median [us] | p99 [us] | max [us] | max wall [us] | "
             "statuses (O/S/LS/H) |", "|---|---|---|---|---|---|---|---|"]
    backends = [b for b in ("dualnewton", "daqp", "proxsuite", "osqp")
                if b in available_backends()]
    for system in (models.paper_planar(), models.spatial_example()):
        qs, fqs = infeasible_requests(system, n)
        for name in backends:
            for mode in ("least_squares", "scale"):
                alloc = Allocator(system, name, infeasible=mode, fallback=False)
                times, walls = np.empty(n), np.empty(n)
                count = {s: 0 for s in ("optimal", "scaled", "least_squares", "hold")}
                for i, (q, fq) in enumerate(zip(qs, fqs)):
                    t0, w0 = clock(), wall()
                    res = alloc.allocate(q, fq)
                    times[i], walls[i] = clock() - t0, wall() - w0
                    count[res.status.value] = count.get(res.status.value, 0) + 1
                med, p99 = _stats(times)
                lines.append(
                    f"| {system.name} | {name} | {mode} | {us(med)} | {us(p99)} | "
                    f"{us(float(times.max()))} | {us(float(walls.max()))} | "
                    f"{'/'.join(str(v) for v in count.values())} |")
    return "\n".join(lines)


@results_page("allocation", "Allocation: time per tick, per backend and against solve_qp")
def main(argv: list[str] | None = None) -> int:
    """Run and print the Markdown tables, then the speed targets against them."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--ticks", type=int, default=4000, help="ticks timed along the path")
    parser.add_argument("--lap", type=float, default=20.0, help="seconds per lap of the circle")
    parser.add_argument("--infeasible", type=int, default=1000,
                        help="infeasible requests per backend and mode (0: skip that table)")
    add_results_options(parser)
    args = parser.parse_args(argv)
    quick_sizes(args, parser, ticks=50, lap=1.0, infeasible=5)
    load_start = os.getloadavg()
    paper = models.paper_planar()
    qs, fqs = requests(args.ticks, args.lap)
    clock = time.perf_counter
    rows = []
    backends = [b for b in ("dualnewton", "daqp", "proxsuite", "osqp")
                if b in available_backends()]
    for name in backends:
        alloc = Allocator(paper, name)
        times = _time_allocate(alloc, qs, fqs)
        # the pre-check alone, on the same sequence (a fresh one: the same refreshes)
        pre = np.empty(len(qs))
        probe = FqPrecheck(*paper.actuator_bounds())
        jat = np.zeros((paper.n_q, paper.n_a))
        for i, (q, fq) in enumerate(zip(qs, fqs)):
            paper.actuation_matrix(q, out=jat)
            t0 = clock()
            probe.check(jat, fq)
            pre[i] = clock() - t0
        rows.append((name, *_stats(times), float(np.median(pre)), float(np.mean(pre)),
                     float(np.mean(times)), alloc.diagnostics().precheck_refreshes))
    # baselines on the same QPs
    import daqp

    probs, t_qps = _solve_qp_baseline(paper, qs, fqs)
    n = paper.n_a
    sense = np.r_[np.zeros(n), np.full(paper.n_q, 5)].astype(np.int32)
    model = daqp.Model()
    p0 = probs[0]
    model.setup(p0.H, p0.g, p0.A, np.r_[p0.upper, p0.b], np.r_[p0.lower, p0.b], sense)
    t_bare = np.empty(len(probs))
    for i, p in enumerate(probs):
        bu, bl = np.r_[p.upper, p.b], np.r_[p.lower, p.b]
        t0 = clock()
        model.update(f=p.g, A=p.A, bupper=bu, blower=bl)
        model.solve()
        t_bare[i] = clock() - t0
    from hctctrl.allocation.backends import make_backend

    dn = make_backend("dualnewton", n, paper.n_q)
    dn.solve(p0.H, p0.g, p0.A, p0.b, p0.lower, p0.upper, True)
    t_dn = np.empty(len(probs))
    for i, p in enumerate(probs):
        t0 = clock()
        dn.solve(p.H, p.g, p.A, p.b, p.lower, p.upper, False)
        t_dn[i] = clock() - t0
    dn_med, dn_p99 = _stats(t_dn)
    ct_med, ct_p99 = _stats(time_compiled_tick(Allocator(paper), qs, fqs))
    t_disp, t_entry = time_tick_from_python(Allocator(paper), np.ascontiguousarray(qs),
                                            np.ascontiguousarray(fqs))
    disp_med, disp_p99 = _stats(t_disp)
    entry_med, entry_p99 = _stats(t_entry)
    many_rate, many_overall = time_allocate_many(Allocator(paper), qs, fqs)
    qps_med, qps_p99 = _stats(t_qps)
    bare_med, bare_p99 = _stats(t_bare)
    dn_row_med = next(r for r in rows if r[0] == "dualnewton")[1]
    print(f"machine: {machine()}; {len(qs)} ticks at 1 kHz along the circle "
          f"({args.lap:g} s per lap), J_a^T new every tick\n")
    print("| call | median [us] | p99 [us] | vs solve_qp(proxqp), medians | pre-check share, "
          "medians | pre-check share, means (refreshes included) | F_q refreshes |")
    print("|---|---|---|---|---|---|---|")
    for name, med, p99, pre_med, pre_mean, mean, refr in rows:
        share = (f"{100 * pre_med / med:.0f} % | {100 * pre_mean / mean:.0f} %"
                 if name != "dualnewton" else "not run (compiled tick) | -")
        print(f"| Allocator('{name}').allocate | {us(med)} | {us(p99)} | "
              f"{qps_med / med:.1f}x faster | {share} | {refr} |")
    print(f"| qpsolvers.solve_qp(proxqp) | {us(qps_med)} | {us(qps_p99)} | 1.0x | - | - | - |")
    print(f"| bare daqp.Model update+solve | {us(bare_med)} | {us(bare_p99)} | "
          f"{qps_med / bare_med:.1f}x faster | - | - | - |")
    print(f"| dualnewton backend solve (warm, same QPs) | {us(dn_med)} | {us(dn_p99)} | "
          f"{qps_med / dn_med:.1f}x faster | - | - | - |")
    print(f"| compiled tick from a numba loop (per tick, {CHUNK}-tick chunks) | {us(ct_med)} | "
          f"{us(ct_p99)} | {qps_med / ct_med:.1f}x faster | - | - | - |")
    print(f"| compiled tick called from Python, numba's dispatcher | {us(disp_med)} | "
          f"{us(disp_p99)} | {qps_med / disp_med:.1f}x faster | - | - | - |")
    print(f"| compiled tick called from Python, its entry point (as allocate() calls it) | "
          f"{us(entry_med)} | {us(entry_p99)} | {qps_med / entry_med:.1f}x faster | - | - | - |")
    print(f"| Allocator.allocate_many (per row, median of 200-row batches) | "
          f"{us(1.0 / many_rate)} | - | {qps_med * many_rate:.1f}x faster | - | - | - |")
    headline("allocate(), paper system, median", f"{us(dn_row_med)} us")
    headline("allocate() against qpsolvers.solve_qp(proxqp), medians",
             f"{qps_med / dn_row_med:.1f}x faster")
    headline("compiled tick from a numba loop", f"{us(ct_med)} us")
    print(f"\nallocate() median {us(dn_row_med)} us = compiled tick through its entry point "
          f"{us(entry_med)} us + {us(dn_row_med - entry_med)} us of Python around it "
          f"(input checks, f_q copy, output arrays, the result); numba's dispatcher would add "
          f"{us(disp_med - entry_med)} us")
    print(f"\nallocate_many: {many_rate:,.0f} allocations per second (median batch of 200 "
          f"rows); {many_overall:,.0f} per second over the whole sequence's wall time")
    # the spatial example (9 coordinates, 13 actuators)
    spatial = models.spatial_example()
    sq, sfq = spatial_requests(len(qs))
    s_med, s_p99 = _stats(_time_allocate(Allocator(spatial, "daqp"), sq, sfq))
    d_med, d_p99 = _stats(_time_allocate(Allocator(spatial, "dualnewton"), sq, sfq))
    sc_med, sc_p99 = _stats(time_compiled_tick(Allocator(spatial), sq, sfq))
    b_med, b_p99 = _stats(_solve_qp_baseline(spatial, sq, sfq)[1])
    ev_times, tick_times = _time_model_and_allocate(spatial, sq, sfq)
    e_med, e_p99 = _stats(ev_times)
    k_med, k_p99 = _stats(tick_times)
    print(f"\nspatial_example ({spatial.n_q} coordinates, {spatial.n_a} actuators), {len(sq)} "
          "ticks drifting around the default pose, J_a^T new every tick\n")
    print("| call | median [us] | p99 [us] | vs solve_qp(proxqp), medians |")
    print("|---|---|---|---|")
    print(f"| Allocator('dualnewton').allocate | {us(d_med)} | {us(d_p99)} | "
          f"{b_med / d_med:.1f}x faster |")
    print(f"| Allocator('daqp').allocate | {us(s_med)} | {us(s_p99)} | "
          f"{b_med / s_med:.1f}x faster |")
    print(f"| compiled tick from a numba loop | {us(sc_med)} | {us(sc_p99)} | "
          f"{b_med / sc_med:.1f}x faster |")
    print(f"| qpsolvers.solve_qp(proxqp) | {us(b_med)} | {us(b_p99)} | 1.0x |")
    print(f"| dynamics_evaluator().evaluate (M, C qd + D + Q, x_e, J_e, Jdot_e qd) | "
          f"{us(e_med)} | {us(e_p99)} | - |")
    print(f"| evaluate + Allocator('daqp').allocate (one controller tick's model work) | "
          f"{us(k_med)} | {us(k_p99)} | {b_med / k_med:.1f}x faster |")
    # 40 actuators on 9 coordinates
    big = spatial_many_actuators(40)
    t0 = clock()
    big_alloc = Allocator(big)
    build_warm = clock() - t0
    build = build_in_fresh_process(40)
    bq, bfq = drift_requests(big, len(qs))
    g_med, g_p99 = _stats(_time_allocate(big_alloc, bq, bfq))
    gd_med, gd_p99 = _stats(_time_allocate(Allocator(big, "daqp"), bq, bfq))
    gb_med, gb_p99 = _stats(_solve_qp_baseline(big, bq, bfq)[1])
    print(f"\n{big.name} (spatial_example + {big.n_a - spatial.n_a} vectored thrusters: "
          f"{big.n_q} coordinates, {big.n_a} actuators), {len(bq)} ticks drifting, "
          f"pre-check: {big_alloc.diagnostics().precheck}\n")
    print("| call | median [us] | p99 [us] | vs solve_qp(proxqp), medians |")
    print("|---|---|---|---|")
    print(f"| Allocator(system) construction, fresh process (kernels from numba's cache) | "
          f"{build * 1e3:.0f} ms | - | - |")
    print(f"| Allocator(system) construction, kernels already loaded | "
          f"{build_warm * 1e3:.0f} ms | - | - |")
    print(f"| Allocator('dualnewton').allocate | {us(g_med)} | {us(g_p99)} | "
          f"{gb_med / g_med:.1f}x faster |")
    print(f"| Allocator('daqp').allocate | {us(gd_med)} | {us(gd_p99)} | "
          f"{gb_med / gd_med:.1f}x faster |")
    print(f"| qpsolvers.solve_qp(proxqp) | {us(gb_med)} | {us(gb_p99)} | 1.0x |")
    dn_row = next(r for r in rows if r[0] == "dualnewton")
    checks = [
        ("allocate() median <= 4 us (paper)", dn_row[1] <= 4e-6, f"{us(dn_row[1])} us"),
        (">= 15x faster than solve_qp(proxqp)", qps_med / dn_row[1] >= 15.0,
         f"{qps_med / dn_row[1]:.1f}x"),
        ("faster than the bare daqp.Model update+solve", dn_row[1] < bare_med,
         f"{us(dn_row[1])} vs {us(bare_med)} us"),
        ("compiled tick from a numba loop <= 1.5 us", ct_med <= 1.5e-6, f"{us(ct_med)} us"),
        ("spatial example allocate() <= 6 us", d_med <= 6e-6, f"{us(d_med)} us"),
        ("40 actuators: allocator built in <= 2 s", build <= 2.0, f"{build:.2f} s"),
        ("40 actuators: allocate() <= 30 us", g_med <= 30e-6, f"{us(g_med)} us"),
    ]
    load_end = os.getloadavg()[0]
    print(f"\nspeed targets, this run (load average {load_start[0]:.2f} at the start, "
          f"{load_end:.2f} here; 2 cores shared: medians move with it):\n")
    print("| target | this run | |")
    print("|---|---|---|")
    for text, ok, value in checks:
        print(f"| {text} | {value} | {'met' if ok else 'MISSED'} |")
    print("\npre-check size against actuators (the QP's certificates decide where it is off)\n")
    print(precheck_scaling_table())
    if args.infeasible > 0:
        print(f"\ninfeasible requests: {args.infeasible} per system, random configurations "
              "(+-0.3 around the default), requests 1.5-4x a point of the box image plus noise; "
              "each backend alone (fallback=False)\n")
        print(infeasible_table(args.infeasible))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
