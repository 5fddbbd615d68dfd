"""Shared fixtures; tests needing an optional dependency skip when it is missing.

Hypothesis: locally every run draws new examples (and replays the failures it
has stored in ``.hypothesis/``); under CI (``CI`` set, as in ``.ci/run``) the
``ci`` profile derandomises the draws, so a CI verdict is reproducible. A
failure found locally is a bug to fix, not a reason to change the profile.
"""

from __future__ import annotations

import os
import signal
import threading

import numpy as np
import pytest
from hypothesis import settings

from hctctrl import models

settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    settings.load_profile("ci")


def pytest_cmdline_main(config: pytest.Config) -> None:
    """Two worker processes by default when pytest-xdist (the ``test`` extra) is installed.

    ``-n N`` chooses N (``-n 0``: one process), ``-p no:xdist`` switches it off; where
    xdist is missing the suite runs in one process as before. ``--dist worksteal``: each
    worker starts on its own half of the tests in file order (a module's fixtures are
    built once) and takes tests from the other's end when it runs dry.
    """
    if (os.environ.get("PYTEST_XDIST_WORKER") or not config.pluginmanager.hasplugin("xdist")
            or config.option.numprocesses is not None or config.getoption("usepdb")
            or config.getoption("collectonly")):
        return
    config.option.numprocesses = 2
    if config.option.dist == "no":
        config.option.dist = "worksteal"


pytest_cmdline_main = pytest.hookimpl(tryfirst=True)(pytest_cmdline_main)


def _share_numba_compiles_between_workers() -> None:
    """Under pytest-xdist, one worker compiles a cached numba kernel while the other waits.

    On a cold cache both workers otherwise compile the same kernels at once (the
    allocator's tick: about 40 s of CPU each) and the second throws its work away.
    A kernel with ``cache=True`` is compiled under a file lock of its own, shared by
    the workers of the run; the worker that waited then loads it from numba's disk
    cache. Nested compiles take their own kernel's lock; a kernel this process is
    already compiling (another thread, a recursion) is not locked again, and a lock
    not had within two minutes is given up (the worker compiles, as without it).
    """
    import fcntl
    import tempfile
    import threading
    import time
    from pathlib import Path

    from numba.core import dispatcher

    folder = Path(tempfile.gettempdir()) / f"hctctrl-numba-{os.environ['PYTEST_XDIST_TESTRUNUID']}"
    folder.mkdir(exist_ok=True)
    held: set[str] = set()
    guard = threading.Lock()
    original = dispatcher.Dispatcher.compile

    def compile(self, sig):  # type: ignore[no-untyped-def]
        func = self.py_func
        name = f"{func.__module__}.{func.__qualname__}"
        with guard:
            skip = type(self._cache).__name__ == "NullCache" or name in held
            if not skip:
                held.add(name)
        if skip:
            return original(self, sig)
        try:
            with open(folder / f"{name.replace('<', '_').replace('>', '_')}.lock", "w") as f:
                deadline = time.monotonic() + 120.0
                while True:
                    try:
                        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
                        break
                    except BlockingIOError:
                        if time.monotonic() > deadline:
                            break
                        time.sleep(0.2)
                return original(self, sig)  # the lock goes with the file's closing
        finally:
            with guard:
                held.discard(name)

    dispatcher.Dispatcher.compile = compile


if os.environ.get("PYTEST_XDIST_TESTRUNUID") and os.name == "posix":
    _share_numba_compiles_between_workers()


@pytest.fixture(autouse=True)
def _ctrl_c_is_delivered():
    """SIGINT raises KeyboardInterrupt in every test, also when pytest started with it ignored.

    A background job or ``nohup`` starts pytest with SIGINT ignored, and so does
    an xdist worker; the tests that press Ctrl-C (``signal.raise_signal``) would
    then see nothing happen. The handler is put back after the test.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20151001)


@pytest.fixture(scope="session")
def paper():
    return models.paper_planar(cables=True)


@pytest.fixture(scope="session")
def paper_free():
    return models.paper_planar(cables=False)


@pytest.fixture(scope="session")
def spatial():
    return models.spatial_example()


# --- the slow step -------------------------------------------------------------------------
# Tests that each take seconds (whole command-line runs in a subprocess, compiles, long closed
# loops) carry the ``slow`` marker; ``python -m pytest`` (pyproject addopts: -m "not slow") runs
# the rest, ``python -m pytest -m slow`` these, and the README's test command (CI) runs both.
# They are listed here, by file and test name (any parametrisation), rather than decorated, so
# that the list of what the fast step leaves out is read in one place.
SLOW_TESTS: dict[str, tuple[str, ...]] = {
    "tests/allocation/test_compiled_tick.py": (
        "test_feasible_requests_through_allocate_equal_daqp",
        "test_infeasible_requests_get_the_general_paths_answer",
    ),
    "tests/allocation/test_dualnewton.py": (
        "test_iteration_counts_are_bounded",
        "test_least_squares_qp_matches_daqp",
        "test_ten_thousand_feasible_requests_match_daqp",
        "test_two_thousand_infeasible_requests_agree_with_an_lp",
    ),
    "tests/bench_scripts/test_benchmarks.py": (
        "test_allocation_benchmark_runs",
        "test_closed_loop_benchmark_runs",
        "test_design_study_benchmark_runs",
        "test_solver_benchmark_on_a_tiny_problem_set",
        "test_spatial_disturbance_benchmark_runs",
    ),
    "tests/bench_scripts/test_methods.py": (
        "test_methods_benchmark_on_tiny_sets",
    ),
    "tests/bench_scripts/test_mujoco_plant_benchmark.py": (
        "test_real_time_part_prints_both_plants",
    ),
    "tests/bench_scripts/test_report.py": (
        "test_report_quick_regenerates_pages_and_index",
    ),
    "tests/bench_scripts/test_serve_latency_benchmark.py": (
        "test_serve_latency_benchmark_runs",
    ),
    "tests/bench_scripts/test_workspace_benchmark.py": (
        "test_workspace_benchmark_runs_quick",
    ),
    "tests/capability/test_capability_batch.py": (
        "test_batch_refuses_bad_input",
    ),
    "tests/capability/test_paths_paper.py": (
        "test_arm_down_search_finds_the_preset",
    ),
    "tests/cli/test_capability_cmd.py": (
        "test_paper_preset_writes_figure_csv_and_the_three_numbers",
        "test_spatial_model_runs_both_paths",
    ),
    "tests/cli/test_cli.py": (
        "test_model_from_file",
    ),
    "tests/cli/test_consistency.py": (
        "test_campaign_takes_force_and_records_it",
        "test_each_progress_bar_counts_its_own_unit",
    ),
    "tests/cli/test_first_run.py": (
        "test_the_cache_check_agrees_with_numba",
    ),
    "tests/cli/test_import_chain.py": (
        "test_chain_model_capability_simulate",
        "test_imported_urdf_is_the_builtin_system",
        "test_public_bluerov2_heavy_xacro_chain",
    ),
    "tests/cli/test_design_cmd.py": (
        "test_the_closed_loop_check_picks_best_toml_by_the_executed_path",
    ),
    "tests/cli/test_interrupt.py": (
        "test_ctrl_c_during_simulate_keeps_the_previous_set_readable",
    ),
    "tests/cli/test_resume.py": (
        "test_a_journal_cut_mid_line_is_read_up_to_its_last_whole_run",
        "test_interrupted_campaign_keeps_its_runs_and_resumes_to_the_same_rows",
    ),
    "tests/cli/test_simulate_cli.py": (
        "test_short_run_says_how_to_get_metrics_and_settle_gives_them",
    ),
    "tests/cli/test_simulate_mujoco.py": (
        "test_video_mp4_is_written_and_readable",
    ),
    "tests/cli/test_staged_outputs.py": (
        "test_interrupted_campaign_leaves_the_previous_set",
    ),
    "tests/deploy/test_codegen_matches.py": (
        "test_matches_python_on_feasible_and_infeasible_requests",
        "test_matches_python_with_faults",
    ),
    "tests/deploy/test_serve_messages.py": (
        "test_bytes_equal_rosbags_and_the_generic_serializer",
    ),
    "tests/deploy/test_serve_node.py": (
        "test_cmd_wrench_of_a_vehicle_without_arm",
        "test_faults_errors_and_a_clean_stop",
        "test_ten_thousand_requests_at_1_khz_answered_as_allocate_does",
    ),
    "tests/examples/test_examples.py": (
        "test_closed_loop",
        "test_user_controller",
    ),
    "tests/model/test_collision.py": (
        "test_segment_distance_matches_sampling",
    ),
    "tests/model/test_dynamics.py": (
        "test_evaluator_record_gives_the_named_tuples_numbers",
        "test_undamped_unforced_neutral_system_conserves_energy",
    ),
    "tests/model/test_spatial_dynamics.py": (
        "test_energy_conserved_rk4_10s_at_1ms",
    ),
    "tests/model/test_work_class.py": (
        "test_allocation_is_the_general_qp_optimum",
    ),
    "tests/sim/test_campaign.py": (
        "test_campaign_cli_writes_its_files",
        "test_campaign_rows_and_statistics",
    ),
    "tests/sim/test_executed_capability.py": (
        "test_truth_dynamic_uses_the_executed_velocity",
    ),
    "tests/sim/test_fault_detection.py": (
        "test_the_monitor_beats_a_slow_report_and_the_report_keeps_its_source",
    ),
    "tests/sim/test_faults.py": (
        "test_a_fault_during_a_replan_move_cancels_it_and_holds_its_own_posture",
        "test_broken_cable_delivers_nothing_and_the_allocator_is_told",
    ),
    "tests/sim/test_honest_loop.py": (
        "test_honest_run_holds_the_task",
    ),
    "tests/sim/test_integrator_energy.py": (
        "test_default_integrator_keeps_energy_within_a_tenth_of_a_percent",
    ),
    "tests/sim/test_joint_limits_in_runs.py": (
        "test_a_run_whose_arm_would_pass_a_limit_stops_there_and_says_so",
    ),
    "tests/sim/test_kalman.py": (
        "test_loop_estimates_are_filterpys_to_rounding",
    ),
    "tests/sim/test_loop_speed.py": (
        "test_sample_table_equals_modulo_per_sensor",
        "test_sleeping_replanner_gives_the_same_log",
    ),
    "tests/sim/test_robust_control.py": (
        "test_infeasible_ticks_hold_the_integral_and_predict_the_achieved_acceleration",
    ),
    "tests/sim/test_sim.py": (
        "test_cli_simulate_writes_summary_and_figures",
        "test_no_kernel_compiles_inside_the_timed_loop",
    ),
    "tests/sim/test_spatial_disturbance.py": (
        "test_constant_unmodelled_load_is_estimated_and_compensated",
        "test_load_is_learnt_with_each_sensor_set_and_observer_inertia",
        "test_no_load_no_disturbance",
        "test_rigid_observer_inertia_holds_a_plant_without_added_mass",
    ),
    "tests/sim/test_spatial_loop.py": (
        "test_cli_simulate_spatial",
        "test_short_spatial_run_hct_against_thrusters_only",
        "test_short_work_class_run_completes",
    ),
    "tests/sim/test_spatial_velocity.py": (
        "test_rigid_observer_inertia_feeds_m_rb_forward",
    ),
    "tests/sim/test_user_controller.py": (
        "test_user_controller_runs_with_the_same_log_channels",
    ),
    "tests/sim/test_verdict.py": (
        "test_real_runs_at_300_N",
    ),
    "tests/studies/test_engine.py": (
        "test_a_local_cluster_runs_without_the_dashboards_diagnostics",
        "test_map_accounts_the_cpu_of_each_process",
        "test_worker_processes_keep_glibcs_dynamic_mmap_threshold",
    ),
    "tests/test_packaging.py": (
        "test_wheel_holds_the_simulator",
    ),
}


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark the tests of :data:`SLOW_TESTS` ``slow``; a listed name that is gone is an error."""
    found: set[tuple[str, str]] = set()
    files: set[str] = set()
    for item in items:
        path = item.nodeid.split("::", 1)[0]
        files.add(path)
        name = getattr(item, "originalname", None) or item.name.split("[", 1)[0]
        if name in SLOW_TESTS.get(path, ()):
            item.add_marker(pytest.mark.slow)
            found.add((path, name))
    # a run of chosen tests (FILE::NAME, -k) collects part of a file: no staleness to tell
    if config.option.keyword or any("::" in str(a) for a in config.args):
        return
    stale = sorted(f"{p}::{n}" for p, names in SLOW_TESTS.items() if p in files
                   for n in names if (p, n) not in found)
    if stale:
        raise pytest.UsageError(
            f"tests/conftest.py SLOW_TESTS names tests that do not exist: {', '.join(stale)}; "
            "remove or rename them there")
