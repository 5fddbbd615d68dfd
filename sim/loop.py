"""The closed loop: build the components of a run, then tick them.

One tick (control period ``dt``, 1 ms by default)::

    plant state -> sensors that are due (each at its own rate, own generator)
    -> Kalman filter (predict every tick, one update with the samples that arrived)
    -> controller f_q -> allocator -> controller observes the allocation
    -> actuator bank -> plant step (``substeps`` times)
    -> tick hooks (faults, recorders, the divergence guard)

:func:`build` selects the components: the defaults of :class:`Components`
(the lightweight plant, first-order lags, the planar sensors, the
motion-force controller) or the factories a caller passes instead; a
controller is anything that implements
:class:`hctctrl.sim.controller_base.Controller`. A :class:`hctctrl.exceptions.SimulationError`
raised by a hook or a component ends the run with a partial log and the
error's message as status.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hctctrl.allocation import AllocationStatus
from hctctrl.allocation.baselines import AnyAllocator, make_allocator
from hctctrl.exceptions import AllocationError, ConfigurationError, SimulationError
from hctctrl.model.system import HCTSystem
from hctctrl.sim.actuators.base import ActuatorBank
from hctctrl.sim.actuators.lag import lag_bank
from hctctrl.sim.actuators.real import apply_thruster_gains, real_bank
from hctctrl.sim.clearance import ClearanceMonitor, clearance_summary
from hctctrl.sim.config import SimConfig
from hctctrl.sim.controller import motion_force_controller
from hctctrl.sim.controller_base import Controller, ControllerFactory, ReplanningController
from hctctrl.sim.disturbance_estimator import DisturbanceEstimator
from hctctrl.sim.environment import MovingContact
from hctctrl.sim.estimator import StateEstimator
from hctctrl.sim.fast_loop import fast_plan, run_fast
from hctctrl.sim.fault_detection import CableMonitor
from hctctrl.sim.frames import PLANAR, TaskFrame
from hctctrl.sim.hooks import DivergenceGuard, HookSchedule, TickHook
from hctctrl.sim.joint_limits import limit_stops
from hctctrl.sim.log import TickLog
from hctctrl.sim.metrics import summarize
from hctctrl.sim.plants.base import Plant
from hctctrl.sim.plants.catenary import CatenaryCables, Rope
from hctctrl.sim.plants.lightweight import LightweightPlant
from hctctrl.sim.posture_replan import PostureReplanner
from hctctrl.sim.sensors.base import Sensor, ticks_between_samples
from hctctrl.sim.sensors.ideal import ideal_sensors
from hctctrl.sim.sensors.navigation import navigation_sensors
from hctctrl.sim.sensors.schedule import SampleSchedule
from hctctrl.sim.supervisor import (
    SupervisedController,
    SupervisorRecorder,
    start_setpoint,
    supervisor_priorities,
)
from hctctrl.sim.task import CircleTask, TaskParams, capable_posture
from hctctrl.sim.truth import Truth, nominal_truth, perturbed_truth, scaled_truth, truth_rng
from hctctrl.sim.verdict import verdict

#: Allocation status -> the small integer stored in the log's ``status`` channel.
STATUS_CODES = {s: i for i, s in enumerate(AllocationStatus)}

#: What samples at one tick (:meth:`Loop.run`): the names the filter fuses, their
#: (sensor, generator) pairs in the same order, and the logged (sensor, generator, lane).
SamplePlan = tuple[tuple[str, ...], tuple[tuple[Sensor, np.random.Generator], ...],
                   tuple[tuple[Sensor, np.random.Generator, np.ndarray], ...]]

PlantFactory = Callable[[HCTSystem, SimConfig, MovingContact, TaskFrame], Plant]
ActuatorFactory = Callable[[HCTSystem, SimConfig], ActuatorBank]
SensorFactory = Callable[[HCTSystem, SimConfig, TaskFrame], Sequence[Sensor]]
TaskFactory = Callable[[np.ndarray, TaskParams, TaskFrame], CircleTask]
PostureFactory = Callable[[HCTSystem, np.ndarray, float, TaskParams, TaskFrame],
                          tuple[np.ndarray, float]]
EstimatorFactory = Callable[[HCTSystem, SimConfig, np.ndarray, float, TaskFrame],
                            StateEstimator]


def configured_plant(system: HCTSystem, config: SimConfig, contact: MovingContact,
                      frame: TaskFrame) -> Plant:
    """The plant ``config.plant`` names (:data:`hctctrl.sim.config.PLANTS`), the default factory.

    ``"lightweight"``: :class:`hctctrl.sim.plants.lightweight.LightweightPlant`;
    ``"mujoco"``: :class:`hctctrl.sim.plants.mujoco.MujocoPlant` (imported here: the
    ``[mujoco]`` extra). ``config.cable_model = "catenary"`` gives the lightweight
    plant's cables the rope's weight (:mod:`hctctrl.sim.plants.catenary`).

    Parameters
    ----------
    system : HCTSystem
        The system.
    config : SimConfig
        The run's configuration.
    contact : MovingContact
        The moving contact (the pad).
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    """
    if config.plant == "mujoco":
        if config.cable_model != "straight":
            raise ConfigurationError(f"cable_model = {config.cable_model!r} is the lightweight "
                                     "plant's; MuJoCo's cables are straight tendons: use "
                                     "cable_model='straight' with plant='mujoco'")
        from hctctrl.sim.plants.mujoco import MujocoPlant


        return MujocoPlant(system, contact, config.current, config.integrator, frame,
                           dt=config.dt / config.substeps)
    if config.cable_model == "catenary" and config.plant == "lightweight" and system.n_c:
        return LightweightPlant(system, contact, config.current, config.integrator, frame,
                                cables=CatenaryCables(system, Rope()))
    return LightweightPlant(system, contact, config.current, config.integrator, frame)


def configured_actuators(system: HCTSystem, config: SimConfig) -> ActuatorBank:
    """The actuators ``config.actuator_model`` names: first-order lags or the real models.

    ``"lag"``: :func:`hctctrl.sim.actuators.lag.lag_bank`; ``"real"``:
    :func:`hctctrl.sim.actuators.real.real_bank` (thrust map, winches with elastic
    cables, joint motors).

    Parameters
    ----------
    system : HCTSystem
        The system.
    config : SimConfig
        The run's configuration.
    """
    if config.actuator_model == "real":
        return real_bank(system, config.winch, config.joint_motor)
    return lag_bank(system, config.actuators)


def default_sensors(system: HCTSystem, config: SimConfig, frame: TaskFrame
                    ) -> Sequence[Sensor]:
    """The default sensors (``config.sensor_model``).

    ``"ideal"``: pose, encoders, force (:func:`hctctrl.sim.sensors.ideal.ideal_sensors`);
    ``"navigation"``: USBL, DVL, IMU, depth, encoders, biased force sensor
    (:func:`hctctrl.sim.sensors.navigation.navigation_sensors`).

    Parameters
    ----------
    system : HCTSystem
        The system.
    config : SimConfig
        The run's configuration.
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    """
    if config.sensor_model == "navigation":
        bias_rng = np.random.default_rng(np.random.SeedSequence(config.seed, spawn_key=(11,)))
        return navigation_sensors(config.navigation, system.n_m, frame, bias_rng)
    return ideal_sensors(config.sensors, system.n_m, frame)


def default_estimator(system: HCTSystem, config: SimConfig, q0: np.ndarray, force: float,
                      frame: TaskFrame) -> StateEstimator:
    """The filter of the sensors (``config.sensor_model``), started at ``q0`` and ``force``.

    ``"navigation"``: :class:`hctctrl.sim.disturbance_estimator.DisturbanceEstimator`
    (lumped disturbance and force-sensor bias states, ``config.disturbance``);
    ``"ideal"``: :class:`hctctrl.sim.estimator.StateEstimator` without a disturbance
    state (``config.estimator``).

    Parameters
    ----------
    system : HCTSystem
        The system.
    config : SimConfig
        The run's configuration.
    q0 : np.ndarray
        Start configuration (n_q,) [m, rad]; None: the system's default.
    force : float
        Desired contact force [N].
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    """
    if config.sensor_model == "navigation":
        return DisturbanceEstimator(system.n_q, config.dt, q0, force, config.disturbance, frame)
    return StateEstimator(system.n_q, config.dt, q0, force, config.estimator, frame)


def disturbance_estimator(system: HCTSystem, config: SimConfig, q0: np.ndarray, force: float,
                          frame: TaskFrame) -> StateEstimator:
    """As :func:`default_estimator`, with the lumped disturbance state for the ideal sensors.

    ``"ideal"``: :class:`hctctrl.sim.estimator.StateEstimator` with ``disturbance=True``
    (``config.estimator``, whose ``sigma_dist`` is the planar honest filter's);
    the controller then feeds the estimated unmodelled load forward.

    Parameters
    ----------
    system : HCTSystem
        The system.
    config : SimConfig
        The run's configuration.
    q0 : np.ndarray
        Start configuration (n_q,) [m, rad]; None: the system's default.
    force : float
        Desired contact force [N].
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    """
    if config.sensor_model == "navigation":
        return default_estimator(system, config, q0, force, frame)
    return StateEstimator(system.n_q, config.dt, q0, force, config.estimator, frame,
                          disturbance=True)


def default_posture(system: HCTSystem, q_start: np.ndarray, force: float, params: TaskParams,
                    frame: TaskFrame) -> tuple[np.ndarray, float]:
    """The default posture search: :func:`hctctrl.sim.task.capable_posture` in ``frame``.

    Parameters
    ----------
    system : HCTSystem
        The system.
    q_start : np.ndarray
        Configuration the task starts from (n_q,) [m, rad].
    force : float
        Desired contact force [N].
    params : TaskParams
        Circle, timing and attitude envelope of the task.
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    """
    return capable_posture(system, q_start, force, params, frame=frame)


#: Largest |q_est| or |f_q| entry [m, rad, N, N m] a request to the allocator may have
#: before a refused allocation counts as the run's divergence, not as a bad request.
RUNAWAY_REQUEST = 1e12


def _runaway_request(q_est: np.ndarray, f_q: np.ndarray, t: float,
                     exc: AllocationError) -> None:
    """Raise :class:`SimulationError` when the allocator refused a runaway request.

    The divergence guard reads the plant; the controller's estimate or its
    request can run away first (to 1e126 on an unstable run), and the
    allocator refuses them. That ends the run as diverged, with its partial
    log, instead of failing the command. A finite, moderate request it
    refused is re-raised by the caller.

    Parameters
    ----------
    q_est : numpy.ndarray
        The estimate given to the allocator [m, rad].
    f_q : numpy.ndarray
        The request given to the allocator [N, N m].
    t : float
        Simulated time [s].
    exc : AllocationError
        The allocator's error.
    """
    big = max(float(np.max(np.abs(q_est))), float(np.max(np.abs(f_q))))
    if not (big <= RUNAWAY_REQUEST):  # NaN and inf too
        raise SimulationError(f"the controller's estimate or request ran away (largest "
                              f"entry {big:.3g}) at t = {t:.3f} s; the allocator refused "
                              "it") from exc

@dataclass(frozen=True)
class Components:
    """The place that selects a run's plant, actuators, sensors, frame, task and posture.

    Each field is a factory called by :func:`build`; pass another one to swap
    the component, e.g. ``build(system, config, Components(plant=my_plant))``.
    :func:`hctctrl.sim.components.spatial_components` selects the spatial frame (the
    task and the posture search follow it) and, when asked, the filter with a
    disturbance state, :func:`disturbance_estimator`.
    """

    plant: PlantFactory = configured_plant
    actuators: ActuatorFactory = configured_actuators
    sensors: SensorFactory = default_sensors
    estimator: EstimatorFactory = default_estimator
    frame: TaskFrame = field(default_factory=lambda: PLANAR)
    task: TaskFactory = CircleTask
    posture: PostureFactory = default_posture
    controller: ControllerFactory = motion_force_controller


@dataclass
class RunResult:
    """Log (arrays, one row per tick), summary metrics and the posture used.

    ``error`` is the :class:`~hctctrl.exceptions.SimulationError` that ended
    the run early (``None`` when it completed); ``constants`` are the log's
    per-run arrays (see :meth:`hctctrl.sim.log.TickLog.add_constant`).
    """

    label: str
    log: dict[str, np.ndarray]
    summary: dict[str, Any]
    record: dict[str, np.ndarray] | None = None
    system: HCTSystem | None = None
    error: SimulationError | None = None
    constants: dict[str, np.ndarray] = field(default_factory=dict)


class Loop:
    """The components of one run, wired; :meth:`run` ticks them.

    Built by :func:`build`; hooks read (and may change) the attributes:
    ``system, config, frame, plant, actuators, sensors, estimator, controller,
    allocator, task, log``, ``sensor_rngs`` (one generator per sensor), ``rng`` (a
    generator for hooks), the posture ``q0`` and, during a tick, ``f_q``
    and ``allocation`` (the controller's last output).

    Parameters
    ----------
    system : HCTSystem
        The system.
    config : SimConfig
        The run's configuration.
    frame : TaskFrame
        The frame of the task (its dimension, axes, force direction s).
    plant : Plant
        The plant.
    actuators : ActuatorBank
        The actuator models, in f_a order.
    sensors : Sequence[Sensor]
        The sensors.
    estimator : StateEstimator
        The state estimator.
    controller : MotionForceController
        The motion-force controller.
    allocator : AnyAllocator
        The allocator.
    task : CircleTask
        The task (the circle and its timing).
    sensor_rngs : Sequence[np.random.Generator]
        One random generator per sensor (seeded).
    q0 : np.ndarray
        Start configuration (n_q,) [m, rad]; None: the system's default.
    alpha0 : float
        alpha_M at the start posture [N].
    label : str
        Name of the run.
    """

    def __init__(self, system: HCTSystem, config: SimConfig, frame: TaskFrame, plant: Plant,
                 actuators: ActuatorBank, sensors: Sequence[Sensor],
                 estimator: StateEstimator,
                 controller: Controller, allocator: AnyAllocator, task: CircleTask,
                 sensor_rngs: Sequence[np.random.Generator], q0: np.ndarray, alpha0: float,
                 label: str) -> None:
        self.system, self.config, self.frame = system, config, frame
        self.plant, self.actuators, self.sensors = plant, actuators, list(sensors)
        self.sensor_rngs = list(sensor_rngs)
        self.rng = np.random.default_rng(config.seed)  # for hooks (faults drawn at random)
        self.estimator, self.controller, self.allocator = estimator, controller, allocator
        self.task, self.q0, self.alpha0, self.label = task, q0, alpha0, label
        self.n_ticks = config.n_ticks()
        self.log = TickLog(self.n_ticks)
        self.log.add_constant("status_names", [s.value for s in AllocationStatus])
        self.guard = DivergenceGuard(config.max_speed, config.max_excursion)
        self.f_q = np.zeros(system.n_q)
        self.allocation: Any = None
        self.truth: Truth = nominal_truth(system)  # build() sets the plant's truth
        #: which loop ran the ticks ("fast": hctctrl.sim.fast_loop, "reference", or "fast, then
        #: reference") and why
        self.loop_path, self.loop_reason = "reference", ""
        #: the controller's own hooks (the posture re-planner, for a controller whose posture
        #: can be re-planned), run before the caller's: their on_start builds and compiles
        #: what they need before a caller's starts
        self.controller_hooks: list[TickHook] = (
            [PostureReplanner(config.replan)] if isinstance(controller, ReplanningController)
            else [])
        if system.n_c and config.load_cells is not None:  # the winches' load cells find a
            self.controller_hooks.append(CableMonitor(config.load_cells))  # cable gone slack
        if isinstance(controller, SupervisedController):  # its mode and set-point logged
            self.controller_hooks.append(SupervisorRecorder(controller))
            planner = self.controller_hooks[0]
            if isinstance(planner, PostureReplanner):  # asked when the posture falls short
                controller.posture_short = functools.partial(planner.request, self)
        if system.n_m:  # the link-hull clearance channels, first; no built-in component reads
            # them during the ticks, so they are written after them (the same samples, at a
            # millisecond a check outside the tick loop); a hook that reads them live puts a
            # ClearanceMonitor(live=True) in its place before the run
            self.controller_hooks.insert(0, ClearanceMonitor(live=False))

    def run(self, hooks: Iterable[TickHook] = (), progress: Callable[[int], Any] | None = None
            ) -> RunResult:
        """Tick until the configured duration or a :class:`SimulationError`.

        Parameters
        ----------
        hooks : iterable of TickHook
            Called in order at the start, at the end of every tick (before the
            divergence guard) and at the end.
        progress : callable, optional
            ``progress(ticks_done)``, called every 1000 ticks (a progress bar).

        Notes
        -----
        The summary's ``real_time_factor`` is the simulated time of the ticks
        done over the wall time of this loop, from before the first tick to
        after the last: every tick's sensors, filter, controller, allocator,
        actuator models, plant steps, log writes, progress call and hooks
        (the divergence guard included). Building the loop (the posture
        search, loading the kernels) and writing the outputs are not in it.
        """
        hooks = [*self.controller_hooks, *hooks, self.guard]
        ch = self._log_channels()
        for h in hooks:
            h.on_start(self)
        ticking = HookSchedule(hooks)  # after on_start: the hooks' next_tick are set
        schedule = self._sample_schedule()
        plan = fast_plan(self, hooks)  # the compiled ticks, or why the reference runs
        wall0 = time.perf_counter()
        self.loop_path, self.loop_reason = "reference", plan if isinstance(plan, str) else ""
        start = 0
        if not isinstance(plan, str):
            run = run_fast(self, ch, plan, progress)
            n_done, error, progress = run.n_done, run.error, run.progress
            if not run.reason:
                self.loop_path = "fast"
            else:  # what the compiled ticks do not handle: the reference loop goes on
                self.loop_reason, start = run.reason, run.resume
                if start:
                    self.loop_path = "fast, then reference"
        if self.loop_path != "fast":
            n_done, error = self._tick(ch, schedule, ticking, progress, start)
        wall = time.perf_counter() - wall0
        for h in hooks:
            h.on_end(self)
        return self._result(hooks, n_done, error, wall)

    def _log_channels(self) -> dict[str, np.ndarray]:
        """The log's per-tick channels, by name (the sensors' own lanes come with the schedule)."""
        log, nq, na, ne = self.log, self.system.n_q, self.system.n_a, len(self.frame.s)
        ch = {name: log.add_channel(name, shape) for name, shape in (
            ("t", ()), ("q", (nq,)), ("qd", (nq,)), ("q_est", (nq,)), ("qd_est", (nq,)),
            ("x_e", (ne,)), ("x_ref", (ne,)), ("force", ()), ("force_est", ()),
            ("f_q_desired", (nq,)), ("f_q_achieved", (nq,)), ("f_a_command", (na,)),
            ("f_a_applied", (na,)), ("alloc_time", ()))}
        ch["status"] = log.add_channel("status", (), np.int8)
        ch["feasible"] = log.add_channel("feasible", (), bool)
        return ch

    def _sample_schedule(self) -> SampleSchedule:
        """Which sensors sample at each tick; a lane in the log for those the filter ignores.

        The sensors due at each tick, tabulated (:mod:`hctctrl.sim.sensors.schedule`): per
        due set, the names and (sensor, generator) pairs the filter fuses (in the sensors'
        order, so the samples are concatenated as before) and the (sensor, generator,
        lane) logged.
        """
        log, est, plant = self.log, self.estimator, self.plant
        fused_s: list[bool] = []
        lanes: list[np.ndarray] = []
        for sensor in self.sensors:
            lane: np.ndarray | None = None
            if not est.knows(sensor.name):  # the estimator does not use it: samples to the log
                # its shape from one sample drawn with a throwaway generator
                shape = np.shape(sensor.measure(plant.state(), np.random.default_rng(0)))
                lane = log.add_channel(f"sensor_{sensor.name}", shape)
                lane[:] = np.nan
            fused_s.append(lane is None)
            lanes.append(lane if lane is not None else np.zeros(0))
        sensors, rngs = self.sensors, self.sensor_rngs

        def sampling(due: tuple[int, ...]) -> SamplePlan | None:
            if not due:
                return None
            fused = tuple(i for i in due if fused_s[i])
            return (tuple(sensors[i].name for i in fused),
                    tuple((sensors[i], rngs[i]) for i in fused),
                    tuple((sensors[i], rngs[i], lanes[i]) for i in due if not fused_s[i]))

        return SampleSchedule([(ticks_between_samples(sensor.rate, self.config.dt), i)
                               for i, sensor in enumerate(self.sensors)], sampling)

    def _tick(self, ch: dict[str, np.ndarray], schedule: SampleSchedule, ticking: HookSchedule,
              progress: Callable[[int], Any] | None, start: int = 0
              ) -> tuple[int, SimulationError | None]:
        """The tick loop from tick ``start``: ``(ticks done, the SimulationError or None)``.

        ``start > 0``: the compiled ticks (:mod:`hctctrl.sim.fast_loop`) did the
        ticks before it and left the components as the reference loop would.
        """
        cfg = self.config
        plant, bank, est, ctrl, task = (self.plant, self.actuators, self.estimator,
                                        self.controller, self.task)
        alloc = self.allocator
        frame = self.frame
        dt, substeps = cfg.dt, cfg.substeps
        # a filter with a lumped disturbance: fed forward by the controller
        dist = est if est.has_disturbance else None
        sub_dt = dt / substeps
        l_t, l_q, l_qd, l_qe, l_qde = ch["t"], ch["q"], ch["qd"], ch["q_est"], ch["qd_est"]
        l_xe, l_xr, l_f, l_fe = ch["x_e"], ch["x_ref"], ch["force"], ch["force_est"]
        l_fqd, l_fqa, l_cmd, l_app = (ch["f_q_desired"], ch["f_q_achieved"], ch["f_a_command"],
                                      ch["f_a_applied"])
        l_time = ch["alloc_time"]
        optimal = AllocationStatus.OPTIMAL
        code_optimal = STATUS_CODES[optimal]
        status, feasible = ch["status"], ch["feasible"]
        n_done = start
        error: SimulationError | None = None
        try:
            for k in range(start, self.n_ticks):
                t = k * dt
                st = plant.state()
                est.predict(ctrl.last_acc)
                plan = schedule.due(k)
                if plan is not None:
                    names, fused, logged = plan
                    if names:
                        est.update(names, np.concatenate([sensor.measure(st, rng)
                                                          for sensor, rng in fused]))
                    for sensor, rng, lane in logged:
                        lane[k] = sensor.measure(st, rng)
                ref = task.reference(t)
                q_est, qd_est, f_est = est.q, est.qd, est.force  # the controller's view
                f_q = ctrl.step(q_est, qd_est, f_est, ref, dt,
                                dist.disturbance if dist is not None else None)
                try:
                    res = alloc.allocate(q_est, f_q)
                except AllocationError as exc:
                    _runaway_request(q_est, f_q, t, exc)
                    raise
                ctrl.observe(res)
                if dist is not None and ctrl.refreshed:
                    dist.set_contact_gain(ctrl.contact_gain)
                self.f_q, self.allocation = f_q, res
                l_t[k] = t
                l_q[k] = st.q
                l_qd[k] = st.qd
                l_qe[k] = q_est
                l_qde[k] = qd_est
                l_xe[k] = st.x_e
                l_xr[k] = ref[0]
                l_f[k] = frame.along_s(st.contact)
                l_fe[k] = f_est
                l_fqd[k] = f_q
                l_fqa[k] = res.achieved
                l_cmd[k] = res.f_a
                l_app[k] = bank.applied
                code = res.status
                status[k] = code_optimal if code is optimal else STATUS_CODES[code]
                feasible[k] = res.feasible
                l_time[k] = res.solve_time
                n_done = k + 1
                if substeps == 1:
                    plant.step(bank.step(res.f_a, sub_dt, st), sub_dt)
                else:
                    for i in range(substeps):
                        if i:
                            st = plant.state()
                        plant.step(bank.step(res.f_a, sub_dt, st), sub_dt)
                if progress is not None and k % 1000 == 999:
                    progress(1000)
                if k >= ticking.wake:
                    ticking.plan(k)
                for h in ticking.current:
                    h.on_tick(self, k, t)
        except SimulationError as exc:
            error = exc
        return n_done, error

    def _result(self, hooks: Sequence[TickHook], n_done: int, error: SimulationError | None,
                wall: float) -> RunResult:
        """The run's result: the log trimmed to the ticks done, the summary, the fault reports."""
        cfg, sys_, log = self.config, self.system, self.log
        for h in hooks:
            if isinstance(h, ClearanceMonitor):  # the samples not written during the ticks
                h.fill(self, n_done)
        data = log.trim(n_done)
        reason = str(error) if error is not None else ""
        summary = summarize(sys_, data, cfg, wall, n_done, reason, self.alpha0, self.frame)
        found = verdict(data, summary, cfg.contact.force, cfg.settle_time(), self.frame)
        summary["verdict"] = found.pop("verdict")
        summary["verdict_reason"] = found.pop("reason")
        summary["verdict_detail"] = found
        summary["posture"] = self.q0.tolist()
        summary["joint_limits"] = limit_stops(sys_, data["t"], data["q"],
                                              np.arange(sys_.n_q)[self.frame.joints])
        summary["clearance"] = clearance_summary(data)
        summary["plant"] = getattr(self.plant, "name", type(self.plant).__name__)
        summary["loop"] = {"path": self.loop_path, "reason": self.loop_reason}
        summary["truth"] = self.truth.summary()
        faults = [dict(r) for h in hooks for r in getattr(h, "reports", [])]
        found = {d["actuator"]: d for h in hooks for d in getattr(h, "detections", [])}
        for r in faults:  # what the loop's own detection found (a fault nobody reported)
            d = found.get(r["actuator"])
            r["detected_at_s"] = d["detected_at_s"] if d is not None else None
            r["detection_delay_s"] = (d["detected_at_s"] - r["broken_at_s"]
                                      if d is not None else None)
            if d is not None and (r["told_at_s"] is None or d["detected_at_s"] < r["told_at_s"]):
                r.update({k: v for k, v in d.items() if k not in ("actuator", "reading_N")})
                r["told"], r["told_at_s"], r["told_by"] = True, d["detected_at_s"], d["by"]
        summary["detections"] = [dict(d) for d in found.values()]
        for r in faults:  # the force delivered after each fault, from the log
            after = data["t"] >= r["broken_at_s"]
            f = data["force"][after]
            r["force_delivered_mean_N"] = float(np.mean(f)) if f.size else None
            r["force_rms_error_after_N"] = (float(np.sqrt(np.mean(
                (f - r["force_setpoint_after_N"]) ** 2))) if f.size else None)
        sp = data.get("force_setpoint")
        for r in faults:  # against the set-point the supervisor held, tick by tick
            after = data["t"] >= r["broken_at_s"]
            r["force_rms_error_vs_setpoint_after_N"] = (
                float(np.sqrt(np.mean((data["force"][after] - sp[after]) ** 2)))
                if sp is not None and after.any() else None)
            r["force_setpoint_end_N"] = float(sp[-1]) if sp is not None and len(sp) else None
        summary["faults"] = faults
        ctrl = self.controller
        if isinstance(ctrl, SupervisedController):
            summary["supervisor"] = ctrl.summary()
            retreat = next((tr for tr in ctrl.transitions if tr["to"] == "retreat"), None)
            if retreat is not None:
                summary["verdict_reason"] += (f"; the supervisor gave up contact at "
                                              f"{retreat['t_s']:.3g} s: {retreat['reason']}")
                back = [tr["t_s"] for tr in ctrl.transitions if tr["from"] == "retreat"]
                if back:  # the rule to leave a retreat held (hctctrl.sim.supervisor)
                    summary["verdict_reason"] += (
                        "; contact resumed at " + ", ".join(f"{b:.3g} s" for b in back)
                        + f", mode at the end {ctrl.mode}")
            elif ctrl.transitions:
                summary["verdict_reason"] += (f"; the supervisor held the set-point at "
                                              f"{float(ctrl.state[0]['setpoint']):.4g} N at "
                                              "the end")
        summary["posture_replans"] = [r.summary() for h in hooks
                                      for r in getattr(h, "plans", [])]
        # "sensors" is the configured model; "sensor_set" the sensors this run really had
        # (the spatial components add a DVL and a gyro to the "ideal" pose sensors)
        summary["models"] = {"actuators": cfg.actuator_model, "sensors": cfg.sensor_model,
                             "sensor_set": [s.name for s in self.sensors],
                             "integrator": cfg.integrator, "cables": cfg.cable_model}
        ropes = getattr(self.plant, "cables", None)
        if isinstance(ropes, CatenaryCables):  # evaluations below the least tension (braked)
            summary["models"]["cables_braked"] = dict(zip(
                [c.name for c in sys_.description.cables], ropes.held_above))
        record = next((h.record for h in hooks if isinstance(h, ProblemRecorder)), None)
        return RunResult(self.label, data, summary, record, sys_, error, dict(log.constants))


class ProblemRecorder:
    """Tick hook that keeps every allocation problem: estimated q, f_q and J_a^T(q).

    After the run, :attr:`record` holds ``q`` (n, n_q), ``f_q`` (n, n_q),
    ``J_aT`` (n, n_q, n_a), ``lower`` and ``upper`` (n_a,) (the ``--record``
    file of ``hctctrl simulate``, read by ``benchmarks/solvers.py``).
    """

    def __init__(self) -> None:
        self.record: dict[str, np.ndarray] = {}
        self._n = 0

    def on_start(self, loop: Loop) -> None:
        """Allocate the arrays.

        Parameters
        ----------
        loop : Loop
            The running loop.
        """
        n, nq, na = loop.n_ticks, loop.system.n_q, loop.system.n_a
        self.record = {"q": np.zeros((n, nq)), "f_q": np.zeros((n, nq)),
                       "J_aT": np.zeros((n, nq, na))}
        self._n = 0

    def on_tick(self, loop: Loop, k: int, t: float) -> None:
        """Store tick ``k``'s problem (the estimate is unchanged by the plant step).

        Parameters
        ----------
        loop : Loop
            The running loop.
        k : int
            Tick index (0 at the first control tick).
        t : float
            Simulated time [s].
        """
        q = loop.estimator.q
        self.record["q"][k] = q
        self.record["f_q"][k] = loop.f_q
        self.record["J_aT"][k] = loop.allocator.actuation_matrix(q)
        self._n = k + 1

    def on_end(self, loop: Loop) -> None:
        """Trim to the ticks done; add the bounds.

        Parameters
        ----------
        loop : Loop
            The running loop.
        """
        self.record = {key: val[: self._n] for key, val in self.record.items()}
        lo, hi = loop.system.actuator_bounds()
        self.record["lower"], self.record["upper"] = np.array(lo), np.array(hi)


def build(system: HCTSystem, config: SimConfig, components: Components | None = None,
          label: str = "run") -> Loop:
    """Choose the posture and build every component of a run (nothing is ticked yet).

    Parameters
    ----------
    system : HCTSystem
        The controller's (nominal) model; also the default plant's.
    config : SimConfig
        The run's configuration.
    components : Components, optional
        Factories of the plant, actuators, sensors, filter, controller and the
        frame (default: :class:`Components`).
    label : str
        Name of the run (``hct``, ``cable_free``, ...).
    """
    comp = components if components is not None else Components()
    cfg, frame = config, comp.frame
    truth = (perturbed_truth(system, cfg.dispersion, truth_rng(cfg.seed))
             if cfg.truth == "perturbed" else nominal_truth(system))
    truth = scaled_truth(truth, cfg.perturb)  # a specific plant error on top (or none)
    force = cfg.contact.force
    q_default = system.default_configuration().copy()
    q0, alpha0 = comp.posture(system, q_default, force, cfg.task, frame)
    # with the supervisor, the least-squares priorities are its: attitude, depth, joints,
    # position (the allocator's own ones otherwise)
    prio = ({"priority": supervisor_priorities(system, frame, cfg.supervisor)}
            if cfg.supervisor is not None and cfg.allocator == "qp" else {})
    alloc = make_allocator(cfg.allocator, system, cfg.solver, **prio)
    # the force the run starts at: the task's, or what the supervisor's first estimate
    # grants when the task's does not fit; then the posture is the one searched for the
    # granted force, and the pad is pressed to it (below)
    start = None
    if cfg.supervisor is not None and cfg.supervisor.start_granted:
        start = start_setpoint(system, q0, alloc.available, frame.s, force, cfg.supervisor)
        if start[0] < force:
            q0, alpha0 = comp.posture(system, q_default, start[0], cfg.task, frame)
            again = start_setpoint(system, q0, alloc.available, frame.s, force, cfg.supervisor)
            start = again if again[0] < start[0] else start
    f0 = force if start is None else start[0]
    task = comp.task(system.end_effector_position(q0), cfg.task, frame)
    contact = MovingContact(cfg.contact, task.z_ref, frame)
    # the pad's face is where the task force presses it (F_d / k above the tip's
    # reference); a run that starts at a lower force starts with the tip (F_d - f0) / k
    # further from the face along -s: the vehicle's start moved by that much
    q_plant = np.array(q0, dtype=float)
    if f0 < force:
        q_plant[frame.position] -= np.asarray(frame.s, dtype=float) * (
            (force - f0) / cfg.contact.stiffness)
    f_static = (system.bias(q_plant)
                + system.end_effector_jacobian(q_plant).T @ frame.force_vector(f0))
    # the plant and the actuators are the truth's; the controller, the allocator and
    # the filter keep the nominal system
    true_sys = truth.system
    bank = comp.actuators(true_sys, cfg)
    if truth.kind != "nominal" or np.any(truth.thruster_gain != 1.0):
        apply_thruster_gains(bank, true_sys, truth.thruster_gain)
    bank.reset(alloc.allocate(q_plant, f_static).f_a)  # start holding the start force
    plant = comp.plant(true_sys, cfg, contact, frame)
    if truth.current.varies and hasattr(plant, "current_schedule"):
        plant.current_schedule = truth.current.at  # both plants take the true current
    plant.reset(q_plant)
    sensors = list(comp.sensors(system, cfg, frame))
    # one generator per sensor: adding a sensor leaves the others' noise unchanged
    rngs = [np.random.default_rng(c) for c in np.random.SeedSequence(cfg.seed).spawn(len(sensors))]
    st = plant.state()
    est = comp.estimator(system, cfg, q_plant, f0, frame)
    est.initialise({s.name: s.measure(st, r) for s, r in zip(sensors, rngs)
                    if s.name in est.initial_names})
    ctrl = comp.controller(system, cfg, alloc, q0, f0, frame)
    if cfg.supervisor is not None and isinstance(ctrl, ReplanningController):
        ctrl = SupervisedController(ctrl, system, alloc, frame, force, cfg.supervisor, cfg.dt,
                                    start=start)
    loop = Loop(system, cfg, frame, plant, bank, sensors, est, ctrl, alloc, task, rngs, q0,
                alpha0, label)
    loop.truth = truth
    return loop
