"""``hctctrl export-mjcf``: the file loads in MuJoCo with n_a actuators and a tendon per cable."""

from __future__ import annotations

import pytest

from hctctrl import models
from hctctrl.cli import main
from hctctrl.sim.mjcf import to_mjcf

mujoco = pytest.importorskip("mujoco", reason="mujoco is not installed: pip install -e '.[mujoco]'")


@pytest.mark.parametrize("name", ["paper_planar", "spatial_example"])
@pytest.mark.parametrize("fluid", [False, True])
def test_export_loads_with_one_actuator_per_thruster_cable_joint(tmp_path, capsys, name, fluid):
    out = tmp_path / "robot.xml"
    argv = ["export-mjcf", "--model", name, "--out", str(out)] + (["--fluid"] if fluid else [])
    assert main(argv) == 0
    assert "wrote" in capsys.readouterr().out
    model = mujoco.MjModel.from_xml_string(out.read_text())
    system = getattr(models, name)()
    assert model.nu == system.n_a
    assert model.ntendon == system.n_c
    names = [model.actuator(i).name for i in range(model.nu)]
    assert names == list(system.actuator_names)
    kinds = [int(model.actuator_trntype[i]) for i in range(model.nu)]
    t = mujoco.mjtTrn
    assert kinds == [t.mjTRN_SITE] * system.n_t + [t.mjTRN_TENDON] * system.n_c \
        + [t.mjTRN_JOINT] * system.n_m
    lo, hi = system.actuator_bounds()
    assert (model.actuator_ctrlrange[:, 0] == lo).all()
    assert (model.actuator_ctrlrange[:, 1] == hi).all()
    assert model.geom("pad").conaffinity == 1 and model.geom("tip").contype == 1
    assert (model.opt.density > 0) == fluid
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    tip = data.site("tip").xpos
    want = system.end_effector_position(system.default_configuration())
    assert tip[0] == pytest.approx(want[0]) and tip[2] == pytest.approx(-want[-1])


def test_cable_free_model_has_no_tendon():
    model = mujoco.MjModel.from_xml_string(to_mjcf(models.paper_planar(cables=False)))
    assert model.ntendon == 0 and model.nu == 6


@pytest.mark.parametrize("out, message", [
    ("robot.txt", "does not end in .xml"),
    ("missing/robot.xml", "does not exist"),
    ("/proc/robot.xml", "is not writable"),
    (".", "does not end in .xml"),
])
def test_bad_out_is_one_line(tmp_path, capsys, monkeypatch, out, message):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["export-mjcf", "--out", out])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert message in err[-1]


def test_missing_model_file_is_one_line(tmp_path, capsys):
    code = main(["export-mjcf", "--file", str(tmp_path / "none.toml"), "--out",
                 str(tmp_path / "r.xml")])
    assert code != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "does not exist" in err[0]
