"""A flat F_q (here of the cable-free variant) is said as such; it does not stop the command.

Six parallel thrusters: without its cables the vehicle's actuators span 5 of the 9
coordinates of the spatial example. capability and simulate computed both systems, then
stopped in the F_e sections figure with an error naming neither system, and wrote nothing.
"""

from __future__ import annotations

import json
import re

import pytest

from hctctrl.cli import main
from hctctrl.model.toml_io import write_description
from hctctrl.models import spatial_example

pytest.importorskip("matplotlib")


@pytest.fixture
def parallel(tmp_path):
    path = tmp_path / "parallel.toml"
    write_description(spatial_example().description, path)
    path.write_text(re.sub(r"direction = \[[^\]]*\]", "direction = [1.0, 0.0, 0.0]",
                           path.read_text()))
    return path


def test_capability_says_flat_and_writes_its_set(tmp_path, capsys, parallel):
    out = tmp_path / "cap"
    assert main(["capability", "--file", str(parallel), "--points", "8", "--no-progress",
                 "--out", str(out)]) == 0
    std = capsys.readouterr()
    assert ("note: F_e sections at the path start: HCT (with cables): F_q is flat (rank 8 < "
            "n_q = 9), cable-free: F_q is flat (rank 5 < n_q = 9), no section") in std.err
    lines = std.out.splitlines()
    free = lines.index(next(line for line in lines if line.startswith("  cable_free")))
    assert lines[free + 1].strip().startswith("F_q flat (its actuators span fewer than n_q = 9 "
                                              "directions: no force range) at 8 points")
    assert (out / "capability.csv").exists() and (out / "capability.png").exists()


def test_simulate_keeps_both_runs(tmp_path, capsys, parallel):
    out = tmp_path / "sim"
    code = main(["simulate", "--file", str(parallel), "--duration", "0.05", "--settle", "0.01",
                 "--no-progress", "--out", str(out)])
    assert code in (0, 3), capsys.readouterr().err
    assert set(json.loads((out / "summary.json").read_text())) >= {"hct", "cable_free"}
    assert (out / "log_cable_free.npz").exists() and (out / "force.png").exists()
