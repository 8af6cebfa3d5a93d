"""AVA305 texture-dimensions: width or height negative, or exactly one of them zero (R8)."""

import struct

import numpy as np
import pytest

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.core.diagnostics import Applicability
from avalint.format import samples
from avalint.rules import texture_dimensions

MODEL = samples.with_textures(samples.grid(3, 1), {0: samples.gradient(3, 2), 2: samples.noise(2, 2)})
VALID = dumps(MODEL)
PATCH0 = 9 + 4 + 12 * len(MODEL.vertices) + 4
WIDTH0 = PATCH0 + 224  # R8: width, height, then the size


def with_dimensions(width, height):
    data = bytearray(VALID)
    struct.pack_into("<ii", data, WIDTH0, width, height)
    return bytes(data)


def found(data, codes=("AVA305",)):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset(codes)))]


@pytest.mark.parametrize("width, height", [(0, 2), (3, 0), (-3, 2), (3, -2), (-1, -1), (-(2**31), 5)])
def test_malformed_dimensions_fire(width, height):
    data = with_dimensions(width, height)
    assert found(data) == [("AVA305", "/patches/0/texture/width", WIDTH0, 8)]
    (problem,) = texture_dimensions.check(Context(loads(data)))
    assert (problem.data["width"], problem.data["height"]) == (width, height)


def test_the_chunk_is_skipped_by_its_size_and_decoding_goes_on():
    model = loads(with_dimensions(0, 2))
    assert model.complete and len(model.patches) == 3
    assert np.array_equal(model.patches.corners, MODEL.patches.corners)
    assert np.array_equal(model.patches.textures[2].pixels, MODEL.patches.textures[2].pixels)
    # A malformed texture is not decoded, so no RLE rule looks at it.
    codes = {"AVA301", "AVA302", "AVA303", "AVA304", "AVA306", "AVA307"}
    assert found(with_dimensions(-3, 2), codes) == []


def test_valid_dimensions_do_not_fire():
    assert found(VALID) == []
    assert found(dumps(samples.with_textures(samples.grid(1, 1), {0: samples.gradient(1, 1)}))) == []
    assert found(dumps(samples.grid(2, 2))) == []  # (0, 0): no texture at all


def test_the_fix_drops_the_texture_and_nothing_else():
    data = with_dimensions(0, 2)
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA305"})))
    assert diagnostic.fix is not None and diagnostic.fix.applicability is Applicability.UNSAFE
    model = loads(data)
    ctx = Context(model)
    result = texture_dimensions.fix(model, [p for p in texture_dimensions.check(ctx) if p.fixable], ctx)
    assert dumps(model) == data
    out = dumps(result)
    again = loads(out)
    chunk0 = len(MODEL.patches.textures[0].chunk)
    assert len(out) == len(data) - 4 - chunk0  # the size field and the data are gone (R8)
    assert struct.unpack_from("<ii", out, WIDTH0) == (0, 0)
    assert sorted(again.patches.textures) == [2]
    assert np.array_equal(again.patches.controls, MODEL.patches.controls)
    assert again.patches.textures[2].chunk == MODEL.patches.textures[2].chunk
    assert found(out) == [] and again.complete and not again.anomalies
