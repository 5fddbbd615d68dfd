"""A new set replaces the earlier one in its folder: no file of a larger earlier set stays."""

from __future__ import annotations

import json

import hctctrl.sim.campaign
from hctctrl.cli import main

SHORT = ["--duration", "0.05", "--settle", "0.01", "--no-progress"]


def test_a_smaller_simulate_set_leaves_no_file_of_the_larger_one(tmp_path, capsys):
    # an HCT-only set without figures kept the old figures and log_cable_free.npz
    out = tmp_path / "out"
    assert main(["simulate", "--out", str(out), *SHORT]) == 0
    assert {"log_cable_free.npz", "force.png", "actuators_cable_free.png"} <= \
        {p.name for p in out.iterdir()}
    (out / "notes.txt").write_text("mine")  # not a file of the set: kept
    assert main(["simulate", "--cables", "--no-figures", "--out", str(out), *SHORT]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["log_hct.npz", "notes.txt", "summary.json"]
    assert list(json.loads((out / "summary.json").read_text())) == ["hct", "definitions",
                                                                     "config"]
    capsys.readouterr()


def test_a_campaign_set_without_figure_removes_the_earlier_figure(tmp_path, monkeypatch):
    monkeypatch.setattr(hctctrl.sim.campaign, "campaign_figure",
                        lambda path, rows: path.write_bytes(b"png") and path)
    argv = ["campaign", "--runs", "1", "--duration", "0.2", "--out", str(tmp_path),
            "--no-progress"]
    assert main(argv) == 0
    assert (tmp_path / "campaign.png").exists()
    assert main([*argv, "--no-figures"]) == 0
    names = {p.name for p in tmp_path.iterdir()}
    assert {"campaign.csv", "campaign.json"} <= names and "campaign.png" not in names
