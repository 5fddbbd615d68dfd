"""The package as installed: sim/ is hctctrl.sim by package-dir mapping, no link, no second copy."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import tomllib

ROOT = Path(__file__).resolve().parents[1]


def _pyproject() -> dict:
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)


def _source_packages() -> set[str]:
    """Every folder with an ``__init__.py`` under hctctrl/ and sim/, by its installed name."""
    names = set()
    for top, prefix in (("hctctrl", "hctctrl"), ("sim", "hctctrl.sim")):
        for init in (ROOT / top).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT / top)
            names.add(".".join([prefix, *rel.parts]))
    return names


def _data_packages() -> set[str]:
    """Every folder under hctctrl/ that ships data files (no ``__init__.py``), by dotted name."""
    setuptools = _pyproject()["tool"]["setuptools"]
    names = set()
    for name, patterns in setuptools["package-data"].items():
        folder = ROOT.joinpath(*name.split("."))
        if not (folder / "__init__.py").exists():
            assert any(any(folder.glob(p)) for p in patterns), (name, patterns)
            names.add(name)
    return names


def test_every_package_folder_is_listed():
    """A new subpackage not listed in pyproject would be missing from the wheel."""
    listed = set(_pyproject()["tool"]["setuptools"]["packages"])
    assert listed == _source_packages() | _data_packages()


def test_every_data_folder_is_listed():
    """A folder of data files (TOML, C sources) is listed and has its package-data entry."""
    data = _data_packages()
    assert {"hctctrl.data", "hctctrl.data.studies", "hctctrl.deploy.codegen.c"} <= data
    for top in ("data", "deploy/codegen/c"):
        for folder in [ROOT / "hctctrl" / top, *(ROOT / "hctctrl" / top).rglob("*")]:
            if folder.is_dir() and folder.name != "__pycache__":
                name = ".".join(folder.relative_to(ROOT).parts)
                assert name in data, f"{name} holds data files but has no package-data entry"


def test_sim_is_mapped_not_linked():
    setuptools = _pyproject()["tool"]["setuptools"]
    assert setuptools["package-dir"]["hctctrl.sim"] == "sim"
    assert not (ROOT / "hctctrl" / "sim").exists()
    links = [p for p in ROOT.rglob("*") if p.is_symlink() and ".git" not in p.parts]
    assert links == []


def test_sim_from_the_checkout_root_is_refused():
    """``import sim`` from the root would give a second copy of each module: it is refused."""
    out = subprocess.run([sys.executable, "-c", "import sim"], cwd=ROOT, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode != 0
    assert "import it as hctctrl.sim" in out.stderr


def test_installed_simulator_is_the_sim_folder():
    import hctctrl.sim.loop

    assert Path(hctctrl.sim.loop.__file__).resolve() == ROOT / "sim" / "loop.py"


def test_wheel_holds_the_simulator(tmp_path):
    """The wheel carries every module of hctctrl/ and sim/ (sim/ under hctctrl/sim/).

    Built from a copy of the sources, so that setuptools' build/ folder does not land in
    the checkout.
    """
    src = tmp_path / "src"
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc")
    for name in ("hctctrl", "sim"):
        shutil.copytree(ROOT / name, src / name, ignore=ignore)
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, src / name)
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(src)],
        capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stderr
    (wheel,) = tmp_path.glob("hctctrl-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    expected = {f"hctctrl/{p.relative_to(ROOT / 'hctctrl').as_posix()}"
                for p in (ROOT / "hctctrl").rglob("*.py")}
    expected |= {f"hctctrl/sim/{p.relative_to(ROOT / 'sim').as_posix()}"
                 for p in (ROOT / "sim").rglob("*.py")}
    assert expected <= names, sorted(expected - names)[:10]
    data = {f"hctctrl/{p.relative_to(ROOT / 'hctctrl').as_posix()}"
            for pattern in ("data/**/*.toml", "deploy/codegen/c/*.c", "py.typed")
            for p in (ROOT / "hctctrl").glob(pattern)}
    assert len(data) > 5 and data <= names, sorted(data - names)[:10]
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names), sorted(names)[-5:]
