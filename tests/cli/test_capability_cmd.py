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
    assert code == 0 and "q0 = (25, 15, -0.0936, 0, 0)" in out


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
    (["--depth", "0"], "--depth: '0' must be > 0"),
    (["--depth", "-1"], "must be > 0"),
    (["--depth", "nan"], "'nan' must be finite"),
    (["--depth", "inf"], "'inf' must be finite"),
    (["--pitch", "2"], "is not a pitch in"),
    (["--pitch", "x"], "'x' is not a number"),
    (["--arm", "1"], "--arm 1 gives 1 angles; paper_planar has n_m = 2 joints"),
    (["--arm", "a,b"], "'a' is not a number"),
    (["--arm", ","], "give the joint angles as q1,q2"),
    (["--points", "1"], "must be between 2 and 100000"),
    (["--points", "2.5"], "is not an integer"),
    (["--radius", "0"], "must be > 0"),
    (["--direction", "0", "0"], "--direction [0.0, 0.0] must be 2 finite numbers"),
    (["--direction", "0", "-1", "0"], "must be 2 finite numbers"),
    (["--task", "nan"], "must be finite"),
    (["--path", "spiral"], "invalid choice: 'spiral'"),
    (["--model", "spatial_example"], "is spatial: capability follows the paper's planar"),
    (["--model", "nope"], "--model 'nope' is unknown"),
])
def test_bad_values_are_one_line_errors(tmp_path, capsys, args, message):
    code, out, err = _run(["capability", "--out", str(tmp_path / "o"), "--no-progress", *args],
                          capsys)
    assert code == 2
    assert message in err
    assert "Traceback" not in err
    assert len([ln for ln in err.splitlines() if "error" in ln]) == 1
    assert not (tmp_path / "o" / "capability.csv").exists()


def test_out_that_is_a_file_or_unwritable(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    code, _, err = _run(["capability", "--out", str(f), "--no-progress"], capsys)
    assert code == 2 and "cannot be created" in err and len(err.splitlines()) == 1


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
                   "Spatial models are refused"):
        assert needle in text, needle
