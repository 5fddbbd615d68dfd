"""The Dask engine: how it starts local worker processes."""

from __future__ import annotations

import os
import time

import pytest

from hctctrl.studies.engine import TRIM, client_for, map_chunks, worker_threads


def _trim() -> str | None:
    return os.environ.get(TRIM)


def test_worker_processes_keep_glibcs_dynamic_mmap_threshold(monkeypatch):
    """No MALLOC_TRIM_THRESHOLD_ in the workers (Dask's nanny sets 65536 by default)."""
    pytest.importorskip("distributed", reason="needs the scale extra: pip install 'hctctrl[scale]'")
    monkeypatch.delenv(TRIM, raising=False)
    with client_for("processes", 1) as client:
        values = list(client.run(_trim).values())
    assert values == [None]
    assert _trim() is None  # and this process was not given it either


def _diagnostics(dask_worker) -> tuple[bool, bool]:
    """(the task profiler runs, the event-loop tick is at Dask's 20 ms) in this worker."""
    return "profile" in dask_worker.periodic_callbacks, dask_worker._tick_interval < 0.1


@pytest.mark.parametrize("kind", ["local", "processes"])
def test_a_local_cluster_runs_without_the_dashboards_diagnostics(kind):
    """No task profiler and a slow tick in every worker, threads or processes; thread count."""
    pytest.importorskip("distributed", reason="needs the scale extra: pip install 'hctctrl[scale]'")
    with client_for(kind, 2) as client:
        assert list(client.run(_diagnostics).values()) == [(False, False)] * 2
        assert worker_threads(client) == 2
    assert worker_threads(None) == 1


def _spin(seconds: float) -> float:
    """Burn ``seconds`` of this thread's CPU time; return it."""
    t0 = time.thread_time()
    while time.thread_time() - t0 < seconds:
        pass
    return seconds


def test_map_accounts_the_cpu_of_each_process():
    """Worker processes: their CPU over the map holds their chunks' CPU; threads: none listed."""
    pytest.importorskip("distributed", reason="needs the scale extra: pip install 'hctctrl[scale]'")
    chunks = [0.05] * 4
    got: list[float] = []
    with client_for("processes", 1) as client:
        t = map_chunks(client, _spin, chunks, done=lambda i, r: got.append(r))
    assert sorted(got) == chunks
    assert len(t.worker_cpu_s) == 1
    assert t.nanny_cpu_s == ()  # a local cluster's nannies run in this process: client_cpu_s
    assert t.worker_cpu_s[0] >= sum(t.cpu_s) >= 0.2
    assert t.map_s >= sum(t.wall_s) >= 0.2
    assert 0.0 <= t.client_cpu_s < t.map_s  # the chunks ran in the worker, not here
    with client_for("local", 2) as client:  # threads of this process: no worker process
        t = map_chunks(client, _spin, chunks, done=lambda i, r: None)
    assert t.worker_cpu_s == () and t.client_cpu_s >= sum(t.cpu_s) >= 0.2
    t = map_chunks(None, _spin, chunks, done=lambda i, r: None)
    assert t.worker_cpu_s == () and t.client_cpu_s >= sum(t.cpu_s) >= 0.2


def test_ctrl_c_during_a_local_clusters_close_arrives_after_it(monkeypatch):
    """The close runs to its end, then the KeyboardInterrupt (exit 130), not half way.

    A Ctrl-C during Dask's shutdown used to break it half way: the cluster was
    left to Dask's exit handler (a traceback), or the interrupt was swallowed.
    """
    distributed = pytest.importorskip("distributed",
                                      reason="needs the scale extra: pip install 'hctctrl[scale]'")
    import signal

    real = distributed.LocalCluster.close
    state = {"calls": 0, "finished": 0}

    def close(self, *args, **kwargs):
        state["calls"] += 1
        if state["calls"] == 1:
            signal.raise_signal(signal.SIGINT)
        out = real(self, *args, **kwargs)
        state["finished"] += 1
        return out

    monkeypatch.setattr(distributed.LocalCluster, "close", close)
    with pytest.raises(KeyboardInterrupt):
        with client_for("local", 1) as client:
            assert worker_threads(client) == 1
    assert state == {"calls": 1, "finished": 1}
