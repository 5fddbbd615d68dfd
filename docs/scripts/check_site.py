"""Check a built site against the package: a page for every public name and command.

Usage: ``python docs/scripts/check_site.py [SITE_DIR]`` (default ``site``), after
``mkdocs build``. The public names are found by importing every module of
``hctctrl`` and ``hctctrl.sim`` (``pkgutil``), not by the source walk that wrote
the pages, so the two readings check each other: a module or name the walk
missed, or a page that was not rendered, is reported and the exit status is 1.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import pkgutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from api_tree import subcommands  # noqa: E402


def public_names() -> dict[str, list[str]]:
    """Module name -> the public classes and functions it defines (by import)."""
    import hctctrl
    import hctctrl.sim

    found: dict[str, list[str]] = {}
    seen = set()
    for package in (hctctrl, hctctrl.sim):
        todo = [package.__name__] + [
            info.name for info in pkgutil.walk_packages(package.__path__, package.__name__ + ".")
        ]
        for name in todo:
            if name in seen or any(p.startswith("_") for p in name.split(".")):
                continue
            seen.add(name)
            module = importlib.import_module(name)
            found[name] = sorted(
                n for n, obj in vars(module).items()
                if not n.startswith("_") and (inspect.isclass(obj) or inspect.isfunction(obj))
                and getattr(obj, "__module__", None) == name
                # an alias (a former name, e.g. PlanarFrame = TaskFrame) is its target's page
                and getattr(obj, "__name__", n) == n
            )
    return found


def missing_pages(site: Path) -> list[str]:
    """The pages (module, name, command) the built site lacks."""
    from hctctrl.cli import build_parser

    missing = []
    for module, names in public_names().items():
        folder = site / "reference" / Path(*module.split("."))
        if not (folder / "index.html").is_file():
            missing.append(f"module {module}: {folder / 'index.html'}")
        for name in names:
            page = folder / name / "index.html"
            if not page.is_file():
                missing.append(f"{module}.{name}: {page}")
            elif f'id="{module}.{name}"' not in page.read_text(encoding="utf-8"):
                missing.append(f"{module}.{name}: {page} does not render it")
    for command in subcommands(build_parser()):
        page = site / "cli" / command / "index.html"
        if not page.is_file() or f"hctctrl {command}" not in page.read_text(encoding="utf-8"):
            missing.append(f"command {command}: {page}")
    return missing


def main() -> int:
    """Report the missing pages; 1 if any."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("site", nargs="?", default="site", type=Path, help="the built site")
    args = parser.parse_args()
    if not (args.site / "index.html").is_file():
        print(f"check_site: error: no built site in {args.site} (run mkdocs build)",
              file=sys.stderr)
        return 2
    missing = missing_pages(args.site)
    for line in missing:
        print(f"check_site: missing {line}", file=sys.stderr)
    names = sum(len(v) for v in public_names().values())
    print(f"check_site: {len(public_names())} modules, {names} public names, "
          f"{len(missing)} missing")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
