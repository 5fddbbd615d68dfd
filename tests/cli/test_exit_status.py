"""Exit status 3 when a run the user asked for diverged; the whole status is printed."""

from __future__ import annotations

import json

import pytest

import hctctrl.sim.campaign
import hctctrl.sim.sweep
from hctctrl.cli import main
from hctctrl.cli._outputs import EXIT_DIVERGED
from hctctrl.cli.sweep_force_cmd import unexpected_divergences


def test_diverged_simulate_exits_3_and_prints_the_whole_status(tmp_path, capsys):
    """A 5 Hz loop diverges within a second; it used to exit 0 and print 'diverged: runa'."""
    out = tmp_path / "out"
    code = main(["simulate", "--out", str(out), "--duration", "1.5", "--settle", "0.5",
                 "--control-rate", "5", "--cables", "--no-progress", "--no-figures"])
    cap = capsys.readouterr()
    assert code == EXIT_DIVERGED == 3
    status = json.loads((out / "summary.json").read_text())["hct"]["status"]
    assert status.startswith("diverged: runaway velocity |qd| = ") and " at t = " in status
    lines = cap.out.splitlines()
    assert f"hct: {status} (partial log written)" in lines  # whole, on its own line
    assert [ln.split() for ln in lines if ln.startswith("status")] == [["status", "diverged"]]
    assert cap.err.strip().splitlines()[-1] == (
        "hctctrl simulate: 1 of 1 runs diverged (hct); the outputs are written; exit status 3")
    assert (out / "log_hct.npz").exists()


@pytest.mark.parametrize("cmd", ["simulate", "campaign", "sweep-force"])
def test_help_documents_the_exit_status(cmd, capsys):
    with pytest.raises(SystemExit):
        main([cmd, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "Exit status: 0" in text and f"{EXIT_DIVERGED} a run diverged" in text.replace(
        "if a run diverged", "a run diverged")


def test_completed_simulate_exits_0(tmp_path, capsys):
    code = main(["simulate", "--out", str(tmp_path), "--duration", "0.2", "--settle", "0.1",
                 "--no-progress", "--no-figures"])
    out = capsys.readouterr().out
    assert code == 0
    assert [ln.split() for ln in out.splitlines() if ln.startswith("status")] == [
        ["status", "completed", "completed"]]


@pytest.mark.parametrize("diverge", [False, True])
def test_campaign_exits_3_when_a_run_diverged(tmp_path, capsys, monkeypatch, diverge):
    real = hctctrl.sim.campaign.run_campaign

    def one_diverged(*args, **kwargs):
        rows = real(*args, **kwargs)
        if diverge:
            rows[1].update(diverged=True, status="diverged: non-finite state at t = 0.1 s")
        return rows

    monkeypatch.setattr(hctctrl.sim.campaign, "run_campaign", one_diverged)
    code = main(["campaign", "--runs", "1", "--duration", "0.2", "--out", str(tmp_path),
                 "--no-progress", "--no-figures"])
    cap = capsys.readouterr()
    assert code == (3 if diverge else 0)
    assert json.loads((tmp_path / "campaign.json").read_text())["systems"]["cable_free"][
        "diverged"] == int(diverge)
    if diverge:
        assert cap.err.strip().splitlines()[-1] == (
            "hctctrl campaign: 1 of 2 runs diverged (see the status column of campaign.csv); "
            "the outputs are written; exit status 3")


def _row(system, force, status, alpha):
    """A row of run_sweep's shape (alpha [N]: every prediction)."""
    row = {"force_N": force, "system": system, "sustained": status == "completed",
           "force_rms_error_N": 1.0, "alpha_M_predicted_N": alpha, "alpha_M_start_N": alpha,
           "status": status}
    row.update({f"alpha_M_{name}_N": alpha for name in hctctrl.sim.sweep.PREDICTIONS})
    return row


def test_only_a_divergence_within_the_capability_is_unexpected():
    rows = [_row("hct", 100.0, "completed", 900.0),
            _row("hct", 1000.0, "diverged: x", 900.0),  # above alpha_M: what a sweep finds
            _row("cable_free", 50.0, "diverged: y", 57.0),  # within alpha_M: the loop failed
            _row("cable_free", 57.0, "diverged: z", None)]  # no prediction: not judged
    assert unexpected_divergences(rows) == [rows[2]]


@pytest.mark.parametrize(("force", "status"), [(900.0, 0), (50.0, 3)])
def test_sweep_exits_3_only_for_a_divergence_within_the_capability(tmp_path, capsys, monkeypatch,
                                                                   force, status):
    rows = [_row("hct", 50.0, "completed", 800.0), _row("hct", force, "diverged: x", 800.0),
            _row("cable_free", 50.0, "completed", 57.0)]
    monkeypatch.setattr(hctctrl.sim.sweep, "run_sweep", lambda *a, **k: [dict(r) for r in rows])
    code = main(["sweep-force", "--forces", "50:900:850", "--duration", "0.2", "--out",
                 str(tmp_path), "--no-progress", "--no-figures"])
    err = capsys.readouterr().err
    assert code == status
    if status:
        assert err.strip().splitlines()[-1] == (
            "hctctrl sweep-force: 1 runs diverged at a force their force set allows (F <= "
            "alpha_M predicted): hct at 50 N; the outputs are written; exit status 3")
