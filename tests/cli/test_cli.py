"""The command line: model summary, capability sweep, error handling."""

from __future__ import annotations

import csv

import pytest
from cli_checks import one_line

from hctctrl import ModelError, load_system, models
from hctctrl.cli import Parser, main
from hctctrl.cli._arg_types import (
    finite_float,
    float_in,
    input_file,
    int_in,
    non_negative_float,
    non_negative_int,
    output_dir,
    positive_float,
    positive_int,
)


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


# ------------------------------------------------------------ error handling
def _patched_model_cmd(monkeypatch, exc: BaseException):
    import hctctrl.cli.model_cmd as model_cmd

    def boom(args):
        raise exc

    monkeypatch.setattr(model_cmd, "cmd_model", boom)


@pytest.mark.parametrize(("exc", "status", "text"), [
    (ModelError("mass = -1 must be positive"), 2, "mass = -1 must be positive"),
    (PermissionError(13, "Permission denied", "/x/summary.json"), 1,
     "Permission denied: '/x/summary.json'"),
    (IsADirectoryError(21, "Is a directory", "/tmp"), 1, "Is a directory: '/tmp'"),
    (RuntimeError("kaput"), 70, "internal error RuntimeError: kaput (this is a bug in hctctrl; "
     "rerun with --debug"),
    (KeyboardInterrupt(), 130, "interrupted"),
])
def test_errors_end_in_one_line_and_a_status(monkeypatch, capsys, exc, status, text):
    _patched_model_cmd(monkeypatch, exc)
    assert main(["model"]) == status
    line = one_line(capsys.readouterr().err)
    assert line.startswith("hctctrl model: error: ") and text in line


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_shows_the_traceback(monkeypatch, capsys, where):
    _patched_model_cmd(monkeypatch, RuntimeError("kaput"))
    argv = ["--debug", "model"] if where == "before" else ["model", "--debug"]
    assert main(argv) == 70
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "RuntimeError: kaput" in err
    assert err.rstrip().splitlines()[-1].startswith("hctctrl model: error: internal error")


def test_help_shows_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "random seed (range: between 0 and 4294967295) (default: 0)" in out
    assert "task force along s [N] (default 300 on the built-in paper_planar" in out
    assert "(default: None)" not in out and "(default: False)" not in out
    assert "(default: )" not in out  # --fault's [] printed as an empty default


# ------------------------------------------------------- argparse types
def _parse(kind, text, capsys):
    p = Parser(prog="t")
    p.add_argument("--x", type=kind)
    try:
        return p.parse_args([f"--x={text}"]).x
    except SystemExit as exc:
        assert exc.code == 2
        return one_line(capsys.readouterr().err)


@pytest.mark.parametrize(("kind", "text", "message"), [
    (positive_float, "0", "'0' is out of range; give a number > 0"),
    (positive_float, "-1", "'-1' is out of range; give a number > 0"),
    (positive_float, "nan", "'nan' is not finite"),
    (positive_float, "inf", "'inf' is not finite"),
    (positive_float, "1e999", "'1e999' is not finite"),
    (positive_float, "abc", "'abc' is not a number"),
    (non_negative_float, "-0.1", "give a number >= 0"),
    (finite_float, "-inf", "not finite"),
    (float_in(0.0, 10.0, unit="s"), "11", "'11' is out of range; give a number between 0 and 10 s"),
    (float_in(0.0, 10.0, low_open=True), "0", "'0' is out of range; give a number > 0 and <= 10"),
    (float_in(0.0, 10.0, unit="s"), "nan", "'nan' is not finite; give a number between 0 and "
     "10 s"),
    (float_in(unit="s"), "inf", "'inf' is not finite; give a finite number [s]"),
    (int_in(1, 5), "6", "'6' is out of range; give an integer between 1 and 5"),
    (non_negative_int, "-1", "'-1' is out of range; give an integer >= 0"),
    (non_negative_int, "1.5", "'1.5' is not an integer"),
    (positive_int, "0", "give an integer >= 1"),
])
def test_number_types_refuse_bad_values(capsys, kind, text, message):
    line = _parse(kind, text, capsys)
    assert isinstance(line, str) and line.startswith("t: error: argument --x: "), line
    assert message in line, line


@pytest.mark.parametrize(("kind", "text", "value"), [
    (positive_float, "1e-3", 1e-3), (non_negative_float, "0", 0.0), (finite_float, "-2", -2.0),
    (non_negative_int, "0", 0), (positive_int, "7", 7),
])
def test_number_types_accept_good_values(capsys, kind, text, value):
    assert _parse(kind, text, capsys) == value


def test_output_dir_checked_before_any_work(tmp_path, capsys):
    new = tmp_path / "a" / "b"
    assert _parse(output_dir, str(new), capsys) == new
    assert not new.exists()  # nothing created
    f = tmp_path / "file"
    f.write_text("x")
    assert "is a file; give a directory" in _parse(output_dir, str(f), capsys)
    assert "which is a file" in _parse(output_dir, str(f / "sub"), capsys)
    assert "is not writable" in _parse(output_dir, "/sys/hctctrl-out", capsys)


def test_input_file(tmp_path, capsys):
    f = tmp_path / "in.toml"
    f.write_text("x")
    assert _parse(input_file, str(f), capsys) == f
    assert "does not exist" in _parse(input_file, str(tmp_path / "nope"), capsys)
    assert "is not a regular file" in _parse(input_file, str(tmp_path), capsys)


# ------------------------- model --file: the API's error, the file named as the option
def _bad_model_files(tmp_path):
    text = models.builtin_toml("paper_planar").read_text(encoding="utf-8")
    files = {
        "missing": tmp_path / "nope.toml",
        "directory": tmp_path,
        "bad TOML": tmp_path / "bad.toml",
        "non-UTF-8": tmp_path / "latin1.toml",
        "deep nesting": tmp_path / "deep.toml",
        "missing key": tmp_path / "missing.toml",
        "string mass": tmp_path / "mass.toml",
        "negative gravity": tmp_path / "gravity.toml",
        "typo key": tmp_path / "typo.toml",
        "nan mass": tmp_path / "nan.toml",
        "short vector": tmp_path / "short.toml",
        "empty": tmp_path / "empty.toml",
    }
    files["bad TOML"].write_text("name = \n")
    files["non-UTF-8"].write_bytes(b'name = "\xfcber"\n')
    files["deep nesting"].write_text("x = " + "[" * 5000 + "]" * 5000)
    files["missing key"].write_text(text.replace("f_max = 75.0\n", "", 1))
    files["string mass"].write_text(text.replace("mass = 145.0", 'mass = "145"'))
    files["negative gravity"].write_text(text.replace("gravity = 9.81", "gravity = -9.81"))
    files["typo key"].write_text(text.replace("mass = 145.0", "mas = 145.0"))
    files["nan mass"].write_text(text.replace("mass = 145.0", "mass = nan"))
    files["short vector"].write_text(text.replace("current = [0.25, 0.0]", "current = [0.25]"))
    files["empty"].write_text("")
    return files


@pytest.mark.parametrize("case", ["missing", "directory", "bad TOML", "non-UTF-8", "deep nesting",
                                  "missing key", "string mass", "negative gravity", "typo key",
                                  "nan mass", "short vector", "empty"])
def test_model_bad_file_is_one_line_exit_2_and_the_api_message(tmp_path, capsys, case):
    path = _bad_model_files(tmp_path)[case]
    with pytest.raises(ModelError) as api:
        load_system(path)
    assert main(["model", "--file", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    # what is wrong with the file itself names the option the user typed, not the API's
    # argument; what is wrong inside it starts with the file, as from the API
    expected = str(api.value).replace(f"path = '{path}'", f"--file '{path}'")
    assert ("--file" in expected) == (case in FILE_LEVEL)
    assert one_line(captured.err) == f"hctctrl model: error: {' '.join(expected.split())}"


#: The cases of :func:`_bad_model_files` that are about the file, not its content.
FILE_LEVEL = ("missing", "directory", "bad TOML", "non-UTF-8", "deep nesting")


def test_unknown_model_name_is_a_model_error(capsys):
    import argparse as ap

    from hctctrl.cli._systems import system_from_args

    with pytest.raises(ModelError, match=r"--model 'nope' is unknown"):
        system_from_args(ap.Namespace(model="nope", file=None))
    assert main(["model", "--model", "nope"]) == 2
    one_line(capsys.readouterr().err)


@pytest.mark.parametrize(("argv", "message"), [
    (["--model", ""], "--model '' is unknown; built-in models"),  # was paper_planar, silently
    (["--file", ""], "--file '' is empty; give the path of a .toml description file"),
])
def test_empty_model_or_file_is_refused(capsys, argv, message):
    assert main(["model", *argv]) == 2
    assert message in one_line(capsys.readouterr().err)


def test_capability_spatial_horizontal_plane_and_sections(tmp_path, capsys):
    out = tmp_path / "cap"
    assert main(["capability", "--model", "spatial_example", "--plane", "xy", "--points", "12",
                 "--out", str(out), "--no-progress"]) == 0
    for name in ("capability.csv", "capability.png", "force_sets.png"):
        assert (out / name).exists()
    assert main(["capability", "--model", "paper_planar", "--plane", "xy",
                 "--out", str(tmp_path / "bad")]) != 0
    assert "--plane xy (the horizontal circle" in capsys.readouterr().err


# ------------------------------------ bad input a new user types: one line, option, value, fix
def test_unknown_option_after_a_subcommand_is_that_subcommands_error(capsys):
    # argparse handed it up to the top parser: "hctctrl: error: ... (see 'hctctrl --help')"
    with pytest.raises(SystemExit) as exc:
        main(["model", "--bogus", "1"])
    assert exc.value.code == 2
    assert one_line(capsys.readouterr().err) == (
        "hctctrl model: error: unrecognized arguments: --bogus 1 (see 'hctctrl model --help')")
    with pytest.raises(SystemExit):
        main(["--bogus", "model"])  # before the subcommand: the top parser's, as before
    assert one_line(capsys.readouterr().err).startswith("hctctrl: error: unrecognized")


@pytest.mark.parametrize("command, extra", [
    ("campaign", ["--runs", "1"]),
    ("sweep-force", ["--forces", "50:50:1"]),
])
def test_a_spatial_model_for_a_planar_command_names_the_option_and_the_fix(tmp_path, capsys,
                                                                           command, extra):
    assert main([command, "--model", "spatial_example", "--out", str(tmp_path), *extra]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"hctctrl {command}: error: --model 'spatial_example' is a spatial system; {command} "
        "runs the perturbed truth and the real actuator and sensor models, which are planar "
        "only: give a planar model with cables, e.g. --model paper_planar")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command, extra", [
    ("capability", []),
    ("campaign", ["--runs", "1"]),
    ("sweep-force", ["--forces", "50:50:1"]),
])
def test_a_model_without_cables_names_the_file_and_the_fix(tmp_path, capsys, command, extra):
    from hctctrl.model.toml_io import write_description

    free = write_description(models.paper_planar(cables=False).description,
                             tmp_path / "free.toml")
    out = tmp_path / "out"
    assert main([command, "--file", str(free), "--out", str(out), *extra]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"hctctrl {command}: error: --file '{free}' ('{load_system(free).name}') has no cables; "
        f"{command} compares a system with cables with its cable-free version: give a model "
        "with cables, e.g. --model paper_planar")
    assert not out.exists()
