"""The serve-latency benchmark runs end to end on a few requests (speed is not checked)."""

from __future__ import annotations

import pytest

pytest.importorskip("cyclonedds", reason="needs the ros extra: pip install -e '.[ros]'")


def test_serve_latency_benchmark_runs(capsys):
    """On domain 230, outside tests/deploy's ids (150-229), which another worker may run."""
    from benchmarks import serve_latency

    assert serve_latency.main(["--requests", "20", "--models", "paper_planar", "--domain", "230",
                               "--no-results"]) == 0
    out = capsys.readouterr().out
    assert "| paper_planar | 5 | 8 | 20 / 20 |" in out
