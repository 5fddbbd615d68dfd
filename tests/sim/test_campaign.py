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
    rows = run_campaign(models.paper_planar(), 1, 4, base, jobs=1, progress=done.append)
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


@pytest.mark.parametrize("argv,msg", [(["--runs", "0"], "runs"), (["--jobs", "0"], "jobs"),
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
