"""``hctctrl workspace``: outputs, and one clear line for every bad option."""

from __future__ import annotations

import json
import sys

import pytest

from hctctrl.cli import main

TINY = "x=10:40:3,depth=5:15:2,pitch=0,arm=fixed"


def test_workspace_writes_data_summary_and_figures(tmp_path, capsys):
    pytest.importorskip("pyarrow", reason="needs the scale extra: pip install 'hctctrl[scale]'")
    import pyarrow.dataset as ds

    out = tmp_path / "w"
    assert main(["workspace", "--out", str(out), "--grid", TINY, "--scheduler", "synchronous",
                 "--chunk", "2", "--no-progress"]) == 0
    summary = json.loads((out / "workspace.json").read_text())
    assert summary["points_evaluated"] == 6
    assert 0.0 <= summary["share_task_fits"]["hct"] <= 1.0
    table = ds.dataset(out / "points", format="parquet").to_table()
    assert table.num_rows == 6 and "hct_alpha_max" in table.column_names
    assert (out / "workspace_alpha_max.png").stat().st_size > 0
    assert (out / "workspace_fit.png").stat().st_size > 0


@pytest.mark.parametrize("extra, match", [
    (["--grid", "x=1:2"], "LO:HI:N"),
    (["--workers", "0"], "--workers"),
    (["--task", "nan"], "--task"),
    (["--direction", "0", "0"], "--direction 0 0 must be 2 numbers for paper_planar (n_e = 2), "
     "not all zero; e.g. 0 -1"),
    (["--direction", "0", "1", "1"], "--direction 0 1 1 must be 2 numbers"),
    (["--scheduler", "bogus"], "scheduler 'bogus'"),
    (["--chunk", "-3"], "--chunk"),
    (["--file", "/nonexistent/x.toml"], "x.toml"),
])
def test_bad_options_end_in_one_line(tmp_path, capsys, extra, match):
    with pytest.raises(SystemExit) if extra[0] in ("--workers", "--task", "--chunk") else (
            _nothing()):
        status = main(["workspace", "--out", str(tmp_path / "w"), "--grid", TINY, *extra])
        assert status != 0
    err = capsys.readouterr().err.strip()
    assert match in err and "Traceback" not in err and len(err.splitlines()) == 1, err


def test_unwritable_out(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(SystemExit):
        main(["workspace", "--out", str(f / "w")])
    assert "is a file" in capsys.readouterr().err


def test_without_dask_the_command_names_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert main(["workspace", "--out", str(tmp_path / "w"), "--grid", TINY]) == 2
    assert "pip install 'hctctrl[scale]'" in capsys.readouterr().err


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


@pytest.mark.parametrize("when", ["chunks", "figures"])
def test_interrupted_or_failed_run_leaves_the_previous_set(tmp_path, capsys, monkeypatch, when):
    """The old chunks were deleted first and new ones written in place, beside the old json."""
    pytest.importorskip("pyarrow", reason="needs the scale extra: pip install 'hctctrl[scale]'")
    import hctctrl.studies.figures
    import hctctrl.studies.workspace

    out = tmp_path / "w"
    argv = ["workspace", "--out", str(out), "--grid", TINY, "--scheduler", "synchronous",
            "--chunk", "2", "--no-progress"]
    assert main(argv) == 0
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    if when == "chunks":  # Ctrl-C after the first chunk is written
        real = hctctrl.studies.workspace.run_workspace

        def interrupted(*args, on_chunk, **kwargs):
            def one_then_stop(chunk, cols):
                on_chunk(chunk, cols)
                raise KeyboardInterrupt

            return real(*args, on_chunk=one_then_stop, **kwargs)

        monkeypatch.setattr(hctctrl.studies.workspace, "run_workspace", interrupted)
    else:  # a figure fails after every chunk is written
        def broken(*args, **kwargs):
            raise OSError(28, "No space left on device")

        monkeypatch.setattr(hctctrl.studies.figures, "fit_region_figure", broken)
    assert main([*argv[:4], "x=10:40:2,depth=5:15:2,pitch=0,arm=fixed", *argv[5:]]) == (
        130 if when == "chunks" else 1)
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "hctctrl workspace: error: interrupted" if when == "chunks"
        else "hctctrl workspace: error: No space left on device")
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before  # the same set, no staging directory left
    assert sorted(p.name for p in out.iterdir()) == ["points", "workspace.json",
                                                     "workspace_alpha_max.png",
                                                     "workspace_fit.png"]


def test_a_scheduler_that_does_not_answer_is_the_only_line(tmp_path, capsys, monkeypatch):
    """The header line came first, before the connection failed (two lines)."""
    pytest.importorskip("pyarrow", reason="needs the scale extra: pip install 'hctctrl[scale]'")
    pytest.importorskip("distributed", reason="needs the scale extra")
    import contextlib

    import hctctrl.studies.engine
    from hctctrl.exceptions import HCTError

    @contextlib.contextmanager
    def refused(scheduler, workers=None):
        raise HCTError(f"scheduler {scheduler!r} did not answer (Timed out); start one with "
                       "'dask scheduler' or use --scheduler local")
        yield

    monkeypatch.setattr(hctctrl.studies.engine, "client_for", refused)
    assert main(["workspace", "--out", str(tmp_path / "w"), "--grid", TINY, "--scheduler",
                 "tcp://127.0.0.1:1", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["hctctrl workspace: error: scheduler 'tcp://127.0.0.1:1' did not answer "
                   "(Timed out); start one with 'dask scheduler' or use --scheduler local"]
    assert not (tmp_path / "w" / "workspace.json").exists()
