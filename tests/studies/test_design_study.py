"""Design studies: the study file, the objective against point-by-point capability, the search."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from hctctrl import models
from hctctrl.capability import capability_along_path
from hctctrl.capability.paths import posture, vehicle_circle_path
from hctctrl.model.collision import check_collisions
from hctctrl.model.system import HCTSystem
from hctctrl.studies.design import design_value, run_design, task_postures
from hctctrl.studies.design_study import StudyError, builtin_study, read_study, study_from_dict

TINY = {
    "study": {"name": "tiny", "model": "paper_planar"},
    "task": {"points": 6, "force": 150.0},
    "posture": {"pitch": [-0.2, 0.2, 3], "joints": [-1.0, 1.0, 3]},
    "search": {"refine": 1, "shrink": 0.5},
    "variables": [
        {"name": "anchor_2_x", "lower": 30.0, "upper": 50.0, "steps": 3,
         "targets": ["cables.cable_2.anchor.x"]},
        {"name": "spread", "lower": 0.2, "upper": 0.5, "steps": 2,
         "targets": ["cables.cable_1.attachment.x", "cables.cable_2.attachment.x"],
         "scale": [-1.0, 1.0]},
    ],
}


def _tiny(**changes):
    data = {k: (dict(v) if isinstance(v, dict) else [dict(x) for x in v])
            for k, v in TINY.items()}
    for key, value in changes.items():
        section, _, name = key.partition("__")
        if name:
            data[section][name] = value
        else:
            data[section] = value
    return data


def _by_hand(anchor_2_x: float, spread: float) -> tuple[float, tuple[float, ...]]:
    """The objective from capability_along_path (ray_range_batch), a loop over postures."""
    d = models.paper_planar().description
    c1, c2 = d.cables
    cables = (dataclasses.replace(c1, attachment=(-spread, c1.attachment[1])),
              dataclasses.replace(c2, anchor=(anchor_2_x, c2.anchor[1]),
                                  attachment=(spread, c2.attachment[1])))
    system = HCTSystem(dataclasses.replace(d, cables=cables))
    best, where = -math.inf, ()
    for combo in itertools.product([-0.2, 0.0, 0.2], [-1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]):
        q0 = posture(system, pitch=combo[0], arm=combo[1:])
        if not check_collisions(system, q0).free:
            continue
        path = vehicle_circle_path(system, q0, 1.0, 6)
        r = capability_along_path(system, path.q, [0.0, -1.0], explain=False)
        if np.all(r.alpha_min <= 0.0) and np.all(r.alpha_max >= 150.0):
            worst = float(np.min(r.alpha_max))
            if worst > best:
                best, where = worst, combo
    return best, where


# (30, 0.35): the best posture where the task fits does not hover (alpha_min > 0 there)
@pytest.mark.parametrize("values", [(50.0, 0.5), (30.0, 0.2), (40.0, 0.35), (30.0, 0.35)])
def test_objective_equals_the_point_by_point_capability(values):
    study = study_from_dict(_tiny())
    task = task_postures(study)
    got = design_value(HCTSystem(study.apply(values)), study, task)
    want, combo = _by_hand(*values)
    assert got.status == "ok"
    assert got.objective == pytest.approx(want, rel=1e-9)
    np.testing.assert_allclose(task.postures[got.posture], combo, atol=1e-12)


def test_apply_sets_the_targets_and_base_values_recover_the_paper():
    study = study_from_dict(_tiny())
    desc = study.apply([33.0, 0.25])
    assert desc.cables[1].anchor == (33.0, 0.0)
    assert desc.cables[0].attachment == (-0.25, -0.5) and desc.cables[1].attachment == (0.25, -0.5)
    assert desc.cables[0].anchor == (0.0, 0.0)  # untouched
    np.testing.assert_allclose(study.base_values(), [50.0, 0.5])
    angle = study_from_dict(_tiny(variables=[{
        "name": "a", "lower": 0.0, "upper": 1.0, "steps": 2,
        "targets": ["thrusters.thruster_1.angle"]}]))
    assert angle.apply([math.pi / 2]).thrusters[0].direction == pytest.approx((0.0, 1.0))
    np.testing.assert_allclose(angle.base_values(), [0.0])  # thruster_1 points along +x
    mismatch = study_from_dict(_tiny(variables=[{
        "name": "x", "lower": 0.0, "upper": 1.0, "steps": 2,
        "targets": ["cables.cable_1.anchor.x", "cables.cable_2.anchor.x"]}]))
    assert mismatch.base_values() is None  # 0 and 50 m: the base is not on this line


@pytest.mark.parametrize("changes, match", [
    ({"bogus": {}}, "unknown section"),
    ({"study__file": "x.toml"}, "exactly one of model"),
    ({"study": {"model": "nope"}}, "not a built-in model"),
    ({"study": {"file": "/nonexistent/sys.toml"}}, "sys.toml"),
    ({"task__points": 1}, "points = 1 must be >= 2"),
    ({"task__force": -5.0}, "force = -5.0 must be between 0 and 100000 N"),
    ({"task__force": 1e9}, "force = 1000000000.0 must be between 0 and 100000 N"),
    ({"task__radius": 1e9}, "radius = 1000000000.0 must be between 1e-06 and 100 m"),
    ({"task__direction": [0.0, 0.0]}, "direction"),
    ({"posture__pitch": [0.3, -0.3, 3]}, "LO <= HI"),
    ({"search__shrink": 1.5}, "shrink"),
    ({"variables": []}, "no [[variables]]"),
    ({"variables": [{"name": "v", "lower": 1.0, "upper": 0.0, "targets": [
        "cables.cable_1.f_max"]}]}, "must be below upper = 0; swap them"),
    ({"variables": [{"name": "v", "lower": 0.0, "upper": 1.0, "targets": [
        "cables.cable_9.anchor.x"]}]}, "no cable 'cable_9'; its cables: cable_1, cable_2"),
    ({"variables": [{"name": "v", "lower": 0.0, "upper": 1.0, "targets": [
        "cables.cable_1.length"]}]}, "field 'length' is not one of"),
    ({"variables": [{"name": "v", "lower": 0.0, "upper": 1.0, "targets": [
        "cables.cable_1.anchor"]}]}, "anchor is a vector: end with one axis of x, z"),
    ({"variables": [{"name": "v", "lower": 0.0, "upper": 1.0, "targets": [
        "cables.cable_1.f_max.x"]}]}, "f_max is a number: give no axis"),
    ({"variables": [{"name": "v", "lower": 0.0, "upper": 1.0, "targets": [
        "cables.cable_1.anchor.x"], "scale": [1.0, 2.0]}]}, "one per target"),
    ({"variables": [{"name": "v", "lower": 0.0, "upper": 1.0, "steps": 3, "typo": 1,
                     "targets": ["cables.cable_1.anchor.x"]}]}, "unknown key(s) typo"),
    ({"variables": [{"name": "v", "lower": 10.0, "upper": 2000.0, "targets": [
        "cables.cable_1.f_max"]}]}, "lower ends of the ranges (10) is not a valid model: "
        "cable 'cable_1'.f_min/f_max"),
])
def test_bad_study_files_name_the_entry(changes, match):
    data = _tiny(**changes)
    with pytest.raises(StudyError) as err:
        study_from_dict(data, "s.toml")
    assert match in str(err.value) and str(err.value).startswith("s.toml")


def test_the_shipped_study_validates():
    study = read_study(builtin_study("paper_anchors"))
    assert study.base.name == "paper_planar" and len(study.variables) == 3
    np.testing.assert_allclose(study.base_values(), [0.0, 50.0, 0.5])


def test_read_study_errors(tmp_path):
    with pytest.raises(StudyError, match="cannot be read"):
        read_study(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[study\n")
    with pytest.raises(StudyError, match="not valid TOML"):
        read_study(bad)


def test_search_best_is_at_least_the_base_and_refines():
    study = study_from_dict(_tiny())
    res = run_design(study, "synchronous")
    obj = res.objective
    assert res.base == 0 and res.round[0] == -1
    assert obj[res.best] >= obj[res.base] and obj[res.best] == obj.max()
    assert set(res.round.tolist()) == {-1, 0, 1}
    assert len({tuple(v) for v in res.values}) == res.values.shape[0]  # no design twice
    assert res.summary["designs_evaluated"] == obj.size
    best = res.best_description(study)
    assert best.cables[1].anchor[0] == pytest.approx(res.values[res.best, 0])
    again = design_value(HCTSystem(best), study, task_postures(study))
    assert again.objective == obj[res.best]


def test_local_cluster_equals_single_process():
    pytest.importorskip("distributed", reason="needs the scale extra: pip install 'hctctrl[scale]'")
    study = study_from_dict(_tiny(search={"refine": 0}))
    ref = run_design(study, "synchronous")
    got = run_design(study, "local", workers=2)
    np.testing.assert_array_equal(got.values, ref.values)
    assert got.evaluations == ref.evaluations
