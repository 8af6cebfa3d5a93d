"""AVA402 color-out-of-range."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context, Options, each_problem
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Model, Patches
from avalint.rules import color_out_of_range as rule
from tests.rules.rule_helpers import errors, with_attribute

COLORS = ("color_b", "color_g", "color_r", "transp_b", "transp_g", "transp_r", "spec_b", "spec_g", "spec_r")
OTHERS = tuple(name for name in L.ATTRIBUTE_NAMES if name not in COLORS)


def found(data, options=None):
    selected = Settings(frozenset({"AVA402"}), options=options or Options())
    return [(d.code, d.pointer) for d in check_bytes(data, selected)]


def test_clean_grid_has_no_finding():
    # The default material has spec_size 10 and refraction 1: not colors, not compared.
    assert found(dumps(samples.grid(4, 3))) == []


@pytest.mark.parametrize("name", COLORS)
@pytest.mark.parametrize("value", [1.5, 255.0, -0.25, np.nextafter(np.float32(1), np.float32(2))])
def test_every_color_component_is_checked(name, value):
    data = dumps(with_attribute(samples.grid(3, 3), 7, name, value))
    assert found(data) == [("AVA402", f"/patches/7/attributes/{name}")]


@pytest.mark.parametrize("value", [0.0, -0.0, 1.0, 0.5, np.nextafter(np.float32(1), np.float32(0))])
def test_bounds_are_inclusive(value):
    model = samples.grid(2, 2)
    model.patches.attributes[:, [L.ATTRIBUTE_INDEX[n] for n in COLORS]] = value
    assert found(dumps(model)) == []


@pytest.mark.parametrize("name", OTHERS)
def test_other_attributes_are_not_colors(name):
    assert found(dumps(with_attribute(samples.grid(2, 2), 1, name, 40.0))) == []


def test_nan_and_inf_are_left_to_ava401():
    model = with_attribute(samples.grid(2, 2), 0, "color_r", np.nan)
    with_attribute(model, 1, "spec_b", np.inf)
    with_attribute(model, 2, "transp_g", -np.inf)
    assert found(dumps(model)) == []


def test_color_range_option():
    model = with_attribute(samples.grid(3, 3), 2, "color_r", 255.0)
    with_attribute(model, 5, "color_g", 256.0)
    with_attribute(model, 6, "color_b", 0.0)
    wide = Options(color_range=(0.0, 255.0))
    assert found(dumps(model), wide) == [("AVA402", "/patches/5/attributes/color_g")]
    shifted = Options(color_range=(0.25, 255.0))
    # The default transparency of 0 is now below the range too.
    assert sorted(found(dumps(model), shifted)) == sorted(
        [("AVA402", "/patches/5/attributes/color_g"), ("AVA402", "/patches/6/attributes/color_b")]
        + [("AVA402", f"/patches/{p}/attributes/transp_{c}") for p in range(9) for c in "bgr"]
    )


def test_a_range_given_as_a_list_works():
    model = with_attribute(samples.grid(2, 2), 3, "spec_g", 2.0)
    assert found(dumps(model), Options(color_range=[0.0, 2.0])) == []


def test_offset_is_the_attribute_field():
    data = dumps(with_attribute(samples.grid(3, 3), 7, "spec_r", 3.0))
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA402"})))
    offset = int(loads(data).layout.patch_offsets[7]) + 160 + 4 * L.ATTRIBUTE_INDEX["spec_r"]
    assert (diagnostic.offset, diagnostic.length) == (offset, 4)
    assert diagnostic.fix is not None and diagnostic.fix.applicability.value == "unsafe"


def fixed(data, options=None):
    model = loads(data)
    ctx = Context(model, options or Options())
    problems = [p for p in each_problem(rule.check(ctx)) if p.fixable]
    assert problems
    result = dumps(rule.fix(model, problems, ctx))
    assert dumps(model) == data  # the input model is left untouched
    return result


def test_fix_clamps_into_the_range_and_keeps_the_rest():
    model = with_attribute(samples.grid(3, 3), 7, "color_r", 255.0)
    with_attribute(model, 2, "transp_b", -0.5)
    with_attribute(model, 4, "roughness", np.nan)  # another rule's error, kept as it is
    data = dumps(samples.with_textures(model, {1: samples.gradient(5, 3)}))
    after = fixed(data)
    assert found(after) == []
    assert errors(after) <= errors(data)
    before, repaired = loads(data), loads(after)
    expected = before.patches.attributes.copy()
    expected[7, L.ATTRIBUTE_INDEX["color_r"]] = 1.0
    expected[2, L.ATTRIBUTE_INDEX["transp_b"]] = 0.0
    assert repaired.patches.attributes.tobytes() == expected.tobytes()
    assert np.array_equal(repaired.patches.textures[1].pixels, samples.gradient(5, 3))
    assert repaired.patches.corners.tobytes() == before.patches.corners.tobytes()


def test_fix_uses_the_configured_range():
    data = dumps(with_attribute(samples.grid(2, 2), 0, "spec_g", 300.0))
    options = Options(color_range=(0.1, 255.0))
    after = fixed(data, options)
    assert found(after, options) == []
    attributes = loads(after).patches.attributes
    assert attributes[0, L.ATTRIBUTE_INDEX["spec_g"]] == np.float32(255.0)
    # 0.1 is not an f32; the clamped value equals the f32 bound, which is then in range.
    assert attributes[0, L.ATTRIBUTE_INDEX["color_b"]] == np.float32(0.5)
    assert attributes[0, L.ATTRIBUTE_INDEX["transp_b"]] == np.float32(0.1)


@settings(max_examples=60)
@given(
    arrays(np.float32, st.tuples(st.integers(0, 5), st.just(16)), elements=st.floats(-3, 3, width=32)),
    st.sampled_from([(0.0, 1.0), (-1.0, 2.0), (0.1, 0.9)]),
)
def test_reports_exactly_the_cells_outside(attributes, color_range):
    model = Model(patches=Patches(np.zeros((len(attributes), 4), np.int32), attributes=attributes))
    ctx = Context(model, Options(color_range=color_range))
    low, high = np.float32(color_range[0]), np.float32(color_range[1])
    got = {p.pointer for p in each_problem(rule.check(ctx))}
    expected = {
        f"/patches/{p}/attributes/{name}"
        for p in range(len(attributes)) for name in COLORS
        if not low <= attributes[p, L.ATTRIBUTE_INDEX[name]] <= high
    }
    assert got == expected
    repaired = rule.fix(model, list(each_problem(rule.check(ctx))), ctx)
    assert list(each_problem(rule.check(Context(repaired, ctx.options)))) == []
