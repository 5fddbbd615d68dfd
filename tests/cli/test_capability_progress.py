"""A long capability run shows its progress in points (--points 100000 was silent for minutes)."""

from __future__ import annotations

import dataclasses

import numpy as np

import hctctrl.cli.capability_cmd as capability_cmd
from hctctrl.capability import capability_along_path
from hctctrl.capability.paths import circle_path, vehicle_circle_path
from hctctrl.cli import main
from hctctrl.models import paper_planar


def test_the_bars_count_points_of_the_path_and_of_each_force_set(tmp_path, capsys, monkeypatch):
    # one bar of one "path" step per system, and none while the path was integrated
    from contextlib import contextmanager

    bars = []

    @contextmanager
    def record(total, desc, enable=True, *, unit, rate_after_first=False):
        bars.append({"total": total, "desc": desc, "unit": unit, "steps": []})
        yield bars[-1]["steps"].append

    monkeypatch.setattr(capability_cmd, "CHUNK", 10)
    monkeypatch.setattr(capability_cmd, "progress_bar", record)
    assert main(["capability", "--points", "30", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    assert [(b["desc"], b["unit"], b["total"], sum(b["steps"])) for b in bars] == [
        ("path (inverse kinematics)", "point", 30, 30),
        ("F_e along path (hct)", "point", 30, 30),
        ("F_e along path (cable_free)", "point", 30, 30)]
    assert bars[1]["steps"] == [10, 10, 10] and len(bars[0]["steps"]) == 29


def test_a_real_bar_says_points(tmp_path, capsys):
    assert main(["capability", "--points", "20", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert "path (inverse kinematics):" in err and "F_e along path (hct):" in err
    assert "point/s" in err and "path/s" not in err


def test_chunks_give_the_result_of_one_call(monkeypatch):
    system = paper_planar()
    qs = vehicle_circle_path(system, n_points=23).q
    s = np.array([0.0, -1.0])
    done = []
    monkeypatch.setattr(capability_cmd, "CHUNK", 7)
    chunked = capability_cmd.along_path_in_chunks(system, qs, s, done.append)
    whole = capability_along_path(system, qs, s)
    assert done == [7, 7, 7, 2]
    for f in dataclasses.fields(whole):
        a, b = getattr(chunked, f.name), getattr(whole, f.name)
        if isinstance(b, np.ndarray):
            np.testing.assert_array_equal(a, b)
        else:
            assert a == b, f.name


def test_circle_path_reports_each_point():
    done = []
    path = circle_path(paper_planar(), n_points=12, progress=done.append)
    assert sum(done) == 12 == path.q.shape[0]
