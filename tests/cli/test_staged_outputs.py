"""campaign and sweep-force write their files as a set: an interrupted write leaves the old set."""

from __future__ import annotations

import pytest

import hctctrl.sim.campaign
import hctctrl.sim.sweep
from hctctrl.cli import main
from hctctrl.cli._outputs import commit, staging


def _files(out):
    """The set's files (the journal of the finished runs, kept by an interrupt, left out)."""
    return {p.name: p.read_bytes() for p in out.iterdir() if not p.name.endswith(".partial.jsonl")}


def _interrupt(*args, **kwargs):
    raise KeyboardInterrupt


def test_interrupted_campaign_leaves_the_previous_set(tmp_path, capsys, monkeypatch):
    # campaign.csv and .json were written in place before the figure: Ctrl-C there left a
    # new csv beside the old json
    argv = ["campaign", "--runs", "1", "--duration", "0.2", "--out", str(tmp_path),
            "--no-progress"]
    monkeypatch.setattr(hctctrl.sim.campaign, "campaign_figure",
                        lambda path, rows: path.write_bytes(b"png") and path)
    assert main(argv) == 0
    before = _files(tmp_path)
    # the set: table, document, figure and (pyarrow is in the test extra) the Parquet tables
    named = {"campaign.csv", "campaign.json", "campaign.png"}
    assert named <= set(before)
    assert all(name.endswith(".parquet") for name in set(before) - named)
    assert any(name.endswith(".parquet") for name in before)
    monkeypatch.setattr(hctctrl.sim.campaign, "campaign_figure", _interrupt)
    assert main([*argv[:5], "--seed", "7", *argv[5:]]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("hctctrl campaign: error: interrupted; 2 of 2 runs are kept in")
    assert _files(tmp_path) == before


def test_interrupted_sweep_leaves_the_previous_set(tmp_path, capsys, monkeypatch):
    rows = [{"force_N": 50.0, "system": s, "sustained": True, "force_rms_error_N": 1.0,
             "alpha_M_predicted_N": 60.0, "alpha_M_start_N": 60.0, "status": "completed",
             **{f"alpha_M_{name}_N": 60.0 for name in hctctrl.sim.sweep.PREDICTIONS}}
            for s in ("hct", "cable_free")]
    monkeypatch.setattr(hctctrl.sim.sweep, "run_sweep", lambda *a, **k: [dict(r) for r in rows])
    argv = ["sweep-force", "--forces", "50:50:1", "--duration", "0.2", "--out", str(tmp_path),
            "--no-progress"]
    assert main([*argv, "--no-figures"]) == 0
    before = _files(tmp_path)
    # the set: the table, the document and (pyarrow is in the test extra) the Parquet tables
    assert {"sweep.csv", "sweep.json"} <= set(before)
    assert all(name.endswith(".parquet") for name in set(before) - {"sweep.csv", "sweep.json"})
    assert any(name.endswith(".parquet") for name in before)
    monkeypatch.setattr(hctctrl.sim.sweep, "sweep_figure", _interrupt)
    assert main(argv) == 130
    assert _files(tmp_path) == before


def test_commit_replaces_a_directory_and_keeps_order(tmp_path):
    out = tmp_path / "out"
    (out / "points").mkdir(parents=True)
    (out / "points" / "old.parquet").write_text("old")
    with staging(out) as stage:
        (stage / "points").mkdir()
        (stage / "points" / "new.parquet").write_text("new")
        (stage / "set.json").write_text("{}")
        assert commit(stage, out, ["points", "set.json"]) == [out / "points", out / "set.json"]
    assert sorted(p.name for p in out.iterdir()) == ["points", "set.json"]  # no staging left
    assert [p.name for p in (out / "points").iterdir()] == ["new.parquet"]
    with pytest.raises(KeyboardInterrupt), staging(out) as stage:
        (stage / "set.json").write_text("half")
        raise KeyboardInterrupt
    assert (out / "set.json").read_text() == "{}" and len(list(out.iterdir())) == 2
