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
