"""``hctctrl design``: a tiny study end to end, the outputs, and one clear line for bad input."""

from __future__ import annotations

import csv
import json
import sys

import pytest

from hctctrl.cli import main
from hctctrl.model.system import load_system

TINY = """
[study]
name = "tiny"
model = "paper_planar"
[task]
points = 4
[posture]
pitch = [-0.2, 0.2, 3]
joints = [-1.0, 1.0, 3]
[[variables]]
name = "anchor_2_x"
lower = 30.0
upper = 50.0
steps = 3
targets = ["cables.cable_2.anchor.x"]
"""


def test_tiny_study_end_to_end(tmp_path, capsys):
    study = tmp_path / "tiny.toml"
    study.write_text(TINY)
    out = tmp_path / "d"
    assert main(["design", str(study), "--out", str(out), "--scheduler", "synchronous",
                 "--no-progress", "--closed-loop", "0"]) == 0
    text = capsys.readouterr().out
    assert "base: worst-case alpha_M" in text and "best: worst-case alpha_M" in text
    summary = json.loads((out / "design.json").read_text())
    rows = list(csv.DictReader((out / "designs.csv").open()))
    assert summary["designs_evaluated"] == len(rows) == 3  # base (50 m), then 30 and 40 m
    assert rows[0]["round"] == "base" and float(rows[0]["anchor_2_x"]) == 50.0
    best = max(rows, key=lambda r: float(r["worst_case_alpha_max_N"] or "-inf"))
    assert summary["best"]["worst_case_alpha_max_N"] == pytest.approx(
        float(best["worst_case_alpha_max_N"]), rel=1e-6)
    assert summary["best"]["worst_case_alpha_max_N"] >= summary["base"]["worst_case_alpha_max_N"]
    system = load_system(out / "best.toml")  # what hctctrl simulate --file reads
    assert system.description.cables[1].anchor[0] == float(best["anchor_2_x"])
    assert system.name == "paper_planar_tiny"
    assert (out / "design_landscape.png").stat().st_size > 0


def test_bad_study_ends_in_one_line(tmp_path, capsys):
    study = tmp_path / "bad.toml"
    study.write_text(TINY.replace("cable_2.anchor.x", "cable_7.anchor.x"))
    assert main(["design", str(study), "--out", str(tmp_path / "d"),
                 "--scheduler", "synchronous"]) == 2
    err = capsys.readouterr().err.strip()
    assert "no cable 'cable_7'" in err and len(err.splitlines()) == 1, err


@pytest.mark.parametrize("extra, match", [
    (["/nonexistent/s.toml"], "is not a study file"),
    (["paper_anchors", "--workers", "0"], "--workers"),
])
def test_bad_arguments(tmp_path, capsys, extra, match):
    with pytest.raises(SystemExit):
        main(["design", *extra, "--out", str(tmp_path / "d")])
    assert match in capsys.readouterr().err


def test_bad_scheduler(tmp_path, capsys):
    assert main(["design", "paper_anchors", "--out", str(tmp_path / "d"),
                 "--scheduler", "bogus"]) == 2
    assert "scheduler 'bogus'" in capsys.readouterr().err


def test_without_dask_the_command_names_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert main(["design", "paper_anchors", "--out", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err
    assert "pip install 'hctctrl[scale]'" in err and "Traceback" not in err


def test_interrupted_design_leaves_the_previous_set(tmp_path, capsys, monkeypatch):
    # best.toml, designs.csv and design.json were written in place one after the other:
    # Ctrl-C in the figure left a new best.toml and designs.csv beside the old design.json
    import hctctrl.studies.design_report as report

    study = tmp_path / "tiny.toml"
    study.write_text(TINY)
    out = tmp_path / "d"
    argv = ["design", str(study), "--out", str(out), "--scheduler", "synchronous",
            "--no-progress", "--closed-loop", "0"]
    assert main(argv) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert sorted(before) == ["best.toml", "design.json", "design_landscape.png", "designs.csv"]
    study.write_text(TINY.replace("lower = 30.0", "lower = 35.0"))  # another search, other files

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "design_landscape_figure", interrupt)
    assert main(argv) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == "hctctrl design: error: interrupted"
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # no staging dir left


def test_model_and_file_replace_the_study_model(tmp_path, capsys):
    # design took neither --model nor --file (every other command does)
    from hctctrl.model.toml_io import write_description
    from hctctrl.models import paper_planar_description

    desc = paper_planar_description()
    desc = type(desc)(**{**desc.__dict__, "name": "my_planar"})
    write_description(desc, tmp_path / "mine.toml")
    study = tmp_path / "tiny.toml"
    study.write_text(TINY.replace('model = "paper_planar"\n', ""))  # no model in the file
    for option, value, name in (("--file", str(tmp_path / "mine.toml"), "my_planar"),
                                ("--model", "paper_planar", "paper_planar")):
        out = tmp_path / option.strip("-")
        assert main(["design", str(study), option, value, "--out", str(out),
                     "--scheduler", "synchronous", "--no-progress", "--closed-loop", "0"]) == 0
        assert json.loads((out / "design.json").read_text())["model"] == name
        assert load_system(out / "best.toml").name == f"{name}_tiny"
    assert main(["design", str(study), "--out", str(tmp_path / "x"),
                 "--scheduler", "synchronous"]) == 2  # neither in the file nor given
    assert "--model NAME / --file FILE" in capsys.readouterr().err


@pytest.mark.parametrize("extra, match", [
    (["--model", "nope"], "--model 'nope' is unknown"),
    (["--file", "/nonexistent/m.toml"], "--file '/nonexistent/m.toml'"),
    (["--file", ""], "--file '' is empty"),
])
def test_bad_model_or_file_is_one_line(tmp_path, capsys, extra, match):
    assert main(["design", "paper_anchors", *extra, "--out", str(tmp_path / "d"),
                 "--scheduler", "synchronous"]) == 2
    err = capsys.readouterr().err.strip()
    assert match in err and len(err.splitlines()) == 1, err


def test_the_closed_loop_check_picks_best_toml_by_the_executed_path(tmp_path, capsys):
    """best.toml is the checked design with the largest alpha_M along the executed path."""
    study = tmp_path / "tiny.toml"
    study.write_text(TINY)
    out = tmp_path / "d"
    assert main(["design", str(study), "--out", str(out), "--scheduler", "synchronous",
                 "--no-progress", "--closed-loop", "1", "--closed-loop-duration", "0.3"]) == 0
    text = capsys.readouterr().out
    assert "closed-loop check (2 designs, 0.3 s at 150 N each" in text
    summary = json.loads((out / "design.json").read_text())
    check = summary["closed_loop"]
    rows = [d["row"] for d in check["designs"]]
    assert rows[0] == check["base_row"] == 0 and len(rows) == 2
    values = {d["row"]: d["closed_loop_N"] for d in check["designs"]}
    assert all(v is not None and v > 0 for v in values.values())
    assert check["best_row"] == max(values, key=values.__getitem__)
    assert summary["static_best"]["worst_case_alpha_max_N"] == pytest.approx(
        check["designs"][1]["static_N"])
    assert check["verdict"] in text
    anchor = load_system(out / "best.toml").description.cables[1].anchor[0]
    csv_rows = list(csv.DictReader((out / "designs.csv").open()))
    assert anchor == float(csv_rows[check["best_row"]]["anchor_2_x"])
    assert [d["values"]["anchor_2_x"] for d in check["designs"]] == [
        float(csv_rows[r]["anchor_2_x"]) for r in rows]


def test_the_check_says_why_not_when_the_base_holds_the_most():
    """When no candidate beats the base in closed loop the verdict says so, and why."""
    from hctctrl.sim.design_check import CheckedDesign, _verdict

    posture = (0.1, 1.0, -1.0)
    base = CheckedDesign(0, 600.0, 367.0, "completed", 0.3, ((0.0, 1.0, -1.0), posture))
    cand = CheckedDesign(5, 900.0, 366.9, "completed", 0.3, ((0.2, 1.0, -1.0), posture))
    text = _verdict([base, cand], 0, 0)
    assert text.startswith("no candidate holds more alpha_M along the executed path than the "
                           "base (367.0 N; candidates row 5: 366.9 N; their static objective "
                           "was up to +300.0 N over the base)")
    assert "re-plans every checked design to the same posture" in text
    assert text.endswith("best.toml is the base")
    moved = CheckedDesign(5, 900.0, 300.0, "completed", 0.3, ((0.2, 1.0, -1.0),))
    assert "it re-plans for the largest margin" in _verdict([base, moved], 0, 0)
    better = CheckedDesign(5, 900.0, 400.0, "completed", 0.3, ((0.2, 1.0, -1.0),))
    assert _verdict([base, better], 5, 0) == ("row 5 holds 400.0 N of alpha_M along the "
                                              "executed path against 367.0 N for the base "
                                              "(+33.0 N)")
