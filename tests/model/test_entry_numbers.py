"""Entries are counted from 1 in description files as in study files (``#1`` is the first)."""

from __future__ import annotations

import pytest

from hctctrl.exceptions import ModelError
from hctctrl.model.toml_io import read_description, write_description
from hctctrl.models import paper_planar_description
from hctctrl.studies.design_study import StudyError, study_from_dict


def test_the_second_thruster_is_number_2(tmp_path):
    path = tmp_path / "m.toml"
    write_description(paper_planar_description(), path)
    text = path.read_text()
    first = text.index("[[thrusters]]")
    second = text.index("[[thrusters]]", first + 1)
    path.write_text(text[:second] + text[second:].replace("f_max = 75.0", "f_max = 'x'", 1))
    with pytest.raises(ModelError, match=r"\[\[thrusters\]\] #2: thruster 'thruster_2'.f_max"):
        read_description(path)


def test_the_first_study_variable_is_number_1():
    study = {"study": {"name": "s", "model": "paper_planar"},
             "variables": [{"name": "a", "lower": 2.0, "upper": 1.0, "steps": 3,
                            "targets": ["cables.cable_2.anchor.x"]}]}
    with pytest.raises(StudyError, match=r"\[\[variables\]\] #1 \(a\)"):
        study_from_dict(study)
