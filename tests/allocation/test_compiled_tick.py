"""The compiled tick (``allocate``'s first call), ``compiled_tick()`` and ``allocate_many``.

Every answer the compiled tick certifies is compared with DAQP's optimum of
the same QP (``Allocator.problem`` taken just before the call) or checked
from scratch (an LP finds sign-correct multipliers); infeasible requests must
come out as the general path's least-squares or scaled answers (a DAQP
allocator, which never takes the compiled tick, on the same sequence).

The 10,000-request runs take a few seconds per system on a shared 2-core
machine, well under the 20 s at which CI would get a smaller slice:
CI runs all of them.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from qp_checks import check_kkt, kkt_holds, lp_feasible, rel
from random_systems import random_q, random_system

from benchmarks.allocation import spatial_many_actuators
from hctctrl import AllocationError, models
from hctctrl.allocation import AllocationStatus, Allocator
from hctctrl.allocation import tick as codes
from hctctrl.allocation.backends import make_backend

PAPER = models.paper_planar()
SPATIAL = models.spatial_example()
WORK_CLASS = models.work_class()
BUILTIN = [PAPER, SPATIAL, WORK_CLASS]
IDS = ["paper", "spatial", "work_class"]
N_FEASIBLE = 10_000


def _request(system, rng, lo, hi, infeasible=False):
    q = random_q(system, rng)
    fq = system.actuation_matrix(q) @ rng.uniform(lo, hi)
    if infeasible:
        fq = fq + rng.standard_normal(system.n_q) * rng.choice([300.0, 3000.0])
    return q, fq


def _drift(system, n, seed):
    """``n`` configurations drifting from the default one, with smooth feasible requests."""
    rng = np.random.default_rng(seed)
    lo, hi = system.actuator_bounds()
    qs = system.default_configuration() + np.cumsum(
        rng.standard_normal((n, system.n_q)) * 1e-3, axis=0)
    t = np.arange(n)[:, None] * 1e-3
    f = 0.5 * (lo + hi) + 0.4 * (hi - lo) * np.sin(2 * np.pi * t + np.arange(system.n_a))
    return qs, np.array([system.actuation_matrix(q) @ fi for q, fi in zip(qs, f)])


def _against_daqp(system, n, seed):
    """``n`` random feasible requests through ``allocate``: DAQP's optimum of the same QP."""
    rng = np.random.default_rng(seed)
    alloc = Allocator(system)
    daqp = make_backend("daqp", system.n_a, system.n_q)
    lo, hi = alloc.bounds
    worst, certified = 0.0, 0
    for _ in range(n):
        q, fq = _request(system, rng, lo, hi)
        p = alloc.problem(q, fq)
        res = alloc.allocate(q, fq)
        ref = daqp.solve(p.H, p.g, p.A, p.b, p.lower, p.upper, False)
        assert res.status is AllocationStatus.OPTIMAL and res.feasible, res.note
        assert ref.status == "solved"
        err = rel(res.f_a, ref.x)
        if err > 1e-9 and not kkt_holds(p, ref.x):  # DAQP off at its own accuracy
            check_kkt(p, res.f_a)
            continue
        worst = max(worst, err)
        certified += res.precheck == "certified"
    return worst, certified


@pytest.mark.parametrize("system", BUILTIN, ids=IDS)
def test_feasible_requests_through_allocate_equal_daqp(system):
    """10,000 random feasible requests: DAQP's optimum to 1e-9 relative."""
    worst, certified = _against_daqp(system, N_FEASIBLE, 171)
    assert worst <= 1e-9
    assert certified == N_FEASIBLE  # all of them came out of the compiled tick


def test_random_systems_through_allocate_equal_daqp():
    for seed in range(10):
        worst, _ = _against_daqp(random_system(seed), 300, 172 + seed)
        assert worst <= 1e-9


@pytest.mark.parametrize("mode", ["least_squares", "scale"])
@pytest.mark.parametrize("system", BUILTIN, ids=IDS)
def test_infeasible_requests_get_the_general_paths_answer(system, mode):
    """2,000 requests pushed off F_q: the same status and command as a DAQP allocator.

    Least squares: 1e-9 relative (both allocators hand it to DAQP). Scaled:
    1e-8, as the scaled request is solved by each allocator's own exact
    backend, and DAQP stops up to 1e-9 relative short of an active bound
    (seen: -73.29999993 N for a bound of -73.3 N).
    """
    rng = np.random.default_rng(173)
    a1 = Allocator(system, infeasible=mode)
    a2 = Allocator(system, "daqp", infeasible=mode)
    lo, hi = a1.bounds
    n_infeasible = 0
    for _ in range(2000):
        q, fq = _request(system, rng, lo, hi, infeasible=True)
        r1, r2 = a1.allocate(q, fq), a2.allocate(q, fq)
        assert r1.status is r2.status and r1.feasible == r2.feasible, (r1.note, r2.note)
        assert rel(r1.f_a, r2.f_a) <= (1e-9 if mode == "least_squares" else 1e-8)
        n_infeasible += not r1.feasible
        a1.f_prev = a2.f_prev  # the same continuity term next tick
    assert n_infeasible > 1500


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 100_000), continuity=st.sampled_from([0.0, 1e-4, 1e-2]),
       rate=st.booleans(), cut=st.integers(-1, 7), infeasible=st.floats(0.0, 1.0))
def test_allocate_never_returns_an_uncertified_optimum(seed, continuity, rate, cut, infeasible):
    """Random systems, R = 0 or not, rate limits, a failed actuator: "optimal" passes KKT.

    Every OPTIMAL answer is checked from scratch against the QP the call solved
    (``problem()`` just before it); a request the LP finds feasible is never
    reported infeasible, and an infeasible one never optimal.
    """
    rng = np.random.default_rng(seed)
    system = random_system(seed % 50)
    lo0, hi0 = system.actuator_bounds()
    alloc = Allocator(system, continuity=continuity,
                      rate_limit=0.2 * (hi0 - lo0) if rate else None)
    if 0 <= cut < system.n_a:
        mask = np.ones(system.n_a, dtype=bool)
        mask[cut] = False
        alloc.set_available(mask)
    alloc.f_prev = rng.uniform(*alloc.bounds)
    lo, hi = alloc.bounds
    for _ in range(8):
        q, fq = _request(system, rng, lo, hi, infeasible=rng.random() < infeasible)
        p = alloc.problem(q, fq)
        res = alloc.allocate(q, fq)
        feasible = lp_feasible(p)
        assert res.feasible == feasible or (rate and res.feasible), (res.status, res.note)
        if res.status is AllocationStatus.OPTIMAL:
            assert feasible
            check_kkt(p, res.f_a)


TICK = codes.kernel()


@nb.njit(cache=True)
def _user_loop(model, data, qs, fqs, f_prev, f_a, achieved, out, code_out):  # pragma: no cover
    """A user's compiled control loop around the tick (a global: compiled in, cached)."""
    for i in range(qs.shape[0]):
        code, _ = TICK(model, data, qs[i], fqs[i], f_prev, f_a, achieved)
        code_out[i] = code
        out[i] = f_a
        f_prev[:] = f_a


@pytest.mark.parametrize("system", BUILTIN, ids=IDS)
def test_compiled_tick_from_a_numba_loop_equals_allocate(system):
    """10,000 random feasible requests: the user's tick in a numba loop gives ``allocate``'s bits.

    ``allocate`` is DAQP's optimum on the same requests
    (:func:`test_feasible_requests_through_allocate_equal_daqp`).
    """
    rng = np.random.default_rng(176)
    lo, hi = system.actuator_bounds()
    rows = [_request(system, rng, lo, hi) for _ in range(N_FEASIBLE)]
    qs, fqs = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
    alloc = Allocator(system)
    ct = alloc.compiled_tick()
    ref = np.array([alloc.allocate(q, fq).f_a for q, fq in zip(qs, fqs)])

    f_prev, f_a, achieved = ct.buffers()
    out, code_out = np.empty((len(qs), system.n_a)), np.empty(len(qs), dtype=np.int64)
    assert ct.function is TICK
    _user_loop(ct.model, ct.data, qs, fqs, f_prev, f_a, achieved, out, code_out)
    assert np.all(code_out == codes.OPTIMAL)
    assert np.array_equal(out, ref)
    assert np.allclose(achieved, system.actuation_matrix(qs[-1]) @ f_a, rtol=0, atol=1e-9)


def test_tick_model_and_data_name_their_fields_and_a_fault_builds_a_new_model():
    """The pair's fields by name; data are independent; set_available leaves old models alone."""
    from hctctrl.allocation import _dualnewton
    from hctctrl.allocation._tick_model import TickModel

    alloc = Allocator(PAPER, rate_limit=np.full(PAPER.n_a, 50.0))
    ct = alloc.compiled_tick()
    model, data = ct.model, ct.data
    lo, hi = alloc.bounds
    assert (model.n_a, model.n_q, model.spatial, model.has_rate) == (8, 5, False, True)
    assert np.array_equal(model.lower, lo) and np.array_equal(model.upper, hi)
    assert np.array_equal(model.rate, np.full(8, 50.0)) and model.tol2 == 1e-12
    assert np.array_equal(model.neg_wf, -alloc.weights * alloc.f_ref)
    assert data.jat.shape == (5, 8) and np.array_equal(data.jat, model.jat_constant)
    q = PAPER.default_configuration()
    f_prev, f_a, achieved = ct.buffers()
    assert ct(q, PAPER.actuation_matrix(q) @ f_prev, f_prev, f_a, achieved)[0] == codes.OPTIMAL
    assert np.array_equal(data.jat, PAPER.actuation_matrix(q))
    assert set(data.kkt()) == set(_dualnewton.INFO_FIELDS)
    assert data.kkt()["equality"] <= 1e-12
    other = ct.new_data()  # a cold start of its own
    assert not np.any(other.y) and np.array_equal(other.jat, model.jat_constant)
    # a model built by hand from the system and the options is the allocator's, bit for bit
    mine = TickModel.build(PAPER.actuation, alloc.options, lo.copy(), hi.copy(), 60)
    f_prev2, f_a2, achieved2 = ct.buffers()
    TICK(mine, mine.create_data(), q, PAPER.actuation_matrix(q) @ f_prev2, f_prev2, f_a2,
         achieved2)
    assert np.array_equal(f_a2, f_a)
    # a fault: the allocator's tick gets a new model; the old one is unchanged
    alloc.set_available({"thruster_1": False})
    assert model.upper[0] == hi[0] > 0.0
    assert alloc.compiled_tick().model.upper[0] == 0.0
    res = alloc.allocate(q, PAPER.actuation_matrix(q) @ np.clip(alloc.f_prev, *alloc.bounds))
    assert res.precheck == "certified" and res.f_a[0] == 0.0


def test_a_warm_started_compiled_tick_continues_allocate_bit_for_bit():
    """``compiled_tick(warm_start=True)`` after 300 ``allocate`` calls: the next 300 answers."""
    qs, fqs = _drift(SPATIAL, 600, 178)
    a, b = Allocator(SPATIAL), Allocator(SPATIAL)
    for q, fq in zip(qs[:300], fqs[:300]):
        a.allocate(q, fq)
        b.allocate(q, fq)
    ref = np.array([a.allocate(q, fq).f_a for q, fq in zip(qs[300:], fqs[300:])])
    ct = b.compiled_tick(warm_start=True)
    assert np.any(ct.data.y) and not np.any(b.compiled_tick().data.y)
    f_prev, f_a, achieved = ct.buffers()
    out, code_out = np.empty((300, SPATIAL.n_a)), np.empty(300, dtype=np.int64)
    _user_loop(ct.model, ct.data, qs[300:], fqs[300:], f_prev, f_a, achieved, out, code_out)
    assert np.all(code_out == codes.OPTIMAL) and np.array_equal(out, ref)


def test_compiled_tick_codes_for_bad_and_infeasible_requests():
    """Non-finite input, a zero-length cable, an infeasible request (a hold), a fault."""
    alloc = Allocator(PAPER)
    ct = alloc.compiled_tick()
    q = PAPER.default_configuration()
    f_prev, f_a, achieved = ct.buffers()
    fq = PAPER.actuation_matrix(q) @ f_prev
    assert ct(q, fq, f_prev, f_a, achieved)[0] == codes.OPTIMAL
    assert ct(q, np.full(5, np.nan), f_prev, f_a, achieved)[0] == codes.BAD_INPUT
    anchor = PAPER.description.cables[0].anchor
    attach = PAPER.description.cables[0].attachment
    q_bad = q.copy()
    q_bad[:3] = (anchor[0] - attach[0], anchor[1] - attach[1], 0.0)
    assert ct(q_bad, fq, f_prev, f_a, achieved)[0] == codes.ZERO_CABLE
    code, _ = ct(q, np.full(5, 1e6), f_prev, f_a, achieved)
    lo, hi = alloc.bounds
    assert code == codes.INFEASIBLE and np.array_equal(f_a, np.clip(f_prev, lo, hi))
    # a snapshot: a fault after compiled_tick() is seen by the next compiled_tick() only
    mask = np.ones(PAPER.n_a, dtype=bool)
    mask[0] = False
    alloc.set_available(mask)
    ct2 = alloc.compiled_tick()
    f_prev, f_a, achieved = ct2.buffers()
    assert ct2(q, PAPER.actuation_matrix(q) @ f_prev, f_prev, f_a, achieved)[0] == codes.OPTIMAL
    assert f_a[0] == 0.0
    with pytest.raises(AllocationError, match=r"compiled_tick\(\) needs the dualnewton backend.*"
                       r"solver = 'daqp'"):
        Allocator(PAPER, "daqp").compiled_tick()


def test_allocate_many_equals_a_loop_of_allocate():
    """Feasible and infeasible rows mixed: the same commands, statuses and notes as a loop."""
    rng = np.random.default_rng(174)
    for system in (PAPER, SPATIAL):
        lo, hi = system.actuator_bounds()
        rows = [_request(system, rng, lo, hi, infeasible=rng.random() < 0.2) for _ in range(300)]
        qs, fqs = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
        a1, a2 = Allocator(system), Allocator(system)
        loop = [a1.allocate(q, fq) for q, fq in zip(qs, fqs)]
        batch = a2.allocate_many(qs, fqs)
        assert np.array_equal(batch.f_a, np.array([r.f_a for r in loop]))
        assert np.array_equal(batch.achieved, np.array([r.achieved for r in loop]))
        assert batch.status == tuple(r.status for r in loop)
        assert batch.notes == tuple(r.note for r in loop)
        assert np.array_equal(batch.feasible, [r.feasible for r in loop])
        assert 0 < batch.compiled.sum() < len(qs) and batch.rate > 0.0
        assert a2.ticks == a1.ticks == len(qs) and np.array_equal(a2.f_prev, a1.f_prev)
        assert not batch.f_a.flags.writeable


def test_results_of_the_compiled_tick_are_frozen_and_pickle():
    """The slotted result built through its mutable twin behaves like any other."""
    import dataclasses
    import pickle

    alloc = Allocator(PAPER)
    q = PAPER.default_configuration()
    res = alloc.allocate(q, PAPER.actuation_matrix(q) @ alloc.f_prev)
    assert type(res).__name__ == "AllocationResult" and res.precheck == "certified"
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.note = "x"  # type: ignore[misc]
    back = pickle.loads(pickle.dumps(res))
    assert np.array_equal(back.f_a, res.f_a) and back.status is res.status
    assert dataclasses.replace(res, note="n").note == "n" and not res.f_a.flags.writeable


def test_allocate_many_checks_its_input():
    alloc = Allocator(PAPER)
    q = PAPER.default_configuration()
    with pytest.raises(AllocationError, match=r"qs must have shape \(N, 5\), got \(5,\)"):
        alloc.allocate_many(q, np.zeros((1, 5)))
    with pytest.raises(AllocationError, match=r"f_qs\[1\] = .* contains NaN or inf"):
        alloc.allocate_many(np.array([q, q]), np.array([np.zeros(5), np.full(5, np.nan)]))
    with pytest.raises(AllocationError, match=r"qs has 2 rows and f_qs 1"):
        alloc.allocate_many(np.array([q, q]), np.zeros((1, 5)))


def test_forty_actuators_exact_against_daqp_and_the_precheck_says_why_it_is_off():
    """spatial_example with 27 extra vectored thrusters: no F_q (too large), exact QP answers."""
    system = spatial_many_actuators(40)
    assert system.n_a == 40 and system.n_q == 9
    alloc = Allocator(system)
    assert alloc.diagnostics().precheck.startswith("off: F_q too large to build")
    assert "C(37, 5) = 435,897 column combinations" in alloc.diagnostics().precheck
    daqp = make_backend("daqp", system.n_a, system.n_q)
    rng = np.random.default_rng(175)
    lo, hi = alloc.bounds
    n_inf = 0
    for k in range(300):
        q, fq = _request(system, rng, lo, hi, infeasible=k % 5 == 0)
        p = alloc.problem(q, fq)
        res = alloc.allocate(q, fq)
        ref = daqp.solve(p.H, p.g, p.A, p.b, p.lower, p.upper, False)
        assert (res.status is AllocationStatus.OPTIMAL) == (ref.status == "solved")
        if ref.status == "solved":
            assert res.precheck == "off" and rel(res.f_a, ref.x) <= 1e-9
        else:
            n_inf += 1
            assert res.status is AllocationStatus.LEAST_SQUARES and not lp_feasible(p)
    assert n_inf > 30
