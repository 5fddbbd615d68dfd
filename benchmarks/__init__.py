"""Benchmarks: speed and accuracy against baselines (``python -m benchmarks.NAME``)."""
