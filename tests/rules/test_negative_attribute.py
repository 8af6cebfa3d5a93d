"""AVA403 negative-attribute."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context, each_problem
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Model, Patches
from avalint.rules import negative_attribute as rule
from tests.rules.rule_helpers import errors, with_attribute

MAGNITUDES = ("ambiance", "roughness", "roughness_scale", "reflectivity", "refraction", "spec_size", "spec_intensity")
COLORS = tuple(name for name in L.ATTRIBUTE_NAMES if name not in MAGNITUDES)


def found(data):
    return [(d.code, d.pointer) for d in check_bytes(data, Settings(frozenset({"AVA403"})))]


def test_clean_grid_has_no_finding():
    assert found(dumps(samples.grid(4, 3))) == []


@pytest.mark.parametrize("name", MAGNITUDES)
@pytest.mark.parametrize("value", [-0.25, -1e30, -np.finfo(np.float32).smallest_subnormal])
def test_every_magnitude_is_checked(name, value):
    data = dumps(with_attribute(samples.grid(3, 3), 7, name, value))
    assert found(data) == [("AVA403", f"/patches/7/attributes/{name}")]


@pytest.mark.parametrize("value", [0.0, -0.0, 1e30])
def test_zero_and_positive_values_pass(value):
    model = samples.grid(2, 2)
    model.patches.attributes[:, [L.ATTRIBUTE_INDEX[n] for n in MAGNITUDES]] = value
    assert found(dumps(model)) == []


@pytest.mark.parametrize("name", COLORS)
def test_colors_are_not_magnitudes(name):
    # A negative color component is AVA402's.
    assert found(dumps(with_attribute(samples.grid(2, 2), 1, name, -0.5))) == []


def test_negative_infinity_is_left_to_ava401():
    assert found(dumps(with_attribute(samples.grid(2, 2), 0, "roughness", -np.inf))) == []


def test_fix_sets_zero_and_keeps_the_rest():
    model = with_attribute(samples.grid(3, 3), 7, "roughness", -0.25)
    with_attribute(model, 7, "spec_size", -3.0)
    with_attribute(model, 1, "refraction", np.nan)  # another rule's error, kept as it is
    data = dumps(model)
    before = loads(data)
    ctx = Context(before)
    problems = list(each_problem(rule.check(ctx)))
    after = dumps(rule.fix(before, problems, ctx))
    assert dumps(before) == data
    assert found(after) == []
    assert errors(after) <= errors(data)
    expected = before.patches.attributes.copy()
    expected[7, [L.ATTRIBUTE_INDEX["roughness"], L.ATTRIBUTE_INDEX["spec_size"]]] = 0.0
    assert loads(after).patches.attributes.tobytes() == expected.tobytes()  # +0.0, not -0.0


@settings(max_examples=60)
@given(arrays(np.float32, st.tuples(st.integers(0, 5), st.just(16)), elements=st.floats(-2, 2, width=32)))
def test_reports_exactly_the_negative_magnitudes(attributes):
    model = Model(patches=Patches(np.zeros((len(attributes), 4), np.int32), attributes=attributes))
    ctx = Context(model)
    got = {p.pointer for p in each_problem(rule.check(ctx))}
    expected = {
        f"/patches/{p}/attributes/{name}"
        for p in range(len(attributes)) for name in MAGNITUDES
        if attributes[p, L.ATTRIBUTE_INDEX[name]] < 0
    }
    assert got == expected
    repaired = rule.fix(model, list(each_problem(rule.check(ctx))), ctx)
    assert list(each_problem(rule.check(Context(repaired)))) == []
