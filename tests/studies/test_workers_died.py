"""All Dask workers dead: one line saying so (not Dask's "No valid workers found"), no hang."""

from __future__ import annotations

import time

import pytest

import hctctrl.studies.engine as engine

distributed = pytest.importorskip("distributed", reason="needs the [scale] extra")


def _slow(chunk, shared):
    time.sleep(0.2)
    return chunk + shared


@pytest.fixture
def cluster():
    import dask

    with dask.config.set(engine.QUIET):
        c = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                     dashboard_address=None, silence_logs=40)
    client = distributed.Client(c)
    yield c, client
    client.close()
    c.close()


def test_no_worker_left_at_the_start_is_said(cluster):
    c, client = cluster
    c.scale(0)
    deadline = time.monotonic() + 30
    while client.scheduler_info()["workers"] and time.monotonic() < deadline:
        time.sleep(0.1)
    with pytest.raises(engine.WorkersDied, match=r"the Dask workers died or left \(0 of 3 "
                       r"chunks were done; nothing was written\): start workers again"):
        engine.map_chunks(client, _slow, [1, 2, 3], 10, done=lambda i, r: None)


def test_workers_leaving_during_the_map_end_it_with_the_line(cluster, monkeypatch):
    # Dask waits for a worker forever: the map hung with no word
    c, client = cluster
    monkeypatch.setattr(engine, "NO_WORKER_GRACE_S", 1.0)
    got = []

    def done(i, result):
        got.append(result)
        if len(got) == 1:
            c.scale(0)  # the cluster keeps no worker (retired ones would be started again)

    t0 = time.monotonic()
    with pytest.raises(engine.WorkersDied, match=r"chunks were done; nothing was written"):
        engine.map_chunks(client, _slow, list(range(8)), 10, done=done)
    assert time.monotonic() - t0 < 60
    assert 1 <= len(got) < 8
