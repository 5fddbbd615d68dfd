"""``campaign`` and ``sweep-force``: each finished run kept as it completes, ``--resume DIR``.

Ctrl-C is raised by the run worker itself after a chosen number of runs (a
wrapper of the real one), so it lands between two runs on any machine load.
"""

from __future__ import annotations

import csv
import json
import math

import pytest
from cli_checks import one_line

import hctctrl.sim.campaign
import hctctrl.sim.sweep
from hctctrl.cli import main


def _interrupt_after(monkeypatch, module, name: str, n: int) -> list:
    """Replace ``module.name`` (a run worker) by one that raises KeyboardInterrupt after n runs."""
    real = getattr(module, name)
    calls: list = []

    def worker(*args):
        if len(calls) == n:
            raise KeyboardInterrupt
        calls.append(args[1:])
        return real(*args)

    monkeypatch.setattr(module, name, worker)
    return calls


def _table(path) -> list[dict]:
    """The CSV rows without the wall-clock column (real_time_factor differs run to run)."""
    with open(path, encoding="utf-8") as fh:
        return [{k: v for k, v in r.items() if k != "real_time_factor"}
                for r in csv.DictReader(fh)]


CAMPAIGN = ["campaign", "--runs", "3", "--duration", "0.3", "--seed", "5", "--no-progress",
            "--no-figures"]


def test_interrupted_campaign_keeps_its_runs_and_resumes_to_the_same_rows(tmp_path, capsys,
                                                                          monkeypatch):
    whole, part = tmp_path / "whole", tmp_path / "part"
    assert main([*CAMPAIGN, "--out", str(whole)]) == 0
    capsys.readouterr()
    with monkeypatch.context() as m:
        _interrupt_after(m, hctctrl.sim.campaign, "run_summary", 2)
        assert main([*CAMPAIGN, "--out", str(part)]) == 130
    err = capsys.readouterr().err
    assert "2 of 6 runs" in err and f"--resume {part}" in err
    journal = part / "campaign.partial.jsonl"
    lines = [json.loads(ln) for ln in journal.read_text().splitlines()]
    assert lines[0]["settings"]["runs"] == 3 and len(lines) == 3  # the header, two runs
    assert [(r["seed"], r["system"]) for r in lines[1:]] == [(5, "hct"), (5, "cable_free")]
    assert not (part / "campaign.csv").exists()
    calls = _interrupt_after(monkeypatch, hctctrl.sim.campaign, "run_summary", 100)
    assert main(["campaign", "--resume", str(part), "--no-progress", "--no-figures"]) == 0
    assert len(calls) == 4  # only the runs not yet done
    assert _table(part / "campaign.csv") == _table(whole / "campaign.csv")
    assert not journal.exists()
    doc = json.loads((part / "campaign.json").read_text())
    assert doc["runs"] == 3 and doc["first_seed"] == 5


def test_a_new_campaign_does_not_discard_an_interrupted_one(tmp_path, capsys, monkeypatch):
    with monkeypatch.context() as m:
        _interrupt_after(m, hctctrl.sim.campaign, "run_summary", 1)
        assert main([*CAMPAIGN, "--out", str(tmp_path)]) == 130
    capsys.readouterr()
    assert main([*CAMPAIGN, "--out", str(tmp_path)]) == 2
    line = one_line(capsys.readouterr().err)
    assert "interrupted campaign" in line and f"--resume {tmp_path}" in line
    assert main(["campaign", "--resume", str(tmp_path), "--runs", "7"]) == 2
    line = one_line(capsys.readouterr().err)
    assert "--runs 7" in line and "3" in line


@pytest.mark.parametrize("argv, message", [
    (["campaign", "--resume", "{d}"], "no interrupted campaign"),
    (["sweep-force", "--resume", "{d}"], "no interrupted sweep-force"),
    (["campaign"], "--out DIR or --resume DIR"),
    (["campaign", "--out", "{d}/a", "--resume", "{d}"], "--resume"),
])
def test_resume_needs_an_interrupted_set(tmp_path, capsys, argv, message):
    code = main([a.format(d=tmp_path) for a in argv])
    assert code == 2
    assert message in one_line(capsys.readouterr().err)


def test_a_journal_cut_mid_line_is_read_up_to_its_last_whole_run(tmp_path, capsys,
                                                                  monkeypatch):
    with monkeypatch.context() as m:
        _interrupt_after(m, hctctrl.sim.campaign, "run_summary", 2)
        assert main([*CAMPAIGN, "--runs", "2", "--out", str(tmp_path)]) == 130
    journal = tmp_path / "campaign.partial.jsonl"
    text = journal.read_text()
    journal.write_text(text[: len(text) - 20])  # the last run half written (power cut)
    calls = _interrupt_after(monkeypatch, hctctrl.sim.campaign, "run_summary", 100)
    assert main(["campaign", "--resume", str(tmp_path), "--no-progress", "--no-figures"]) == 0
    assert len(calls) == 3  # the cut run again, then the two not started


def _fake_sweep_run(desc, label, config):
    """A sweep run's summary without the loop: sustained below 300 N (HCT) or 120 N."""
    force = config.contact.force
    ok = force < (300.0 if label == "hct" else 120.0)
    return {"simulated_time_s": 50.0, "settling_time_s": 7.0, "status": "completed",
            "max_force_error_N": 1.0 if ok else 1e3, "force_rms_error_N": 0.5,
            "predicted_min_N": {n: 2.0 * force for n in hctctrl.sim.sweep.PREDICTIONS},
            "alpha_max_start_N": 900.0, "infeasible_ticks": 0,
            "infeasible_share_after_settling": 0.0, "verdict": "task_met",
            "verdict_reason": "scripted", "verdict_detail": {"max_tilt_rad": 0.01}}


SWEEP = ["sweep-force", "--forces", "100:400:100", "--refine", "2", "--no-progress",
         "--no-figures"]


def test_interrupted_sweep_resumes_to_the_same_rows(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(hctctrl.sim.sweep, "sweep_run", _fake_sweep_run)
    whole, part = tmp_path / "whole", tmp_path / "part"
    assert main([*SWEEP, "--out", str(whole)]) == 0
    with monkeypatch.context() as m:
        _interrupt_after(m, hctctrl.sim.sweep, "sweep_run", 9)  # in the bisection
        assert main([*SWEEP, "--out", str(part)]) == 130
    lines = (part / "sweep.partial.jsonl").read_text().splitlines()
    assert len(lines) == 1 + 9
    calls = _interrupt_after(monkeypatch, hctctrl.sim.sweep, "sweep_run", 100)
    assert main(["sweep-force", "--resume", str(part), "--no-progress", "--no-figures"]) == 0
    assert len(calls) == 3  # 8 on the grid, 4 bisections: 12 in all
    assert _table(part / "sweep.csv") == _table(whole / "sweep.csv")
    best = json.loads((part / "sweep.json").read_text())["systems"]
    assert best["hct"]["largest_sustained_N"] == 275.0
    assert math.isclose(best["cable_free"]["largest_sustained_N"], 100.0)


def test_a_long_campaign_says_how_long_before_its_first_run(tmp_path, capsys, monkeypatch):
    import os

    calls = _interrupt_after(monkeypatch, hctctrl.sim.campaign, "run_summary", 0)
    monkeypatch.setattr(os, "getloadavg", lambda: (0.0, 0.0, 0.0))  # an idle machine
    assert main(["campaign", "--runs", "200", "--out", str(tmp_path),
                 "--no-progress"]) == 130
    err = capsys.readouterr().err.splitlines()
    assert not calls
    # 400 runs of 50 s at 5x real time on one worker: 4000 s
    assert err[0].startswith("campaign: 400 runs of 50 s simulated on 1 worker: about 67 min")
    assert err[-1] == ("hctctrl campaign: error: interrupted before the first run finished; "
                       "nothing was kept, no set was written")
    assert list(tmp_path.iterdir()) == []


def test_the_estimate_of_a_resumed_batch_is_its_measured_speed():
    from hctctrl.cli._journal import estimate_line

    done = [{"real_time_factor": 2.0}, {"real_time_factor": 4.0}, {"real_time_factor": 5.0}]
    line = estimate_line("campaign", 30, 50.0, 1, done)
    assert line is not None and "about 6 min at the 4x real time its 3 finished runs had" in line
    assert estimate_line("campaign", 2, 1.0, 1) is None  # a short batch: no word
    # finished runs were timed at the machine's load: it is not counted twice
    assert estimate_line("campaign", 30, 50.0, 1, done, load=20.0, cores=2) == line


def test_the_estimate_before_any_run_counts_the_machine_load():
    from hctctrl.cli._journal import estimate_line

    idle = estimate_line("campaign", 2000, 30.0, 2, load=0.0, cores=2)
    # 2000 runs of 30 s at 5x on 2 workers: 6000 s
    assert idle is not None and "about 1.7 h at about 5x real time" in idle
    assert "slowed" not in idle
    busy = estimate_line("campaign", 2000, 30.0, 2, load=18.0, cores=2)
    # each worker gets 2 / (18 + 2) of a core: 0.5x, ten times as long
    assert busy is not None and "about 16.7 h" in busy
    assert "slowed to 0.5x by the machine's load (18 on 2 cores)" in busy
