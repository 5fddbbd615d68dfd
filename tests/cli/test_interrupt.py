"""Ctrl-C at any moment of a command: one line, exit 130, never a traceback or a broken file.

The interrupt is sent by the process to itself (``os.kill(getpid(), SIGINT)``)
when a chosen module is first imported, so it lands at a known point (the
start-up imports, the run, the writing of the outputs) on any machine load,
through the two entry points: ``python -m hctctrl`` and the console script
(``from hctctrl.cli import main; sys.exit(main())``). The same holds when pytest itself
runs with SIGINT ignored (``test_interrupts_arrive_under_nohup``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]

#: Runs ``hctctrl ARGS`` and sends SIGINT to itself when module TARGET is first imported.
#: SIGINT's default disposition is restored first: a parent that ignores it (a background job,
#: ``nohup``) passes the ignore on, and the interrupt would never arrive.
_WRAPPER = r"""
import os, signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
target, entry = sys.argv[1], sys.argv[2]
del sys.argv[1:3]
class Interrupt:
    def find_spec(self, name, path=None, target_=None):
        if name == target:
            sys.meta_path.remove(self)
            os.kill(os.getpid(), signal.SIGINT)
        return None
sys.meta_path.insert(0, Interrupt())
sys.argv[0] = "hctctrl"
if entry == "module":
    import runpy
    runpy.run_module("hctctrl", run_name="__main__", alter_sys=True)
else:
    from hctctrl.cli import main
    sys.exit(main())
"""


def _interrupted(target: str, entry: str, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-c", _WRAPPER, target, entry, *args], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("entry", ["module", "script"])
@pytest.mark.parametrize("target", ["numpy", "hctctrl.cli.simulate_cmd"])
def test_ctrl_c_during_the_start_up_imports(entry, target, tmp_path):
    """Numpy is the first heavy import; it used to run before main() caught anything."""
    res = _interrupted(target, entry, "simulate", "--out", str(tmp_path), "--duration", "0.2")
    assert "Traceback" not in res.stderr, res.stderr
    assert res.returncode == 130, res.stderr
    assert res.stderr.strip().splitlines() == ["hctctrl: error: interrupted"]
    assert list(tmp_path.iterdir()) == []


def _readable(out: Path) -> None:
    """Every file of the output set opens: summary.json parses, each .npz loads whole."""
    json.loads((out / "summary.json").read_text())
    for f in out.glob("*.npz"):
        with np.load(f) as data:
            for k in data.files:
                data[k]
        with zipfile.ZipFile(f) as z:
            assert z.testzip() is None


@pytest.mark.parametrize("target", ["hctctrl.sim.loop", "hctctrl.sim.figures"])
def test_ctrl_c_during_simulate_keeps_the_previous_set_readable(tmp_path, target):
    """During the run (loop) or the writing (figures are made while the set is staged)."""
    out = tmp_path / "out"
    args = ["simulate", "--out", str(out), "--duration", "0.2", "--settle", "0.1",
            "--no-progress", "--cables"]
    first = _interrupted("no.such.module", "module", *args, "--no-figures")
    assert first.returncode == 0, first.stderr
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    res = _interrupted(target, "module", *args)
    assert "Traceback" not in res.stderr, res.stderr
    assert res.returncode == 130, res.stderr
    assert res.stderr.strip().splitlines()[-1] == (
        f"hctctrl simulate: error: interrupted; nothing was written, the outputs in '{out}' "
        "are those of before")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # no staging left
    _readable(out)


def test_import_hctctrl_loads_nothing_heavy_and_every_name_resolves():
    """The package's names are imported on first use, so the CLI's handler comes first."""
    code = ("import sys, hctctrl, hctctrl.cli; heavy = {'numpy', 'scipy', 'numba'} & "
            "set(sys.modules); assert not heavy, heavy; import hctctrl as h; "
            "assert sorted(h.__all__) == sorted(h._HOMES), h.__all__; "
            "[getattr(h, n) for n in h.__all__]; assert 'numpy' in sys.modules; "
            "assert issubclass(h.ConfigurationError, (h.HCTError, ValueError))")
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=str(ROOT)), timeout=120)
    assert res.returncode == 0, res.stderr


@pytest.mark.parametrize("fails", [False, True])
def test_the_video_is_written_whole_or_not_at_all(tmp_path, monkeypatch, fails):
    """The clip is encoded under a temporary name and renamed (it was written in place)."""
    import types

    from hctctrl.sim.render import VideoRecorder

    def mimsave(path, frames, **kwargs):
        Path(path).write_bytes(b"half a clip")
        if fails:
            raise KeyboardInterrupt

    fake = types.ModuleType("imageio.v2")
    fake.mimsave = mimsave  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "imageio", types.ModuleType("imageio"))
    monkeypatch.setitem(sys.modules, "imageio.v2", fake)
    clip = tmp_path / "clip.mp4"
    clip.write_bytes(b"the earlier clip")
    rec = VideoRecorder(clip)
    rec.renderer = types.SimpleNamespace(close=lambda: None)
    rec.frames = [np.zeros((2, 2, 3), np.uint8)]
    if fails:
        with pytest.raises(KeyboardInterrupt):
            rec.on_end(None)
    else:
        rec.on_end(None)
    assert clip.read_bytes() == (b"the earlier clip" if fails else b"half a clip")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clip.mp4"]


def test_interrupts_arrive_under_nohup(tmp_path):
    """With SIGINT ignored in the parent (nohup, a background job) the interrupt still lands."""
    script = ("import signal, subprocess, sys; signal.signal(signal.SIGINT, signal.SIG_IGN); "
              "sys.exit(subprocess.run(sys.argv[1:]).returncode)")
    res = subprocess.run(
        [sys.executable, "-c", script, sys.executable, "-c", _WRAPPER, "numpy", "module",
         "simulate", "--out", str(tmp_path / "o"), "--duration", "0.2"],
        cwd=ROOT, env=dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg"),
        capture_output=True, text=True, timeout=300)
    assert res.returncode == 130, res.stderr
    assert res.stderr.strip().splitlines() == ["hctctrl: error: interrupted"]


#: The console script, with a Ctrl-C that arrives in the interpreter's teardown (an exit handler).
_LATE = r"""
import atexit, signal, sys, time
def late():
    signal.raise_signal(signal.SIGINT)
    time.sleep(0.05)
atexit.register(late)
signal.signal(signal.SIGINT, signal.default_int_handler)
sys.argv = ["hctctrl", *sys.argv[1:]]
from hctctrl.cli import main
sys.exit(main())
"""


def test_ctrl_c_after_the_command_has_ended_changes_nothing(tmp_path):
    """The output and the status stand; it gave a traceback (or a silent 130) before."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, "-c", _LATE, "model"], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "paper_planar" in res.stdout
    assert "Traceback" not in res.stderr and "KeyboardInterrupt" not in res.stderr, res.stderr
