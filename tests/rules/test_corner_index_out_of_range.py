"""AVA201 corner-index-out-of-range (R5)."""

import numpy as np
import pytest

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.format.model import Model
from avalint.rules import corner_index_out_of_range as rule
from tests.rules.rule_helpers import fixed_by


def found(model, codes=("AVA201",)):
    return [(d.code, d.pointer) for d in check_bytes(dumps(model), Settings(frozenset(codes)))]


def with_corner(model, patch, corner, vertex):
    model.patches.corners[patch, corner] = vertex
    return model


def test_clean_grid_has_no_finding():
    assert found(samples.grid(3, 3)) == []


@pytest.mark.parametrize("vertex", [16, 17, 913, 2**31 - 1, -1, -(2**31)])
def test_an_index_outside_the_vertex_list_fires(vertex):
    assert found(with_corner(samples.grid(3, 3), 7, 2, vertex)) == [("AVA201", "/patches/7/corners/2")]


def test_the_last_vertex_is_a_valid_corner():
    assert found(with_corner(samples.grid(3, 3), 7, 2, 15)) == []


def test_the_pointer_locates_the_corner_field():
    model = with_corner(samples.grid(3, 3), 7, 2, 913)
    (diagnostic,) = check_bytes(dumps(model), Settings(frozenset({"AVA201"})))
    patches_start = L.HEADER_SIZE + 4 + 16 * L.VERTEX_SIZE + 4
    assert (diagnostic.offset, diagnostic.length) == (patches_start + 7 * L.PATCH_SIZE + 8, 4)
    assert "913" in diagnostic.message and "16" in diagnostic.message


def test_every_bad_corner_is_reported():
    model = with_corner(with_corner(samples.grid(3, 3), 4, 0, -5), 4, 3, 99)
    assert found(model) == [("AVA201", "/patches/4/corners/0"), ("AVA201", "/patches/4/corners/3")]


def test_a_file_without_vertices_has_no_valid_corner():
    model = Model(vertices=np.zeros((0, 3), np.float32), patches=samples.grid(1, 1).patches)
    assert found(model) == [("AVA201", f"/patches/0/corners/{k}") for k in range(4)]


def test_fix_drops_the_patch_once_and_keeps_other_textures_attached():
    red, blue = np.full((2, 3, 4), 200, np.uint8), np.full((4, 1, 4), 7, np.uint8)
    model = samples.with_textures(samples.grid(3, 3), {2: red, 8: blue})
    model = with_corner(with_corner(model, 5, 0, 99), 5, 1, -1)
    after = fixed_by(rule, model, only_fixable=True)
    assert len(after.patches) == 8
    keep = [i for i in range(9) if i != 5]
    assert np.array_equal(after.patches.corners, samples.grid(3, 3).patches.corners[keep])
    assert sorted(after.patches.textures) == [2, 7]
    assert np.array_equal(after.patches[2].texture.pixels, red)
    assert np.array_equal(after.patches[7].texture.pixels, blue)
    assert found(after) == []


def test_fix_leaves_its_input_untouched():
    model = loads(dumps(with_corner(samples.grid(2, 2), 1, 1, 50)))
    before = model.patches.corners.copy()
    ctx = Context(model)
    rule.fix(model, list(rule.check(ctx)), ctx)
    assert np.array_equal(model.patches.corners, before) and len(model.patches) == 4
