"""The public methods of HCTSystem and Allocator are typed: no parameter annotated ``Any``."""

from __future__ import annotations

import inspect

import pytest

from hctctrl import Allocator, HCTSystem


@pytest.mark.parametrize("cls", [HCTSystem, Allocator])
def test_no_public_parameter_is_any(cls):
    untyped = []
    for name, member in inspect.getmembers(cls, inspect.isfunction):
        if name.startswith("_"):
            continue
        for p in inspect.signature(member).parameters.values():
            if p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL) or p.name == "self":
                continue
            if p.annotation in ("Any", "typing.Any"):
                untyped.append(f"{name}({p.name})")
    assert untyped == [], f"{cls.__name__}: parameters typed Any: {untyped}"


def _functions():
    from hctctrl.capability import batch_setup, paths, sections
    from hctctrl.deploy.codegen.library import CAllocator
    from hctctrl.io import px4, tam_yaml
    from hctctrl.model import dynamics, rotations
    from hctctrl.studies import design, design_study, workspace

    return [paths.circle_point, paths.circle_path, paths.posture, paths.vehicle_circle_path,
            batch_setup.batch_setup, sections.section_polygon, tam_yaml.actuator_columns,
            tam_yaml.to_yaml, tam_yaml.found_from_yaml, px4.to_params, rotations.rot2,
            rotations.rpy_matrix, rotations.euler_rate_matrix, dynamics.inertia_at_origin,
            design_study.DesignStudy.apply, design.run_design, workspace.run_workspace,
            CAllocator.set_available]


@pytest.mark.parametrize("func", _functions(), ids=lambda f: f.__qualname__)
def test_array_system_and_callback_parameters_are_typed(func):
    """Configurations, vectors, systems and callbacks say what they take (they were ``Any``)."""
    untyped = [p.name for p in inspect.signature(func).parameters.values()
               if p.name != "self" and p.annotation in ("Any", "typing.Any")]
    assert untyped == [], f"{func.__qualname__}: parameters typed Any: {untyped}"
