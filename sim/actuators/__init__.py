"""Actuator models: commanded -> applied forces (protocol in :mod:`sim.actuators.base`)."""
