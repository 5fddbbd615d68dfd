"""The methods benchmark runs on tiny inputs (it cannot rot; numbers are not checked)."""

from __future__ import annotations

import csv

import pytest

pytest.importorskip("matplotlib", reason="the benchmark figure needs matplotlib")


def test_methods_benchmark_on_tiny_sets(tmp_path):
    """--quick on 4 requests per set writes the table, the CSV and the figure."""
    from benchmarks import methods

    args = ["--quick", "--size", "4", "--duration", "0.3", "--forces", "150",
            "--cable-free-forces", "--out", str(tmp_path)]
    assert methods.main(args) == 0
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert {r["method"] for r in rows} == set(methods.OPEN_METHODS)
    assert {r["set"] for r in rows} >= {"boundary_planar", "boundary_spatial"}
    qp = [r for r in rows if r["method"] == "qp" and r["feasible"] != "0"]
    assert qp and all(float(r["exact_share"]) == 1.0 for r in qp)
    assert "| pinv-clip |" in (tmp_path / "table.md").read_text()
    assert (tmp_path / "methods.png").stat().st_size > 0
    closed = list(csv.DictReader((tmp_path / "closed_loop.csv").open()))
    assert [r["method"] for r in closed] == list(methods.METHODS)
    assert all(r["status"] == "completed" and r["force_N"] == "150.0" for r in closed)


def test_methods_benchmark_rejects_bad_sizes(tmp_path, capsys):
    """Bad sizes, forces, durations and records end in a usage error, not a traceback."""
    from benchmarks import methods

    (tmp_path / "empty.npz").write_bytes(b"not a zip")
    for bad, word in ((["--size", "0"], "--size 0"), (["--forces", "nan"], "--forces nan"),
                      (["--duration", "-1"], "--duration -1"),
                      (["--record", str(tmp_path / "none.npz")], "cannot read"),
                      (["--record", str(tmp_path / "empty.npz")], "cannot read")):
        with pytest.raises(SystemExit) as exc:
            methods.main([*bad, "--out", str(tmp_path)])
        assert exc.value.code == 2
        assert word in capsys.readouterr().err
