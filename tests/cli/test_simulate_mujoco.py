"""``hctctrl simulate --plant mujoco`` and ``--video``: bad combinations end in one line."""

from __future__ import annotations

import pytest

from hctctrl.cli import main


@pytest.mark.parametrize("extra, message", [
    (["--plant", "bullet"], "invalid choice"),
    (["--video", "clip.avi", "--plant", "mujoco"], "does not end in .mp4 or .gif"),
    (["--video", "missing/clip.gif", "--plant", "mujoco"], "does not exist"),
])
def test_bad_plant_or_video_is_refused_by_argparse(tmp_path, capsys, monkeypatch, extra, message):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--out", "out", *extra])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err.strip().splitlines()[-1]


def test_video_needs_the_mujoco_plant(tmp_path, capsys):
    code = main(["simulate", "--out", str(tmp_path), "--video", str(tmp_path / "c.gif")])
    assert code != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--plant mujoco" in err[0]


def test_mujoco_plant_runs_a_spatial_model(tmp_path, capsys):
    import json

    pytest.importorskip("mujoco")
    code = main(["simulate", "--model", "spatial_example", "--plant", "mujoco", "--cables",
                 "--duration", "1.5", "--settle", "1", "--out", str(tmp_path), "--no-progress",
                 "--no-figures"])
    assert code == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    run = summary["hct"]
    assert run["plant"] == "mujoco" and run["status"] == "completed"


def test_campaign_on_the_mujoco_plant(tmp_path, capsys):
    import json

    pytest.importorskip("mujoco")
    code = main(["campaign", "--plant", "mujoco", "--runs", "1", "--duration", "1", "--out",
                 str(tmp_path), "--no-progress", "--no-figures"])
    assert code == 0
    assert json.loads((tmp_path / "campaign.json").read_text())["config"]["plant"] == "mujoco"


def test_missing_mujoco_is_one_line(tmp_path, capsys, monkeypatch):
    """Without the package, --plant mujoco names the extra to install, in one line."""
    import sys

    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco -> ImportError
    code = main(["simulate", "--plant", "mujoco", "--out", str(tmp_path)])
    assert code != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'pip install -e ".[mujoco]"' in err[0]
