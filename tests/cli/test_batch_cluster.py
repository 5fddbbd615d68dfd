"""``campaign`` and ``sweep-force`` on a Dask cluster: the rows of the single-process run.

The cluster is the one a user starts by hand: ``dask scheduler`` and ``dask
worker`` processes on 127.0.0.1, started here as subprocesses; the commands get
its address with ``--scheduler tcp://127.0.0.1:PORT``. The Parquet rows are
compared with those of ``--scheduler synchronous`` (this process, no Dask)
without the wall-clock column ``real_time_factor``.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hctctrl.cli import main

pytest.importorskip("distributed")
pq = pytest.importorskip("pyarrow.parquet")

ROOT = Path(__file__).resolve().parents[2]


def _rows(path: Path) -> list[dict]:
    """The rows of a Parquet table without the wall-clock column, in seed-system order.

    NaN (a metric of a run shorter than the settling time) is written ``"nan"``, so
    that equal rows compare equal.
    """
    rows = [{k: "nan" if isinstance(v, float) and math.isnan(v) else v
             for k, v in r.items() if k != "real_time_factor"}
            for r in pq.read_table(path).to_pylist()]
    return sorted(rows, key=lambda r: (r.get("seed", 0), r["system"], r.get("force_N", 0)))


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """The address of a ``dask scheduler`` with one ``dask worker`` (one thread); stopped after."""
    import distributed

    tmp = tmp_path_factory.mktemp("cluster")
    info = tmp / "scheduler.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    common = ["--no-dashboard"]
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--scheduler-file", str(info), *common],
                              cwd=tmp, env=env, stdout=subprocess.DEVNULL,
                              stderr=open(tmp / "scheduler.log", "w"))]
    try:
        deadline = time.monotonic() + 120
        while not info.exists() or not info.read_text().strip():
            if time.monotonic() > deadline or procs[0].poll() is not None:
                pytest.fail("dask scheduler did not start: " + (tmp / "scheduler.log").read_text())
            time.sleep(0.2)
        time.sleep(0.2)  # the file is written whole before it is read
        address = json.loads(info.read_text())["address"]
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "dask", "worker", address, "--nworkers", "1", "--nthreads",
             "1", *common], cwd=tmp, env=env, stdout=subprocess.DEVNULL,
            stderr=open(tmp / "worker.log", "w")))
        with distributed.Client(address, timeout="60s") as client:
            client.wait_for_workers(1, timeout=180)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                p.kill()


def _ran_on(address: str, prefix: str) -> int:
    """How many tasks named ``prefix`` the scheduler at ``address`` has seen (a growing count)."""
    import distributed

    def count(dask_scheduler, prefix=prefix):
        tp = dask_scheduler.task_prefixes.get(prefix)
        return 0 if tp is None else int(sum(tp.state_counts.values()))

    with distributed.Client(address, timeout="60s") as client:
        return client.run_on_scheduler(count)


def test_campaign_on_a_cluster_gives_the_rows_of_one_process(tmp_path, capsys, cluster):
    """The same seeds on the cluster's worker and in this process: the same rows."""
    args = ["campaign", "--runs", "2", "--duration", "0.4", "--seed", "11", "--no-progress",
            "--no-figures"]
    assert main([*args, "--scheduler", "synchronous", "--out", str(tmp_path / "one")]) == 0
    before = _ran_on(cluster, "run_summary")
    assert main([*args, "--scheduler", cluster, "--out", str(tmp_path / "dask")]) == 0
    assert _ran_on(cluster, "run_summary") >= before + 4  # the four runs were made there
    one, dask = _rows(tmp_path / "one" / "campaign.parquet"), _rows(
        tmp_path / "dask" / "campaign.parquet")
    assert [(r["seed"], r["system"]) for r in dask] == [
        (11, "cable_free"), (11, "hct"), (12, "cable_free"), (12, "hct")]
    assert any(k.startswith("truth.") for k in dask[0])  # the drawn plant is in the rows
    assert dask[0]["truth.vehicle.mass"] != dask[2]["truth.vehicle.mass"]  # seed by seed
    assert dask == one
    systems = pq.read_table(tmp_path / "dask" / "campaign_systems.parquet").to_pylist()
    assert [s["system"] for s in systems] == ["hct", "cable_free"]
    assert all(s["runs"] == 2 for s in systems)
    assert not list((tmp_path / "dask").glob("*.partial.jsonl"))  # committed as a set


def test_sweep_on_a_cluster_gives_the_rows_of_one_process(tmp_path, capsys, cluster):
    args = ["sweep-force", "--forces", "100:200:100", "--refine", "0", "--duration", "0.4",
            "--no-progress", "--no-figures"]
    assert main([*args, "--scheduler", "synchronous", "--out", str(tmp_path / "one")]) in (0, 3)
    assert main([*args, "--scheduler", cluster, "--out", str(tmp_path / "dask")]) in (0, 3)
    one, dask = _rows(tmp_path / "one" / "sweep.parquet"), _rows(
        tmp_path / "dask" / "sweep.parquet")
    assert len(dask) == 4 and dask == one
