"""The repository's metadata files: the citation validates, the licence matches pyproject."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

yaml = pytest.importorskip("yaml", reason="reading CITATION.cff needs pyyaml (extra 'test')")
jsonschema = pytest.importorskip("jsonschema", reason="the CFF check needs jsonschema ('test')")


def _citation() -> dict:
    return yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))


def _validator():
    schema = json.loads((ROOT / "tests" / "data" / "cff_schema_1.2.0.json").read_text())
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema, format_checker=cls.FORMAT_CHECKER)


def test_citation_validates_against_the_cff_schema():
    errors = [e.message for e in _validator().iter_errors(_citation())]
    assert errors == []


def test_the_schema_check_can_fail():
    bad = _citation()
    bad["cff-version"] = "1.2"
    del bad["authors"]
    messages = " ".join(e.message for e in _validator().iter_errors(bad))
    assert "'authors' is a required property" in messages
    assert "1.2" in messages


def test_citation_names_the_paper_and_the_package_version():
    cff = _citation()
    pyproject = (ROOT / "pyproject.toml").read_text()
    version = re.search(r'^version = "([^"]+)"', pyproject, re.M)
    assert version is not None and cff["version"] == version.group(1)
    (paper,) = [r for r in cff["references"] if r["type"] == "conference-paper"]
    assert paper["doi"] == "10.1109/IROS.2015.7353592"
    assert (paper["start"], paper["end"], paper["year"]) == (1672, 1678, 2015)
    assert [a["family-names"] for a in paper["authors"]] == ["El-Ghazaly", "Gouttefarde",
                                                             "Creuze"]


def test_licence_file_is_the_one_pyproject_declares():
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert 'license = "BSD-3-Clause"' in pyproject
    assert 'license-files = ["LICENSE"]' in pyproject
    assert _citation()["license"] == "BSD-3-Clause"
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License")
    assert "Copyright (c) the hctctrl developers" in text


def test_changelog_keeps_a_changelog_layout():
    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    versions = re.findall(r"^## \[([^\]]+)\]", text, re.M)
    assert versions[:2] == ["Unreleased", "0.1.0"]
    sections = set(re.findall(r"^### (\w+)", text, re.M))
    assert sections <= {"Added", "Changed", "Deprecated", "Removed", "Fixed", "Security"}
    assert {"Added", "Changed", "Fixed"} <= sections


def _readme() -> str:
    return (ROOT / "README.md").read_text(encoding="utf-8")


def test_readme_is_short_and_gives_the_ci_test_command_verbatim():
    text = _readme()
    assert len(text.splitlines()) < 300
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    marker = ci.index("# --- the README's test command, verbatim ---")
    command = ci[marker + 1].split(" || ")[0]
    assert command == 'pip install -e ".[test]" && python -m pytest && python -m pytest -m slow'
    assert f"\n{command}\n" in text


def test_readme_quick_start_runs(capsys):
    blocks = re.findall(r"^## Quick start\n.*?```python\n(.*?)```", _readme(), re.S | re.M)
    assert len(blocks) == 1 and len(blocks[0].splitlines()) <= 25
    exec(compile(blocks[0], "README quick start", "exec"), {})
    out = capsys.readouterr().out
    assert "(5, 8)" in out and "AllocationStatus.OPTIMAL True" in out


def test_readme_links_point_to_files_that_exist():
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", _readme())
    local = [link for link in links if "://" not in link]
    assert "docs/index.md" in local and "docs/reference/index.md" in local
    missing = [link for link in local if not (ROOT / link).exists()]
    assert missing == []


def test_readme_lists_every_command():
    from hctctrl.cli import build_parser

    parser = build_parser()
    (sub,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    rows = re.findall(r"^\| `hctctrl ([a-z-]+)", _readme(), re.M)
    assert sorted(rows) == sorted(sub.choices)
