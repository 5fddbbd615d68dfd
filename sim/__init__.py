"""Closed-loop simulation of an HCT-UVMS: plant, sensors, estimator, controller, runner."""
