"""Sensors: truth -> measurements at their own rates (protocol in :mod:`sim.sensors.base`)."""
