"""The Dask engine: how it starts local worker processes."""

from __future__ import annotations

import os

import pytest

from hctctrl.studies.engine import TRIM, client_for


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
