"""The benchmark code runs on tiny inputs, so that it cannot rot (speed is not checked)."""

from __future__ import annotations

import csv

import pytest

pytest.importorskip("matplotlib", reason="the benchmark figure needs matplotlib")


def test_solver_benchmark_on_a_tiny_problem_set(tmp_path):
    from benchmarks import solvers

    assert solvers.main(["--quick", "--size", "6", "--out", str(tmp_path)]) == 0
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    names = {r["name"] for r in rows}
    assert "hctctrl daqp (warm)" in names and "solve_qp(proxqp) baseline" in names
    daqp = [r for r in rows if r["name"] == "hctctrl daqp (warm)"]
    # success is over a set's feasible problems (NaN for a set with none: at --quick size the
    # cable-free closed-loop set can be all infeasible, the task does not fit cable-free)
    assert sum(int(r["feasible"]) for r in daqp) > 0
    assert all(float(r["success"]) == 1.0 for r in daqp if int(r["feasible"]) > 0)
    assert (tmp_path / "table.md").read_text().count("|") > 50
    assert (tmp_path / "solvers.png").exists()


def test_allocation_benchmark_runs():
    from benchmarks import allocation

    assert allocation.main(["--ticks", "50", "--lap", "1", "--infeasible", "5"]) == 0


def test_capability_benchmark_runs():
    pytest.importorskip("pycapacity", reason="the capability benchmark compares with pycapacity")
    from benchmarks import capability

    assert capability.main(["--repeat", "3"]) == 0


def test_spatial_dynamics_benchmark_runs(capsys):
    from benchmarks import spatial_dynamics

    assert spatial_dynamics.main(["--calls", "10"]) == 0
    assert "ours: CRBA kernel" in capsys.readouterr().out


def test_closed_loop_benchmark_runs(capsys):
    from benchmarks import closed_loop

    assert closed_loop.main(["--duration", "0.2", "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    assert "| spatial_example |" in out and "| paper_planar |" in out
    assert "| allocator | hooks | loop body |" in out  # the stages of a tick


def test_spatial_disturbance_benchmark_runs(capsys):
    from benchmarks import spatial_disturbance

    assert spatial_disturbance.main(["--duration", "0.2", "--plants", "lightweight",
                                     "--configs", "0,5"]) == 0
    out = capsys.readouterr().out
    assert "| lightweight, pose, plain |" in out
    assert "| lightweight, pose+dvl+gyro, disturbance M_RB |" in out
    assert "spatial_example: eig(M_RB^-1 M)" in out and "| pose+dvl+gyro, disturbance M_RB |" in out


def test_design_study_benchmark_runs(capsys):
    pytest.importorskip("distributed", reason="hctctrl design's search runs on Dask")
    from benchmarks import design_study

    assert design_study.main(["--quick", "--closed-loop", "1", "--duration", "0.3",
                              "--scheduler", "synchronous", "--no-results"]) == 0
    out = capsys.readouterr().out
    assert "| design | values | static objective [N] | min alpha_M along the executed path" in out
    assert "| base" in out and "verdict: " in out
