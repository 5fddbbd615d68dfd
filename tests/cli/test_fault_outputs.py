"""A fault run's console table and figures show the fault and the lowered force set-point."""

from __future__ import annotations

import json

import pytest

import hctctrl.sim.figures as figures
from hctctrl.cli import main

pytest.importorskip("matplotlib")


def test_fault_and_lowered_setpoint_in_the_console_and_the_force_figure(tmp_path, capsys,
                                                                       monkeypatch):
    # neither the table nor force.png said that cable_1 broke, nor that 300 N became ~207 N
    saved = {}
    real_save = figures._save

    def keep(fig, path, plt):
        saved[path.name] = ([str(line.get_label()) for ax in fig.axes for line in ax.lines],
                            [ax.get_title() for ax in fig.axes])
        return real_save(fig, path, plt)

    monkeypatch.setattr(figures, "_save", keep)
    out = tmp_path / "out"
    code = main(["simulate", "--cables", "--duration", "0.6", "--settle", "0.1",
                 "--fault", "cable_1@0.2:0.05", "--out", str(out), "--no-progress"])
    assert code in (0, 3)
    stdout = capsys.readouterr().out
    rep = json.loads((out / "summary.json").read_text())["hct"]["faults"][0]
    before, after = rep["force_setpoint_before_N"], rep["force_setpoint_after_N"]
    assert after < before  # the run this test is about: the set-point was lowered
    want = (f"hct: fault cable_1: broken at 0.200 s, told at {rep['told_at_s']:.3f} s "
            f"({rep['told_by']}); force set-point {before:g} -> {after:.1f} N from "
            f"{rep['told_at_s']:.3f} s")
    assert want in stdout.splitlines(), stdout
    labels, _ = saved["force.png"]
    assert "cable_1 broken, HCT (with cables)" in labels
    assert f"set-point {before:g} -> {after:.0f} N after the fault, HCT (with cables)" in labels
    _, titles = saved["actuators_hct.png"]
    assert titles[0].startswith("applied actuator forces, HCT (with cables)")
    assert "dashed: command limits" in titles[0]


def test_a_run_without_faults_prints_no_fault_line(tmp_path, capsys):
    assert main(["simulate", "--cables", "--duration", "0.05", "--settle", "0.01",
                 "--no-figures", "--out", str(tmp_path), "--no-progress"]) == 0
    assert ": fault " not in capsys.readouterr().out
