"""campaign and sweep-force run the supervisor (``--no-supervisor`` turns it off), and say so."""

from __future__ import annotations

import csv
import json

import pytest

import hctctrl.sim.campaign
import hctctrl.sim.sweep
from hctctrl.cli import main
from hctctrl.sim.supervisor import SupervisorParams


def _summary(label, config, pitch, clearance, sink):
    """A run's summary without the loop, with the safety numbers given."""
    return {"simulated_time_s": 50.0, "settling_time_s": 7.0, "status": "completed",
            "max_force_error_N": 1.0, "force_rms_error_N": 0.5,
            "position_rms_error_m": 0.01, "infeasible_ticks": 0, "real_time_factor": 1.0,
            "predicted_min_N": {n: 900.0 for n in hctctrl.sim.sweep.PREDICTIONS},
            "alpha_max_start_N": 900.0, "infeasible_share_after_settling": 0.0,
            "verdict": "task_met" if label == "hct" else "task_degraded",
            "verdict_reason": "scripted",
            "verdict_detail": {"max_tilt_rad": pitch, "max_depth_excursion_m": sink},
            "clearance": {"min_m": clearance},
            "supervisor": None if config.supervisor is None else {"mode": "lowered"},
            "truth": {"parameters": {"vehicle.volume": 1.0}}}


def _recording(configs):
    def worker(desc, label, config):
        configs.append(config)
        hct = label == "hct"
        return _summary(label, config, 0.1 if hct else 0.6, 0.05 if hct else -0.01,
                        0.2 if hct else 1.5)
    return worker


CAMPAIGN = ["campaign", "--runs", "2", "--no-progress", "--no-figures"]


@pytest.mark.parametrize("off", [False, True])
def test_campaign_runs_the_supervisor_unless_told_not_to(tmp_path, monkeypatch, capsys, off):
    configs: list = []
    monkeypatch.setattr(hctctrl.sim.campaign, "run_summary", _recording(configs))
    argv = [*CAMPAIGN, "--out", str(tmp_path), *(["--no-supervisor"] if off else [])]
    assert main(argv) == 0
    assert len(configs) == 4
    assert all(c.supervisor == (None if off else SupervisorParams()) for c in configs)
    doc = json.loads((tmp_path / "campaign.json").read_text())
    assert doc["config"]["supervisor"] is (not off)
    free = doc["systems"]["cable_free"]
    assert free["verdicts"]["task_degraded"] == 2 and doc["systems"]["hct"]["verdicts"][
        "task_met"] == 2
    assert free["turned_over"] == 2 and free["arm_in_hull"] == 2
    assert free["max_pitch_rad"] == pytest.approx(0.6)
    assert free["min_clearance_m"] == pytest.approx(-0.01)
    assert free["max_depth_excursion_m"] == pytest.approx(1.5)
    assert doc["systems"]["hct"]["turned_over"] == 0
    with open(tmp_path / "campaign.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["supervisor"] for r in rows} == {str(not off)}
    assert {r["supervisor_mode"] for r in rows} == {"" if off else "lowered"}
    out = capsys.readouterr().out
    assert f"supervisor {'off' if off else 'on'}" in out
    assert "largest |pitch| 0.6 rad (2 turned over)" in out
    assert "smallest link-hull clearance -0.01 m (2 with the arm in the hull)" in out


@pytest.mark.parametrize("off", [False, True])
def test_sweep_runs_the_supervisor_unless_told_not_to(tmp_path, monkeypatch, capsys, off):
    configs: list = []
    monkeypatch.setattr(hctctrl.sim.sweep, "sweep_run", _recording(configs))
    argv = ["sweep-force", "--forces", "100:200:100", "--refine", "0", "--no-progress",
            "--no-figures", "--out", str(tmp_path), *(["--no-supervisor"] if off else [])]
    assert main(argv) == 0
    assert len(configs) == 4
    assert all(c.supervisor == (None if off else SupervisorParams()) for c in configs)
    doc = json.loads((tmp_path / "sweep.json").read_text())
    assert doc["supervisor"] is (not off)
    free = doc["systems"]["cable_free"]
    assert free["first_failure_criterion"] == "verdict"
    assert free["min_clearance_m"] == pytest.approx(-0.01)
    assert free["max_depth_excursion_m"] == pytest.approx(1.5)
    with open(tmp_path / "sweep.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["supervisor"] for r in rows} == {str(not off)}
    for col in ("max_pitch_rad", "max_depth_excursion_m", "min_clearance_m", "supervisor_mode"):
        assert col in rows[0]
    assert "smallest link-hull clearance -0.01 m" in capsys.readouterr().out


def test_a_resumed_campaign_keeps_no_supervisor(tmp_path, monkeypatch):
    configs: list = []
    calls = {"n": 0}

    def interrupt(desc, label, config):
        calls["n"] += 1
        if calls["n"] > 1:
            raise KeyboardInterrupt
        return _recording(configs)(desc, label, config)

    monkeypatch.setattr(hctctrl.sim.campaign, "run_summary", interrupt)
    assert main([*CAMPAIGN, "--out", str(tmp_path), "--no-supervisor"]) == 130
    monkeypatch.setattr(hctctrl.sim.campaign, "run_summary", _recording(configs))
    assert main(["campaign", "--resume", str(tmp_path), "--no-progress", "--no-figures"]) == 0
    assert configs and all(c.supervisor is None for c in configs)


def test_dispersion_scale_multiplies_every_sigma_and_reaches_the_runs(tmp_path, monkeypatch):
    from hctctrl.sim.truth import Dispersion

    d = Dispersion()
    twice = d.scaled(2.0)
    for name in Dispersion.SIGMAS:
        assert getattr(twice, name) == pytest.approx(2 * getattr(d, name))
    assert twice.clip == d.clip and twice.swing_period == d.swing_period
    with pytest.raises(ValueError, match="dispersion scale -1"):
        d.scaled(-1.0)
    configs: list = []
    monkeypatch.setattr(hctctrl.sim.campaign, "run_summary", _recording(configs))
    assert main([*CAMPAIGN, "--out", str(tmp_path), "--dispersion-scale", "2"]) == 0
    assert all(c.dispersion == twice for c in configs)
    doc = json.loads((tmp_path / "campaign.json").read_text())
    assert doc["config"]["dispersion_scale"] == 2.0
