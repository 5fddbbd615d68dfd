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


def _planar_with_link_1_length(tmp_path, length):
    from hctctrl.model.toml_io import write_description
    from hctctrl.models import paper_planar_description

    desc = paper_planar_description()
    links = list(desc.arm.links)
    links[1] = type(links[1])(**{**links[1].__dict__, "length": length})
    arm = type(desc.arm)(**{**desc.arm.__dict__, "links": tuple(links)})
    path = tmp_path / "tiny_link.toml"
    write_description(type(desc)(**{**desc.__dict__, "arm": arm}), path)
    return path


def test_an_mjcf_mujoco_refuses_is_refused_and_nothing_written(tmp_path, capsys):
    # a 1e-12 m link: the description is valid, MuJoCo refuses the geometry
    out = tmp_path / "robot.xml"
    out.write_text("<previous/>")
    code = main(["export-mjcf", "--file", str(_planar_with_link_1_length(tmp_path, 1e-12)),
                 "--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "MuJoCo refuses the MJCF" in err[0] and "nothing written" in err[0]
    assert "link_1" in err[0], err[0]
    assert out.read_text() == "<previous/>"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["robot.xml", "tiny_link.toml"]


def test_a_full_disk_leaves_the_previous_file(tmp_path):
    # the file size limit makes the write fail part-way, as a full disk does
    import os
    import resource
    import signal
    import subprocess
    import sys

    out = tmp_path / "robot.xml"
    out.write_text("<previous/>")

    def limit() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (2000, 2000))

    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
    run = subprocess.run([sys.executable, "-m", "hctctrl", "export-mjcf", "--out", str(out)],
                         preexec_fn=limit, capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 1, run.stderr
    assert "File too large" in run.stderr and len(run.stderr.strip().splitlines()) == 1
    assert out.read_text() == "<previous/>"  # not a truncated robot.xml
    assert [p.name for p in tmp_path.iterdir()] == ["robot.xml"]  # no temporary file left
