"""Force sweep: the criterion, the largest sustained force, the CLI's range type."""

from __future__ import annotations

import argparse

import pytest

from hctctrl.cli.sweep_force_cmd import force_range
from hctctrl.sim.sweep import largest_sustained, sustained


def test_sustained_criterion():
    assert sustained(100.0, "completed", 4.9)
    assert not sustained(100.0, "completed", 5.1)
    assert sustained(400.0, "completed", 19.0)  # 5 % of 400 N
    assert not sustained(400.0, "diverged: x", 1.0)
    assert not sustained(400.0, "completed", None)


def test_largest_sustained_stops_at_the_first_failure():
    rows = [{"system": "hct", "force_N": f, "sustained": ok, "alpha_M_predicted_N": a}
            for f, ok, a in ((100, True, 700.0), (200, True, 650.0), (300, False, 640.0),
                             (400, True, 600.0))]
    best = largest_sustained(rows)
    assert best["hct"] == {"largest_sustained_N": 200, "alpha_M_predicted_N": 650.0}


def test_force_range():
    assert force_range("50:200:50") == [50.0, 100.0, 150.0, 200.0]
    for bad in ("50:20:5", "0:100:10", "50:100", "a:b:c", "50:100:0", "1:1e6:1"):
        with pytest.raises(argparse.ArgumentTypeError):
            force_range(bad)


def test_sweep_shorter_than_the_settling_time_says_so(tmp_path, capsys):
    # it printed "largest sustained None N" with no word on why
    from hctctrl.cli import main

    assert main(["sweep-force", "--forces", "150:150:10", "--duration", "0.3", "--out",
                 str(tmp_path), "--no-progress", "--no-figures"]) == 0
    cap = capsys.readouterr()
    assert "ends before the 7 s settling time" in cap.err
    assert "largest sustained none of the forces" in cap.out and "None" not in cap.out
