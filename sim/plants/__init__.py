"""Plants: what the loop integrates (protocol in :mod:`sim.plants.base`)."""
