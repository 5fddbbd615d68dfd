"""The first run says that it compiles; the progress estimate starts after the compile."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time

import pytest

import hctctrl.cli._kernels as kernels
from hctctrl.cli import main


def test_a_cold_cache_is_said_before_the_system_is_built(tmp_path, capsys, monkeypatch):
    """A cold first simulate printed nothing for a minute (numba compiling)."""
    import hctctrl.cli.simulate_cmd as simulate_cmd

    said_before = []

    def build(description):
        err = capsys.readouterr().err
        said_before.append(kernels.COMPILING in err or kernels.COMPILING_FIRST in err)
        raise KeyboardInterrupt

    monkeypatch.setattr(kernels, "kernel_cached", lambda *a: False)
    monkeypatch.setattr(simulate_cmd, "HCTSystem", build)
    assert main(["simulate", "--out", str(tmp_path), "--no-progress"]) == 130
    assert said_before == [True]


def test_a_warm_cache_says_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(kernels, "kernel_cached", lambda *a: True)
    assert main(["simulate", "--out", str(tmp_path), "--duration", "0.05", "--settle", "0.01",
                 "--cables", "--no-progress", "--no-figures"]) == 0
    assert kernels.COMPILING not in capsys.readouterr().err


def test_the_cache_check_agrees_with_numba(tmp_path):
    """On a module of its own: not compiled, compiled (cached), source edited after."""
    pytest.importorskip("numba")
    src = tmp_path / "kern.py"
    src.write_text(textwrap.dedent("""
        import numba
        @numba.njit(cache=True)
        def twice(x):
            return 2 * x
    """))
    ask = ("import sys; sys.path.insert(0, sys.argv[1]); import kern; "
           "print(bool(kern.twice._cache._cache_file._load_index()))")

    def numba_says() -> bool:
        out = subprocess.run([sys.executable, "-c", ask, str(tmp_path)], capture_output=True,
                             text=True, check=True, env=dict(os.environ, NUMBA_CACHE_DIR=""))
        return out.stdout.strip() == "True"

    assert kernels._cached_in_tree(src, "twice") is False and not numba_says()
    subprocess.run([sys.executable, "-c", f"import sys; sys.path.insert(0, {str(tmp_path)!r}); "
                    "import kern; kern.twice(1)"], check=True)
    assert kernels._cached_in_tree(src, "twice") is True and numba_says()
    time.sleep(0.01)
    src.write_text(src.read_text() + "\n# edited\n")
    assert kernels._cached_in_tree(src, "twice") is False and not numba_says()


def test_the_estimate_starts_after_the_first_step(monkeypatch):
    """The first tick compiles: its time is not in the rate (the first ETA read 41 min)."""
    import tqdm

    from hctctrl.cli._outputs import progress_bar

    bars = []
    real = tqdm.tqdm

    def make(*args, **kwargs):
        bars.append(real(*args, **{**kwargs, "disable": False}))
        return bars[-1]

    monkeypatch.setattr(tqdm, "tqdm", make)
    with progress_bar(100, "simulate", unit="tick", rate_after_first=True) as update:
        started = bars[0].start_t
        time.sleep(0.05)  # the compile
        update(1)
        bar = bars[0]
        assert bar.start_t > started + 0.04 and bar.n == 1 and bar.initial == 1
        update(1)
        assert bar.n == 2


def test_the_checks_before_the_compile_line_do_not_import_filterpy():
    """The option checks load no filterpy (with it scipy.stats: 10 s of 13 before the first line).

    ``simulate`` checks its options with ``hctctrl.sim.config`` before it says that it
    compiles; the Kalman filter is imported when an estimator is built.
    """
    code = ("import sys, hctctrl.sim.config, hctctrl.cli.simulate_cmd; "
            "print(sorted(m for m in ('filterpy', 'scipy.stats') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


#: Runs ``hctctrl ARGS`` on a cache said to be cold; says on stderr when numpy is first imported.
_COLD = r"""
import sys
import hctctrl.cli._kernels as kernels
kernels.kernel_cached = lambda *a: False
class Watch:
    def find_spec(self, name, path=None, target=None):
        if name == "numpy":
            sys.meta_path.remove(self)
            print("IMPORT numpy", file=sys.stderr, flush=True)
        return None
sys.meta_path.insert(0, Watch())
from hctctrl.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_cold_first_simulate_speaks_before_numpy_is_imported(tmp_path):
    """The first line came after the parser and the option checks (1-3 s under load)."""
    res = subprocess.run([sys.executable, "-c", _COLD, "simulate", "--out", str(tmp_path),
                          "--duration", "-1"], capture_output=True, text=True, timeout=300)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2, res.stderr
    assert lines[0] == kernels.COMPILING_FIRST and lines[1] == "IMPORT numpy", lines
    assert lines[-1].startswith("hctctrl simulate: error: argument --duration: ")
    assert kernels.COMPILING not in res.stderr  # said once, not again before the compile


@pytest.mark.parametrize("argv", [["simulate", "--help"], ["--version"], ["model"]])
def test_the_first_run_line_is_for_a_simulate_only(argv):
    res = subprocess.run([sys.executable, "-c", _COLD, *argv], capture_output=True,
                         text=True, timeout=300)
    assert kernels.COMPILING_FIRST not in res.stderr + res.stdout
