"""AVA202 non-finite-coordinate."""

import numpy as np
import pytest

from avalint.analysis.engine import Settings, check_bytes
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.encode import dumps
from avalint.rules import non_finite_coordinate as rule

BAD = [np.nan, np.inf, -np.inf]


def found(model):
    return [(d.code, d.pointer) for d in check_bytes(dumps(model), Settings(frozenset({"AVA202"})))]


def test_clean_grid_has_no_finding():
    assert found(samples.grid(3, 3)) == []


@pytest.mark.parametrize("value", BAD)
@pytest.mark.parametrize("axis", range(3))
def test_a_non_finite_vertex_coordinate_fires(value, axis):
    model = samples.grid(3, 3)
    model.vertices[12, axis] = value
    assert found(model) == [("AVA202", "/vertices/12")]


@pytest.mark.parametrize("name", L.CONTROL_NAMES)
@pytest.mark.parametrize("value", BAD)
def test_a_non_finite_control_point_fires(name, value):
    model = samples.grid(3, 3)
    model.patches.controls[7, L.CONTROL_INDEX[name], 1] = value
    assert found(model) == [("AVA202", f"/patches/7/controls/{name}")]


def test_extreme_finite_values_do_not_fire():
    model = samples.grid(2, 2)
    big = np.finfo(np.float32).max
    model.vertices[0] = (big, -big, np.finfo(np.float32).tiny / 4)  # a subnormal is finite too
    model.patches.controls[1, 3] = (-big, big, 0.0)
    assert found(model) == []


def test_one_finding_per_point_however_many_coordinates():
    model = samples.grid(2, 2)
    model.vertices[3] = np.nan
    model.patches.controls[0, 0] = (np.inf, np.nan, -np.inf)
    assert found(model) == [("AVA202", "/vertices/3"), ("AVA202", "/patches/0/controls/p2")]


def test_no_fix_is_offered():
    assert rule.RULE.fix_applicability is None and not hasattr(rule, "fix")
