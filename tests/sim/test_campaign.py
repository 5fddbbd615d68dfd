"""Campaign: rows per run and system, statistics, CSV; CLI errors."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from hctctrl import models
from hctctrl.cli import main
from hctctrl.sim.campaign import run_campaign, summarize_campaign, write_campaign_csv
from hctctrl.sim.config import SimConfig


def test_campaign_rows_and_statistics(tmp_path):
    base = SimConfig(truth="perturbed", actuator_model="real", sensor_model="navigation",
                     duration=7.5)
    done = []
    rows = run_campaign(models.paper_planar(), 1, 4, base, progress=done.append)
    assert [(r["seed"], r["system"]) for r in rows] == [(4, "hct"), (4, "cable_free")]
    assert len(done) == 2
    # same seed: the same drawn vehicle for both systems, cable anchors only for HCT
    assert rows[0]["truth.vehicle.volume"] == rows[1]["truth.vehicle.volume"]
    assert "truth.cable_1.anchor[0]" in rows[0] and "truth.cable_1.anchor[0]" not in rows[1]
    stats = summarize_campaign(rows)
    assert stats["hct"]["runs"] == 1
    median = stats["hct"]["force_rms_error_N"]["median"]
    assert median == pytest.approx(rows[0]["force_rms_error_N"])
    path = write_campaign_csv(tmp_path / "c.csv", rows)
    with open(path, encoding="utf-8") as fh:
        read = list(csv.DictReader(fh))
    assert len(read) == 2 and float(read[0]["force_rms_error_N"]) == pytest.approx(
        rows[0]["force_rms_error_N"])
    assert np.isfinite(float(read[0]["truth.vehicle.mass"]))


@pytest.mark.parametrize("argv,msg", [(["--runs", "0"], "runs"), (["--workers", "0"], "workers"),
                                      (["--jobs", "0"], "jobs"),
                                      (["--jobs", "2", "--workers", "3"], "--workers only"),
                                      (["--scheduler", "tcp://host:0"], "--scheduler"),
                                      (["--duration", "nan"], "duration"),
                                      (["--model", "spatial_example"], "planar")])
def test_campaign_bad_values_end_in_one_line(tmp_path, capsys, argv, msg):
    try:
        code = main(["campaign", "--out", str(tmp_path / "c"), "--no-progress", *argv])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert code != 0 and len(err.splitlines()) == 1 and msg in err


def test_campaign_cli_writes_its_files(tmp_path):
    out = tmp_path / "c"
    assert main(["campaign", "--runs", "1", "--out", str(out), "--duration", "7.2",
                 "--no-progress", "--no-figures"]) == 0
    doc = json.loads((out / "campaign.json").read_text())
    assert set(doc["systems"]) == {"hct", "cable_free"}
    assert (out / "campaign.csv").exists()


def test_campaign_figure_of_runs_shorter_than_the_settling_time(tmp_path):
    # a run that ends before the settling time has NaN metrics: the figure must still be
    # written (it raised matplotlib's "Data cannot be log-scaled" before)
    pytest.importorskip("matplotlib")
    from hctctrl.sim.campaign import campaign_figure

    nan = float("nan")
    rows = [{"system": s, "force_rms_error_N": nan, "position_rms_error_m": nan}
            for s in ("hct", "cable_free")]
    assert campaign_figure(tmp_path / "c.png", rows).stat().st_size > 0
    rows[0] = {"system": "hct", "force_rms_error_N": 0.8, "position_rms_error_m": nan}
    assert campaign_figure(tmp_path / "d.png", rows).stat().st_size > 0


def test_jobs_is_the_deprecated_name_of_workers(tmp_path, capsys):
    """--jobs J was the batch's worker processes; it still runs, with a note."""
    assert main(["campaign", "--runs", "1", "--duration", "0.2", "--jobs", "1", "--out",
                 str(tmp_path), "--no-progress", "--no-figures"]) == 0
    assert "--jobs is deprecated; use --workers 1" in capsys.readouterr().err


def test_the_set_has_parquet_tables_and_without_pyarrow_the_rest(tmp_path, capsys, monkeypatch):
    pq = pytest.importorskip("pyarrow.parquet")
    import hctctrl.sim.batch
    from hctctrl.exceptions import HCTError

    args = ["campaign", "--runs", "1", "--duration", "0.2", "--seed", "3", "--no-progress",
            "--no-figures"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    runs = pq.read_table(tmp_path / "a" / "campaign.parquet").to_pylist()
    with open(tmp_path / "a" / "campaign.csv", encoding="utf-8") as fh:
        assert [(r["seed"], r["system"]) for r in runs] == [
            (int(r["seed"]), r["system"]) for r in csv.DictReader(fh)] == [
            (3, "hct"), (3, "cable_free")]
    assert runs[0]["force_N"] == 150.0 and runs[0]["duration_s"] == pytest.approx(0.2)
    systems = pq.read_table(tmp_path / "a" / "campaign_systems.parquet").to_pylist()
    doc = json.loads((tmp_path / "a" / "campaign.json").read_text())
    for s in systems:
        st = doc["systems"][s["system"]]
        assert s["runs"] == st["runs"] == 1
        assert {k: s[f"verdict.{k}"] for k in st["verdicts"]} == st["verdicts"]
        assert sum(st["verdicts"].values()) == 1
    capsys.readouterr()

    def missing():
        raise HCTError("no pyarrow")

    monkeypatch.setattr(hctctrl.sim.batch, "require_pyarrow", missing)
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    assert "pyarrow is not installed" in capsys.readouterr().err
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == ["campaign.csv",
                                                                  "campaign.json"]
