"""``hctctrl simulate --allocator``: every method runs, bad values end in one clear line."""

from __future__ import annotations

import json

import pytest

from hctctrl.cli import main


@pytest.mark.parametrize("method", ["pinv-clip", "wls"])
def test_simulate_with_a_baseline_allocator(method, tmp_path, capsys):
    """A short run completes with the method, and summary.json names it."""
    args = ["simulate", "--out", str(tmp_path), "--allocator", method, "--duration", "0.05",
            "--cables", "--no-figures", "--no-progress"]
    assert main(args) == 0
    assert f"allocator {method}" in capsys.readouterr().out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["config"]["allocator"] == method
    assert summary["hct"]["status"] == "completed"


@pytest.mark.parametrize("extra, message", [
    (["--allocator", "pinv"], "invalid choice: 'pinv'"),
    (["--allocator", ""], "invalid choice: ''"),
    (["--allocator", "wls", "--solver", "daqp"], "--solver daqp applies to --allocator qp only"),
])
def test_bad_allocator_options_are_one_line_errors(extra, message, tmp_path, capsys):
    try:
        code = main(["simulate", "--out", str(tmp_path), "--duration", "0.05", "--no-progress",
                     *extra])
    except SystemExit as exc:  # argparse's own usage errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
