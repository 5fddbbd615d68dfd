"""``hctctrl capability``: the --paper preset end to end, path options, bad input."""

from __future__ import annotations

import csv
import re

import numpy as np
import pytest

from hctctrl import models
from hctctrl.cli import main


def _run(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse rejects the value
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_paper_preset_writes_figure_csv_and_the_three_numbers(tmp_path, capsys):
    code, out, _ = _run(["capability", "--paper", "--out", str(tmp_path), "--no-progress"], capsys)
    assert code == 0
    assert (tmp_path / "capability.png").stat().st_size > 10_000
    rows = list(csv.DictReader((tmp_path / "capability.csv").open()))
    assert len(rows) == 360
    hct = np.array([float(r["hct_alpha_max_N"]) for r in rows])
    free = np.array([float(r["cable_free_alpha_max_N"]) for r in rows])
    gap = np.abs(np.array([float(r["hct_alpha_min_N"]) - float(r["cable_free_alpha_min_N"])
                           for r in rows]))
    assert hct.min() >= 975.0 and free.max() <= 65.0 and gap.max() <= 20.0
    q = np.array([[float(r[f"q{i}"]) for i in range(5)] for r in rows])
    assert np.ptp(q[:, 2:], axis=0).max() == 0.0  # vehicle path: attitude and arm fixed
    printed = re.search(r"with cables, min alpha_max\s+=\s+([-\d.]+) N", out)
    assert printed and float(printed.group(1)) == pytest.approx(hct.min(), abs=0.06)
    assert "fitted" in out and "cable-free,  max alpha_max" in out


def test_explicit_options_override_the_preset(tmp_path, capsys):
    code, out, _ = _run(["capability", "--paper", "--depth", "15", "--points", "12", "--out",
                         str(tmp_path), "--no-progress"], capsys)
    assert code == 0 and "q0 = (25, 15, -0.0804, 0, 0)" in out


def test_vehicle_path_with_explicit_posture(tmp_path, capsys):
    code, out, _ = _run(["capability", "--path", "vehicle", "--depth", "11", "--pitch", "-0.05",
                         "--arm", "0.1,-0.2", "--points", "12", "--out", str(tmp_path),
                         "--no-progress"], capsys)
    assert code == 0 and "vehicle path from q0 = (25, 11, -0.05, 0.1, -0.2)" in out


def test_min_norm_plot_marks_empty_sets(tmp_path, capsys):
    code, out, _ = _run(["capability", "--points", "72", "--out", str(tmp_path),
                         "--no-progress"], capsys)
    assert code == 0 and "F_e empty (cannot hold itself) at" in out


@pytest.mark.parametrize("args, message", [
    (["--depth", "0"], "argument --depth: '0' is out of range; give a number > 0 and <= 11000 m"),
    (["--depth", "-1"], "give a number > 0 and <= 11000 m"),
    (["--depth", "1e5"], "give a number > 0 and <= 11000 m"),
    (["--depth", "nan"], "'nan' is not finite"),
    (["--depth", "inf"], "'inf' is not finite"),
    (["--pitch", "2"], "'2' is out of range; give a number between -1.5708 and 1.5708 rad"),
    (["--pitch", "x"], "'x' is not a number"),
    (["--arm", "1"], "--arm 1 gives 1 angles; paper_planar has n_m = 2 joints"),
    (["--arm", "a,b"], "'a' is not a number"),
    (["--arm", ","], "give the joint angles as q1,q2"),
    (["--points", "1"], "give an integer between 2 and 100000"),
    (["--points", "1e9"], "is not an integer"),
    (["--points", "1000000"], "give an integer between 2 and 100000"),
    (["--arm", "0,45"], "argument --arm: '45' is out of range; give a number between -6.28319 and "
     "6.28319 rad"),
    (["--radius", "1e3"], "argument --radius: '1e3' is out of range; give a number > 0 and "
     "<= 100 m"),
    (["--task", "1e9"], "argument --task: '1e9' is out of range; give a number between 0 and "
     "100000 N"),
    (["--direction", "0", "1e9"], "argument --direction: '1e9' is out of range"),
    (["--points", "2.5"], "is not an integer"),
    (["--radius", "0"], "give a number > 0"),
    (["--direction", "0", "0"], "--direction 0 0 must be 2 numbers for paper_planar (n_e = 2), "
     "not all zero; e.g. 0 -1 (up: z points down)"),
    (["--direction", "0", "-1", "0"], "--direction 0 -1 0 must be 2 numbers"),
    (["--task", "nan"], "is not finite"),
    (["--path", "spiral"], "invalid choice: 'spiral'"),
    (["--model", "spatial_example", "--arm", "0,0"], "spatial_example has n_m = 3 joints"),
    (["--model", "spatial_example", "--direction", "0", "-1"],
     "must be 3 numbers for spatial_example (n_e = 3), not all zero; e.g. 0 0 -1"),
    (["--model", "nope"], "--model 'nope' is unknown"),
])
def test_bad_values_are_one_line_errors(tmp_path, capsys, args, message):
    code, out, err = _run(["capability", "--out", str(tmp_path / "o"), "--no-progress", *args],
                          capsys)
    assert code == 2
    assert message in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o" / "capability.csv").exists()


def test_out_that_is_a_file_or_below_one(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    for out in (f, f / "sub"):
        code, _, err = _run(["capability", "--out", str(out), "--no-progress"], capsys)
        assert code == 2 and "give a directory" in err and len(err.splitlines()) == 1


def test_spatial_model_runs_both_paths(tmp_path, capsys):
    for path in ("min-norm", "vehicle"):
        code, out, err = _run(["capability", "--model", "spatial_example", "--path", path,
                               "--points", "8", "--out", str(tmp_path / path), "--no-progress"],
                              capsys)
        assert code == 0, err
        assert "direction s = [0.0, 0.0, -1.0]" in out and "paper: at least" not in out
        rows = list(csv.DictReader((tmp_path / path / "capability.csv").open()))
        assert len(rows) == 8 and float(rows[0]["hct_alpha_max_N"]) > float(
            rows[0]["cable_free_alpha_max_N"])


def test_paper_preset_refuses_another_model(tmp_path, capsys):
    desc = models.paper_planar_description()
    import dataclasses

    path = tmp_path / "other.toml"
    from hctctrl.model.system import HCTSystem

    HCTSystem(dataclasses.replace(desc, name="other")).to_toml(path)
    code, _, err = _run(["capability", "--paper", "--file", str(path), "--out",
                         str(tmp_path / "o"), "--no-progress"], capsys)
    assert code == 2 and "--paper is fitted to paper_planar, not 'other'" in err


def test_help_lists_defaults_and_the_preset_reasons(capsys):
    code, out, _ = _run(["capability", "--help"], capsys)
    assert code == 0
    text = " ".join(out.split())
    for needle in ("(default 150)", "(default 1)", "(default 360)", "FITTED", "--arm 0,0",
                   "0 0 -1 spatial", "Spatial models: the circle lies in the x-z plane"):
        assert needle in text, needle


def test_failed_run_leaves_previous_outputs(tmp_path, capsys, monkeypatch):
    (tmp_path / "capability.csv").write_text("previous")
    from hctctrl.capability import report

    def boom(*args, **kwargs):
        raise RuntimeError("figure failed")

    monkeypatch.setattr(report, "capability_figure", boom)
    code, _, err = _run(["capability", "--points", "6", "--out", str(tmp_path), "--no-progress"],
                        capsys)
    assert code != 0 and "figure failed" in err
    assert (tmp_path / "capability.csv").read_text() == "previous"
    assert [p.name for p in tmp_path.iterdir()] == ["capability.csv"]  # no staging left
