"""Run the closed loop: plant, sensors, Kalman filter, controller, allocator.

One tick (control period ``dt``, 1 ms by default)::

    observe the plant -> sensors (pose at 50 Hz, encoders + force at 250 Hz)
    -> Kalman filter (predict every tick, update when a sensor sample arrives)
    -> controller f_q -> Allocator -> actuators -> plant step

The run stops with a clear message and a partial log on divergence (non-finite
state, runaway velocity or position). Metrics are computed after a settling
time (``settle``, default: hold + ramp + 1 s).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hctctrl.allocation import AllocationStatus, Allocator
from hctctrl.capability import capability_along_path
from hctctrl.model.system import HCTSystem
from sim.actuators import ActuatorParams, Actuators
from sim.controller import ControllerParams, MotionForceController
from sim.environment import ContactParams, CurrentParams, MovingContact
from sim.estimator import EstimatorParams, StateEstimator
from sim.plant import Plant
from sim.sensors import SensorParams, Sensors
from sim.task import CircleTask, TaskParams, capable_posture

STATUS_CODES = {s: i for i, s in enumerate(AllocationStatus)}


@dataclass(frozen=True)
class SimConfig:
    """Everything a run needs besides the system (SI units)."""

    duration: float | None = None  # [s]; default: hold + ramp + one lap + 2 s
    dt: float = 1e-3  # control period [s]
    substeps: int = 1  # plant steps per control tick
    integrator: str = "semi_implicit_euler"
    seed: int = 0
    solver: str | None = None
    settle: float | None = None  # [s]; default hold + ramp + 1
    task: TaskParams = field(default_factory=TaskParams)
    contact: ContactParams = field(default_factory=ContactParams)
    actuators: ActuatorParams = field(default_factory=ActuatorParams)
    sensors: SensorParams = field(default_factory=SensorParams)
    estimator: EstimatorParams = field(default_factory=EstimatorParams)
    controller: ControllerParams = field(default_factory=ControllerParams)
    current: CurrentParams = field(default_factory=CurrentParams)
    max_speed: float = 20.0  # [m/s or rad/s] above this the run is declared diverged
    max_excursion: float = 30.0  # [m] from the start

    def total_time(self) -> float:
        """Simulated duration [s]."""
        if self.duration is not None:
            return float(self.duration)
        t = self.task
        return t.t_hold + t.t_ramp + t.period + t.t_ramp * 0.5 + 2.0

    def settle_time(self) -> float:
        """Start of the metrics window [s]."""
        return self.settle if self.settle is not None else self.task.t_hold + self.task.t_ramp + 1


@dataclass
class RunResult:
    """Log (arrays, one row per tick), summary metrics and the posture used."""

    label: str
    log: dict[str, np.ndarray]
    summary: dict[str, Any]
    record: dict[str, np.ndarray] | None = None
    system: HCTSystem | None = None


def _status_of(res: Any) -> int:
    return STATUS_CODES[res.status]


def run(system: HCTSystem, config: SimConfig, label: str = "run", progress: Any = None,
        record: bool = False) -> RunResult:
    """Simulate the circular force task on ``system`` (planar) and return the log and metrics.

    ``progress`` is an optional callable ``progress(ticks_done)`` for a progress bar.
    """
    cfg = config
    dt = cfg.dt
    n_ticks = int(round(cfg.total_time() / dt))
    rng = np.random.default_rng(cfg.seed)
    force = cfg.contact.force
    q_start = system.default_configuration().copy()
    q0, alpha0 = capable_posture(system, q_start, force, cfg.task)
    start = system.end_effector_position(q0)
    task = CircleTask(start, cfg.task)
    contact = MovingContact(cfg.contact, task.z_ref)
    alloc = Allocator(system, cfg.solver)
    f_static = system.bias(q0) + system.end_effector_jacobian(q0).T @ np.array([0.0, -force])
    f_a0 = alloc.allocate(q0, f_static).f_a  # start holding the task force
    act = Actuators(system, cfg.actuators, f_a0)
    plant = Plant(system, q0, act, contact, cfg.current, cfg.integrator)
    sensors = Sensors(cfg.sensors, n_ticks, system.n_m, rng)
    est = StateEstimator(system.n_q, dt, q0 + np.r_[sensors.pose_noise[0], np.zeros(system.n_m)],
                         force, cfg.estimator, cfg.sensors)
    ctrl = MotionForceController(system, alloc, q0, force, cfg.controller)
    pose_every = max(1, int(round(1.0 / (cfg.sensors.pose_rate * dt))))
    fast_every = max(1, int(round(1.0 / (cfg.sensors.fast_rate * dt))))
    nq, na = system.n_q, system.n_a
    log: dict[str, np.ndarray] = {
        "t": np.zeros(n_ticks), "q": np.zeros((n_ticks, nq)), "qd": np.zeros((n_ticks, nq)),
        "q_est": np.zeros((n_ticks, nq)), "qd_est": np.zeros((n_ticks, nq)),
        "x_e": np.zeros((n_ticks, 2)), "x_ref": np.zeros((n_ticks, 2)),
        "force": np.zeros(n_ticks), "force_est": np.zeros(n_ticks),
        "f_q_desired": np.zeros((n_ticks, nq)), "f_q_achieved": np.zeros((n_ticks, nq)),
        "f_a_command": np.zeros((n_ticks, na)), "f_a_applied": np.zeros((n_ticks, na)),
        "status": np.zeros(n_ticks, dtype=np.int8), "feasible": np.zeros(n_ticks, dtype=bool),
        "alloc_time": np.zeros(n_ticks),
    }
    rec: dict[str, np.ndarray] | None = None
    if record:
        rec = {"q": np.zeros((n_ticks, nq)), "f_q": np.zeros((n_ticks, nq)),
               "J_aT": np.zeros((n_ticks, nq, na))}
    lo, hi = system.actuator_bounds()
    q_origin = (float(q0[0]), float(q0[1]))
    max_speed2, max_exc2 = cfg.max_speed**2, cfg.max_excursion**2
    reason = ""
    k = 0
    wall0 = time.perf_counter()
    sub_dt = dt / cfg.substeps
    for k in range(n_ticks):
        t = k * dt
        x_e, f_true = plant.observe()
        # sensors and estimation
        est.predict(ctrl.last_acc)
        if k % pose_every == 0:
            est.update_pose(sensors.pose(k, plant.q))
        if k % fast_every == 0:
            est.update_fast(sensors.encoders(k, plant.q), sensors.force(k, f_true))
        ref = task.reference(t)
        f_q, res = ctrl.step(est.q, est.qd, est.force, ref, dt)
        # log the tick
        log["t"][k] = t
        log["q"][k] = plant.q
        log["qd"][k] = plant.qd
        log["q_est"][k] = est.q
        log["qd_est"][k] = est.qd
        log["x_e"][k] = x_e
        log["x_ref"][k] = ref[0]
        log["force"][k] = f_true
        log["force_est"][k] = est.force
        log["f_q_desired"][k] = f_q
        log["f_q_achieved"][k] = res.achieved
        log["f_a_command"][k] = res.f_a
        log["f_a_applied"][k] = plant.f_applied
        log["status"][k] = _status_of(res)
        log["feasible"][k] = res.feasible
        log["alloc_time"][k] = res.solve_time
        if rec is not None:
            rec["q"][k] = est.q
            rec["f_q"][k] = f_q
            rec["J_aT"][k] = alloc.actuation_matrix(est.q)
        for _ in range(cfg.substeps):
            plant.step(res.f_a, sub_dt)
        if progress is not None and k % 1000 == 999:
            progress(1000)
        speed2 = float(plant.qd @ plant.qd)
        dx, dz = float(plant.q[0]) - q_origin[0], float(plant.q[1]) - q_origin[1]
        if not math.isfinite(speed2 + dx + float(plant.q @ plant.q)):
            reason = f"non-finite state at t = {plant.t:.3f} s"
        elif speed2 > max_speed2:
            reason = f"runaway velocity |qd| = {math.sqrt(speed2):.1f} at t = {plant.t:.3f} s"
        elif dx * dx + dz * dz > max_exc2:
            reason = f"runaway position (moved {math.hypot(dx, dz):.1f} m) at t = {plant.t:.3f} s"
        if reason:
            break
    wall = time.perf_counter() - wall0
    n_done = k + 1
    if reason:
        log = {key: val[:n_done] for key, val in log.items()}
        if rec is not None:
            rec = {key: val[:n_done] for key, val in rec.items()}
    summary = summarize(system, log, cfg, wall, n_done, reason, alpha0, lo, hi)
    summary["posture"] = q0.tolist()
    if rec is not None:
        rec["lower"] = np.array(lo)
        rec["upper"] = np.array(hi)
    return RunResult(label, log, summary, rec, system)


def summarize(system: HCTSystem, log: dict[str, np.ndarray], cfg: SimConfig, wall: float,
              n_done: int, reason: str, alpha0: float, lo: np.ndarray, hi: np.ndarray
              ) -> dict[str, Any]:
    """Metrics of a run (see the README for their definitions)."""
    t = log["t"]
    after = t >= cfg.settle_time()
    force_err = log["force"] - cfg.contact.force
    pos_err = np.linalg.norm(log["x_e"] - log["x_ref"], axis=1)
    cmd = log["f_a_command"]
    span = np.maximum(hi - lo, 1e-12)
    at_bound = (cmd - lo <= 1e-6 * span) | (hi - cmd <= 1e-6 * span)
    at_bound[:, (hi - lo) <= 0] = False
    sample = np.linspace(0, n_done - 1, min(120, n_done)).astype(int)
    cap = capability_along_path(system, log["q"][sample], [0.0, -1.0], explain=False)

    def rms(x: np.ndarray) -> float:
        return float(np.sqrt(np.mean(x * x))) if x.size else float("nan")

    simulated = n_done * cfg.dt
    return {
        "status": "diverged: " + reason if reason else "completed",
        "simulated_time_s": simulated,
        "settling_time_s": cfg.settle_time(),
        "force_rms_error_N": rms(force_err[after]),
        "position_rms_error_m": rms(pos_err[after]),
        "max_force_error_N": float(np.max(np.abs(force_err[after]))) if after.any() else math.nan,
        "max_position_error_m": float(np.max(pos_err[after])) if after.any() else math.nan,
        "infeasible_ticks": int(np.sum(~log["feasible"])),
        "saturated_ticks": int(np.sum(at_bound.any(axis=1))),
        "ticks": int(n_done),
        "real_time_factor": simulated / wall if wall > 0 else math.inf,
        "allocation_median_us": float(np.median(log["alloc_time"]) * 1e6),
        "allocation_p99_us": float(np.percentile(log["alloc_time"], 99) * 1e6),
        "alpha_max_start_N": alpha0,
        "alpha_max_min_along_path_N": float(np.nanmin(cap.alpha_max))
        if np.isfinite(cap.alpha_max).any() else math.nan,
        "capability_t": t[sample].tolist(),
        "capability_alpha_max_N": [float(v) for v in cap.alpha_max],
        "capability_alpha_min_N": [float(v) for v in cap.alpha_min],
    }


def _json_safe(obj: Any) -> Any:
    """NaN and inf become null (strict JSON); numpy scalars become floats."""
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(float(obj)) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def write_outputs(out: Path, results: list[RunResult], config: SimConfig, figures: bool,
                  record_path: str | None) -> list[Path]:
    """summary.json, one log per run (npz), figures, and the optional record file."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    summary: dict[str, Any] = {
        r.label: {k: v for k, v in r.summary.items() if not k.startswith("capability_")}
        for r in results
    }
    summary["config"] = asdict(config)
    p = out / "summary.json"
    p.write_text(json.dumps(_json_safe(summary), indent=2), encoding="utf-8")
    written.append(p)
    for r in results:
        p = out / f"log_{r.label}.npz"
        np.savez_compressed(p, **r.log)  # type: ignore[arg-type]
        written.append(p)
    if record_path:
        data: dict[str, np.ndarray] = {}
        for r in results:
            if r.record is not None:
                data.update({f"{r.label}_{k}": v for k, v in r.record.items()})
                data[f"{r.label}_feasible"] = r.log["feasible"]
        p = Path(record_path)
        np.savez_compressed(p, **data)  # type: ignore[arg-type]
        written.append(p)
    if figures:
        from sim.figures import make_figures

        written += make_figures(out, results, config)
    return written
