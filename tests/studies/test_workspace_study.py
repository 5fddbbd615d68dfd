"""Workspace study: the grid, chunking, the Dask engine against the single-process result."""

from __future__ import annotations

import numpy as np
import pytest

from hctctrl.capability import end_effector_force_set
from hctctrl.studies.workspace import (
    GridError,
    chunk_configurations,
    chunks_of,
    evaluate_chunk,
    parse_grid,
    run_workspace,
)

SMALL = "x=5:45:4,depth=4:16:3,pitch=-0.2:0.2:3,arm=-1:1:2"


def _collect(system, scheduler, workers=None):
    got: dict[int, dict] = {}
    res = run_workspace(system, parse_grid(SMALL), scheduler=scheduler, workers=workers,
                        chunk_size=20, on_chunk=lambda c, cols: got.__setitem__(c.index, cols))
    return res, got


def test_grid_parsing_and_chunks_cover_every_configuration(paper):
    g = parse_grid(SMALL)
    assert g.size(paper) == 4 * 3 * 3 * 4
    chunks = chunks_of(g, paper, target=20)
    qs = np.concatenate([chunk_configurations(g, paper, c) for c in chunks])
    assert qs.shape == (g.size(paper), paper.n_q)
    assert len({tuple(q) for q in qs}) == qs.shape[0]  # no configuration twice
    assert set(qs[:, 0]) == set(g.x) and set(qs[:, 1]) == set(g.depth)
    assert parse_grid("arm=fixed").arm is None
    for bad, msg in (("x=1:2", "LO:HI:N"), ("y=1:2:3", "AXIS"), ("x=1:2:0", "between"),
                     ("x=nan", "finite"), ("x=1,x=2", "twice"), ("pitch=a:b:3", "numbers"),
                     ("depth=-5:0:3", "above the surface.*LO >= 0")):
        with pytest.raises(GridError, match=msg):
            parse_grid(bad)


def test_the_last_chunks_are_halved(paper):
    """Whole cells in order, none twice; the cells of the last two chunks in four halves."""
    g = parse_grid("x=1:49:51,depth=2:22:21,pitch=-0.3:0.3:7,arm=-1.2:1.2:4")
    chunks = chunks_of(g, paper, target=8192)
    step = 8192 // (7 * 16)
    sizes = [c.stop - c.start for c in chunks]
    assert [c.start for c in chunks[1:]] == [c.stop for c in chunks[:-1]]
    assert chunks[0].start == 0 and chunks[-1].stop == 51 * 21
    assert sizes[:-4] == [step] * (len(chunks) - 4)
    assert max(sizes[-4:]) == -(-step // 2) and sum(sizes[-4:]) == 51 * 21 - step * (
        len(chunks) - 4)
    assert [c.index for c in chunks] == list(range(len(chunks)))


def test_chunk_equals_the_point_by_point_force_sets(paper):
    """A chunk's alpha_max and task fit against end_effector_force_set at a few rows."""
    from hctctrl.model.toml_io import description_to_toml
    from hctctrl.studies.workspace import StudyArgs

    g = parse_grid(SMALL)
    study = StudyArgs(description_to_toml(paper.description),
                      description_to_toml(paper.without_cables().description), g, (0.0, -1.0),
                      150.0)
    c = chunks_of(g, paper, target=20)[1]
    cols = evaluate_chunk(c, study)
    qs = chunk_configurations(g, paper, c)
    free = paper.without_cables()
    for i in range(0, qs.shape[0], 5):
        for tag, system in (("hct", paper), ("free", free)):
            fe = end_effector_force_set(system, qs[i])
            lo, hi = fe.ray_range([0.0, -1.0])
            assert cols[f"{tag}_alpha_max"][i] == pytest.approx(hi, rel=1e-9, nan_ok=True)
            assert bool(cols[f"{tag}_fits"][i]) == fe.contains([0.0, -150.0])


def test_local_cluster_equals_single_process(paper):
    """Two Dask workers (threads, processes=False: fast in CI) give the same arrays exactly."""
    pytest.importorskip("distributed", reason="needs the scale extra: pip install 'hctctrl[scale]'")
    ref, ref_cols = _collect(paper, "synchronous")
    res, cols = _collect(paper, "local", workers=2)
    assert ref.summary["points_evaluated"] == res.summary["points_evaluated"] == 144
    assert sorted(cols) == sorted(ref_cols) and len(cols) > 2
    for i in ref_cols:
        for k in ref_cols[i]:
            np.testing.assert_array_equal(cols[i][k], ref_cols[i][k], err_msg=k)
    np.testing.assert_array_equal(res.maps.best_hct, ref.maps.best_hct)
    assert res.summary["alpha_max_quantiles_N"] == ref.summary["alpha_max_quantiles_N"]
    assert res.summary["share_task_fits"] == ref.summary["share_task_fits"]
    for r in (ref, res):  # every chunk's CPU and wall time in its worker
        cpu, wall = r.summary["engine"]["chunk_cpu_s"], r.summary["engine"]["chunk_wall_s"]
        assert len(cpu) == len(wall) == r.summary["chunks"]
        assert all(c > 0.0 for c in cpu) and all(w > 0.0 for w in wall)
