"""Every option that can be checked without building anything is refused before anything is built.

The expensive pieces (the allocator, which numba compiles on a cold cache; the
system; the Dask and pyarrow imports; the posture and the capability sets) are
replaced by functions that fail the test if called, so a refusal that comes
after one of them fails here. Each message names the option as typed, the
value and the fix.
"""

from __future__ import annotations

import pytest
from cli_checks import exit_status, one_line

import hctctrl.allocation.baselines
import hctctrl.capability.paths
import hctctrl.cli.campaign_cmd
import hctctrl.cli.simulate_cmd
import hctctrl.cli.sweep_force_cmd
import hctctrl.cli.workspace_cmd
import hctctrl.studies.engine
from hctctrl.model.system import HCTSystem


def _refuse(what: str):
    def refuse(*args, **kwargs):
        raise AssertionError(f"{what} was built before the options were checked")

    return refuse


@pytest.fixture
def no_allocator(monkeypatch):
    """Building an allocator fails the test."""
    monkeypatch.setattr(hctctrl.allocation.baselines, "make_allocator", _refuse("the allocator"))


@pytest.fixture
def no_system(monkeypatch, no_allocator):
    """Building the system (or an allocator) fails the test."""
    monkeypatch.setattr(hctctrl.cli.workspace_cmd, "system_from_args", _refuse("the system"))
    monkeypatch.setattr(HCTSystem, "__init__", _refuse("the system"))  # wherever it is built
    for module in (hctctrl.cli.campaign_cmd, hctctrl.cli.sweep_force_cmd):
        monkeypatch.setattr(module, "system_with_cables", _refuse("the system"))


# (arguments after "simulate --out DIR --no-progress", what the one line must start with)
SIMULATE_WITHOUT_SYSTEM = [
    (["--fault", "bogus"], "--fault 'bogus': write NAME@T or NAME@T:DELAY, e.g. cable_1@20:0.05"),
    (["--fault", "cable_1@x"], "--fault 'cable_1@x': T and DELAY must be numbers of seconds"),
    (["--fault", "cable_1@-1"], "--fault 'cable_1@-1': T and DELAY must be finite and >= 0"),
    (["--fault", "cable_1@60"], "--fault cable_1@60 is at or after the end of the run (50 s)"),
    (["--fault", "cable_1@2", "--fault", "cable_1@3"],
     "--fault cable_1@2 --fault cable_1@3: an actuator breaks once"),
    (["--solver", "nosuch"], "--solver 'nosuch' is not available here; give one of "),
    (["--solver", "daqp", "--allocator", "wls"], "--solver daqp applies to --allocator qp only"),
    (["--video", "clip.gif"], "--video clip.gif renders MuJoCo's scene: add --plant mujoco"),
    (["--frames", "fr"], "--frames fr saves frames of the video: add --video FILE"),
    (["--settle", "60"], "--settle 60 s is not before the end of the run (50 s)"),
    (["--duration", "5000"], "--duration 5000 s at --control-rate 1000 Hz is 5e+06 control "
     "ticks, more than a run's 1e+06; give --duration 1000 or less or a lower --control-rate"),
    *[(["--perturb", text], message) for text, message in [
        ("x", "--perturb 'x': write NAME=FACTOR, e.g. vehicle.volume=0.96 (NAME one of "
              "vehicle.volume, vehicle.mass"),
        ("vehicle.volume=nan", "--perturb vehicle.volume=nan: the factor must be a finite "
                               "number > 0"),
        ("vehicle.volume=0", "--perturb vehicle.volume=0: the factor must be a finite number"),
        ("vehicle.volume=-1", "--perturb vehicle.volume=-1: the factor must be a finite"),
        ("hull.colour=2", "--perturb hull.colour=2: no parameter 'hull.colour'; use one of "
                          "vehicle.volume, vehicle.mass, vehicle.added_mass"),
    ]],
    (["--perturb", "vehicle.mass=1.1", "--perturb", "vehicle.mass=1.2"],
     "--perturb vehicle.mass: given twice; give each parameter once"),
    # the actuator names come from the description, read without building the system
    (["--fault", "thruster_9@1"], "--fault thruster_9@...: no actuator 'thruster_9'; use one of"),
    (["--fault", "cable_1@2", "--no-cables"], "--fault cable_1@2: --no-cables runs the "
     "cable-free system only, which has no cable_1"),
    (["--model", "bluerov2_heavy", "--fault", "joint_1@2"], "--fault joint_1@...: no actuator "
     "'joint_1'; use one of ['t1_front_starboard', "),
    (["--model", "nosuch"], "--model 'nosuch' is unknown; built-in models: "),
]


@pytest.mark.parametrize(("extra", "message"), SIMULATE_WITHOUT_SYSTEM)
def test_simulate_refuses_before_the_system_and_the_allocator(tmp_path, capsys, no_system,
                                                              extra, message):
    out = tmp_path / "out"
    assert exit_status(["simulate", "--out", str(out), "--no-progress", *extra]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"hctctrl simulate: error: {message}"), line
    assert not out.exists()


def test_a_bad_fault_names_the_option_the_value_and_the_fix(tmp_path, capsys, no_system):
    """The audit's case: ``--fault bogus`` was refused only after the allocator was built."""
    assert exit_status(["simulate", "--out", str(tmp_path), "--fault", "bogus"]) == 2
    line = one_line(capsys.readouterr().err)
    assert "--fault" in line and "'bogus'" in line and "write NAME@T or NAME@T:DELAY" in line


@pytest.mark.parametrize(("extra", "message"), [
    (["--model", "spatial_example", "--truth", "perturbed"], "--truth perturbed: the perturbed "
     "model is planar only"),
    (["--model", "spatial_example", "--perturb", "vehicle.mass=1.1"], "--perturb "
     "vehicle.mass=1.1: the truth plant is planar only"),
])
def test_simulate_checks_needing_the_system_come_before_the_allocator(tmp_path, capsys,
                                                                       no_allocator, extra,
                                                                       message):
    assert exit_status(["simulate", "--out", str(tmp_path), "--no-progress", *extra]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"hctctrl simulate: error: {message}"), line


@pytest.mark.parametrize("command", ["campaign", "sweep-force"])
def test_batch_run_length_names_the_option_before_the_system(tmp_path, capsys, no_system,
                                                             command):
    # SimConfig's message said "lower the control rate", which these commands cannot set
    assert exit_status([command, "--out", str(tmp_path), "--duration", "5000"]) == 2
    line = one_line(capsys.readouterr().err)
    assert line == (f"hctctrl {command}: error: --duration 5000 s at the 1000 Hz control rate is "
                    "5e+06 control ticks, more than a run's 1e+06; give --duration 1000 or less")


@pytest.mark.parametrize("command", ["campaign", "sweep-force"])
@pytest.mark.parametrize(("extra", "message"), [
    (["--perturb", "vehicle.volume=0"], "--perturb vehicle.volume=0: the factor must be a "
     "finite number > 0"),
    (["--perturb", "thrust"], "--perturb 'thrust': write NAME=FACTOR"),
    (["--perturb", "thrusters=0.9"], "--perturb thrusters=0.9: no parameter 'thrusters'; use "
     "one of vehicle.volume"),
])
def test_batch_perturb_is_refused_before_the_system(tmp_path, capsys, no_system, command, extra,
                                                    message):
    out = tmp_path / "out"
    assert exit_status([command, "--out", str(out), "--no-progress", *extra]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"hctctrl {command}: error: {message}"), line
    assert not out.exists()


@pytest.fixture
def no_engine(monkeypatch):
    """Importing Dask or pyarrow for a study fails the test."""
    monkeypatch.setattr(hctctrl.studies.engine, "require_dask", _refuse("Dask"))
    monkeypatch.setattr(hctctrl.cli.workspace_cmd, "_require_pyarrow", _refuse("pyarrow"))


@pytest.mark.parametrize(("extra", "message"), [
    (["--grid", "bogus"], "--grid item 'bogus' is not AXIS=LO:HI:N"),
    (["--grid", "depth=-5:2:3"], "--grid depth reaches -5 m, above the surface"),
    (["--scheduler", "bogus"], "--scheduler 'bogus' is not one of local, processes, "
     "synchronous nor an address like tcp://host:8786; e.g. --scheduler synchronous"),
])
def test_workspace_refuses_before_the_system_and_dask(tmp_path, capsys, no_system, no_engine,
                                                      extra, message):
    out = tmp_path / "out"
    assert exit_status(["workspace", "--out", str(out), "--no-progress", *extra]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"hctctrl workspace: error: {message}"), line
    assert not out.exists()


def test_workspace_direction_is_checked_before_dask(tmp_path, capsys, no_engine):
    out = tmp_path / "out"
    assert exit_status(["workspace", "--out", str(out), "--direction", "1", "2", "3"]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith("hctctrl workspace: error: --direction 1 2 3 must be 2 numbers")
    assert not out.exists()


def test_design_reads_the_study_file_before_dask(tmp_path, capsys, no_engine):
    study = tmp_path / "s.toml"
    study.write_text("[study]\nname = 'x'\nmodel = 'nosuch'\n")
    assert exit_status(["design", str(study), "--out", str(tmp_path / "out")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"hctctrl design: error: {study}: [study] model = 'nosuch' is not a "
                           "built-in model"), line


def test_design_scheduler_names_the_option(tmp_path, capsys, no_engine):
    assert exit_status(["design", "paper_anchors", "--out", str(tmp_path), "--scheduler", "x"]) == 2
    assert one_line(capsys.readouterr().err).startswith(
        "hctctrl design: error: --scheduler 'x' is not one of")


def test_capability_plane_is_checked_before_the_path_and_the_output(tmp_path, capsys,
                                                                    monkeypatch):
    # --plane xy on a planar model was refused after the posture was built and --out created
    monkeypatch.setattr(hctctrl.capability.paths, "posture", _refuse("the posture"))
    out = tmp_path / "out"
    assert exit_status(["capability", "--out", str(out), "--plane", "xy"]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith("hctctrl capability: error: --plane xy (the horizontal circle")
    assert not out.exists()
