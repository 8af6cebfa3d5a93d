"""AVA401 non-finite-attribute."""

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
from avalint.rules import non_finite_attribute as rule
from tests.rules.rule_helpers import with_attribute


def found(data, codes=("AVA401",)):
    return [(d.code, d.pointer) for d in check_bytes(data, Settings(frozenset(codes)))]


def test_clean_grid_has_no_finding():
    assert found(dumps(samples.grid(4, 3))) == []


@pytest.mark.parametrize("name", L.ATTRIBUTE_NAMES)
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_every_attribute_reports_nan_and_inf(name, value):
    data = dumps(with_attribute(samples.grid(3, 3), 7, name, value))
    assert found(data) == [("AVA401", f"/patches/7/attributes/{name}")]


def test_offset_is_the_attribute_field():
    data = dumps(with_attribute(samples.grid(3, 3), 7, "roughness", np.nan))
    layout = loads(data).layout
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA401"})))
    assert (diagnostic.offset, diagnostic.length) == (int(layout.patch_offsets[7]) + 160 + 4 * 4, 4)


def test_nan_payload_written_as_bytes_is_reported():
    data = bytearray(dumps(samples.grid(2, 2)))
    offset = int(loads(bytes(data)).layout.patch_offsets[3]) + 160 + 4 * L.ATTRIBUTE_INDEX["spec_size"]
    data[offset:offset + 4] = bytes.fromhex("0100807f")  # a signalling NaN, not numpy's default one
    assert found(bytes(data)) == [("AVA401", "/patches/3/attributes/spec_size")]


def test_huge_finite_values_are_not_reported():
    model = with_attribute(samples.grid(2, 2), 0, "refraction", np.finfo(np.float32).max)
    with_attribute(model, 1, "ambiance", -np.finfo(np.float32).max)
    with_attribute(model, 2, "roughness", np.finfo(np.float32).tiny / 2)  # subnormal
    assert found(dumps(model)) == []


def test_range_rules_leave_non_finite_values_to_this_rule():
    model = with_attribute(samples.grid(3, 3), 1, "color_r", np.inf)
    with_attribute(model, 2, "roughness", -np.inf)
    with_attribute(model, 3, "transp_g", np.nan)
    codes = ("AVA401", "AVA402", "AVA403")
    assert sorted(found(dumps(model), codes)) == [
        ("AVA401", "/patches/1/attributes/color_r"),
        ("AVA401", "/patches/2/attributes/roughness"),
        ("AVA401", "/patches/3/attributes/transp_g"),
    ]


def test_every_bad_value_of_a_patch_is_reported():
    model = with_attribute(samples.grid(3, 3), 4, "color_b", np.nan)
    with_attribute(model, 4, "spec_intensity", np.inf)
    assert sorted(found(dumps(model))) == [
        ("AVA401", "/patches/4/attributes/color_b"),
        ("AVA401", "/patches/4/attributes/spec_intensity"),
    ]


def test_no_patches():
    assert found(dumps(Model())) == []


@settings(max_examples=60)
@given(arrays(np.float32, st.tuples(st.integers(0, 6), st.just(16)), elements=st.floats(width=32)))
def test_reports_exactly_the_non_finite_cells(attributes):
    model = Model(patches=Patches(np.zeros((len(attributes), 4), np.int32), attributes=attributes))
    got = {p.pointer for p in each_problem(rule.check(Context(model)))}
    expected = {
        f"/patches/{p}/attributes/{L.ATTRIBUTE_NAMES[k]}"
        for p in range(len(attributes)) for k in range(16)
        if not np.isfinite(attributes[p, k])
    }
    assert got == expected
