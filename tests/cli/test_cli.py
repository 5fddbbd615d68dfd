"""The command line: model summary, capability sweep, error handling."""

from __future__ import annotations

import csv

import pytest

from hctctrl import models
from hctctrl.cli import main


def test_model_summary(capsys):
    assert main(["model"]) == 0
    out = capsys.readouterr().out
    assert "n_q = 5   n_a = 8" in out and "cable_1" in out and "J_a^T(q)" in out


def test_model_from_file(capsys):
    assert main(["model", "--file", str(models.builtin_toml("spatial_example"))]) == 0
    assert "spatial_example  (spatial)" in capsys.readouterr().out


def test_unknown_model_is_a_clean_error(capsys):
    assert main(["model", "--model", "nope"]) == 2
    assert "--model 'nope' is unknown; built-in models:" in capsys.readouterr().err


def test_capability_writes_csv_figure_and_summary(tmp_path, capsys):
    assert main(["capability", "--out", str(tmp_path), "--points", "24", "--no-progress"]) == 0
    rows = list(csv.DictReader((tmp_path / "capability.csv").open()))
    assert len(rows) == 24
    assert {"hct_alpha_max_N", "cable_free_alpha_max_N", "hct_binding_max"} <= set(rows[0])
    assert (tmp_path / "capability.png").exists()
    out = capsys.readouterr().out
    assert "task infeasible at" in out and "bound by:" in out


@pytest.mark.parametrize("cmd", ["model", "capability", "simulate"])
def test_every_subcommand_has_help(cmd, capsys):
    with pytest.raises(SystemExit) as exc:
        main([cmd, "--help"])
    assert exc.value.code == 0
    assert "usage: hctctrl" in capsys.readouterr().out
