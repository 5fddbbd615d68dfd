"""MkDocs hooks: the navigation, built from the files that exist.

The guide, design and results pages are picked up from their folders (a page
that another branch has not landed yet is simply not listed, so ``--strict``
never sees a missing file); the API and CLI sections come from the package
tree and the argument parser, as their pages do (``gen_ref.py``,
``gen_cli.py``).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).parent))
from api_tree import Module, module_page, name_page, public_modules, subcommands  # noqa: E402

DOCS = Path(__file__).resolve().parents[1]

#: The order of the guide's pages (others follow in alphabetical order).
GUIDE_ORDER = ("index", "describe", "capability", "allocation", "closed_loop", "supervisor",
               "studies", "campaigns", "import", "bluerov2_heavy", "ros2", "c_allocator")


def _title(path: Path) -> str:
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("# "):
            return line[2:].split(" {")[0].strip().strip("`")
    return path.stem.replace("_", " ").capitalize()


def _folder(folder: str, order: tuple[str, ...] = ("index",)) -> list[Any]:
    pages = sorted((DOCS / folder).glob("*.md"),
                   key=lambda p: (order.index(p.stem) if p.stem in order else len(order), p.stem))
    return [{_title(p): f"{folder}/{p.name}"} if p.stem != "index" else f"{folder}/{p.name}"
            for p in pages]


def _api(module: Module, modules: list[Module], label: str | None = None) -> dict[str, list[Any]]:
    depth = len(module.parts)
    entries: list[Any] = [module_page(module)]
    entries += [{n.name: name_page(module, n)} for n in module.names]
    entries += [_api(m, modules) for m in modules
                if len(m.parts) == depth + 1 and m.parts[:depth] == module.parts]
    return {label or module.parts[-1]: entries}


def _cli() -> list[Any]:
    from hctctrl.cli import build_parser

    return ["cli/index.md", *({f"hctctrl {n}": f"cli/{n}.md"} for n in
                              subcommands(build_parser()))]


def on_config(config: Any) -> Any:
    """Set ``nav`` from the files and the package tree."""
    modules = public_modules()
    top = [m for m in modules if len(m.parts) == 1]
    sim = [m for m in modules if m.name == "hctctrl.sim"]
    api = [_api(m, [x for x in modules if not x.name.startswith("hctctrl.sim")], m.name)
           for m in top]
    api += [_api(m, modules, m.name) for m in sim]
    config["nav"] = [
        {"Home": "index.md"},
        {"User guide": _folder("guide", GUIDE_ORDER)},
        {"Examples": _folder("examples")},
        {"Conventions": "conventions.md"},
        {"The paper's system": "paper.md"},
        {"Design notes": _folder("design")},
        {"Limitations": "limitations.md"},
        {"Results": _folder("results")},
        {"API reference": ["reference/index.md", *api]},
        {"Command line": _cli()},
    ]
    return config
