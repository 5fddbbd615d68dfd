"""The closed-loop simulator around :mod:`hctctrl` (planar and spatial; see docs/).

The repository's ``sim/`` folder is the source of ``hctctrl.sim``: setuptools'
``package-dir`` mapping installs it there (editable and wheel installs alike), so
no generic top-level ``sim`` package lands in site-packages. Import it as
``hctctrl.sim``; importing the folder as ``sim`` (from the checkout root) is
refused rather than giving a second copy of every module.

Seams (each a protocol in a ``base.py`` and today's implementation beside it):

* :mod:`hctctrl.sim.plants` -- ``Plant`` (``reset``, ``step(applied, dt)``, ``state() ->
  PlantState``); :class:`hctctrl.sim.plants.lightweight.LightweightPlant`.
* :mod:`hctctrl.sim.actuators` -- ``ActuatorModel`` per kind, grouped by an
  ``ActuatorBank``; :mod:`hctctrl.sim.actuators.lag` (first-order lags).
* :mod:`hctctrl.sim.sensors` -- ``Sensor`` (``name``, ``rate``, ``measure(state, rng)``);
  :mod:`hctctrl.sim.sensors.ideal` (pose, encoders, force).
* :mod:`hctctrl.sim.hooks` -- ``TickHook`` (faults, recorders, the divergence guard).
* :mod:`hctctrl.sim.log` -- ``TickLog``, channels any component adds.
* :mod:`hctctrl.sim.frames` -- ``TaskFrame``: the task dimension (planar, spatial) as data.
* :mod:`hctctrl.sim.loop` -- ``build(system, config, Components(...)) -> Loop``,
  ``Loop.run(hooks) -> RunResult``; :mod:`hctctrl.sim.runner` composes a run.
"""

if __name__ != "hctctrl.sim":
    raise ImportError(
        f"the simulator is hctctrl.sim, not {__name__!r}: import it as hctctrl.sim "
        "(the sim/ folder is installed under that name; run `pip install -e .` first)"
    )
