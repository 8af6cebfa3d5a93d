"""AVA307 rle-not-canonical: a valid packing longer than the canonical one (R14)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context, Options
from avalint.core.diagnostics import Applicability
from avalint.format import samples
from avalint.format.codec import rle
from avalint.format.model import Model, Texture
from avalint.rules import rle_not_canonical

BASE = samples.grid(2, 1)
CHUNK0 = 9 + 4 + 12 * len(BASE.vertices) + 4 + 232 + 4  # R1/R8: where patch 0's RLE data starts


def textured(chunk, width, height):
    patches = BASE.patches.copy()
    patches.textures[0] = Texture(width, height, chunk)
    patches.textures[1] = Texture.from_pixels(samples.mixed(9, 6))
    return dumps(Model(vertices=BASE.vertices, patches=patches))


def literals(pixels):
    """Every channel row as literals of at most 128 bytes: valid, rarely the shortest."""
    out = bytearray()
    for row in rle.pixels_to_planes(pixels):
        for start in range(0, len(row), 128):
            part = row[start:start + 128].tobytes()
            out += bytes([len(part) - 1]) + part
    return bytes(out)


def found(data, codes=("AVA307",)):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset(codes)))]


def test_a_longer_valid_packing_fires_with_both_sizes():
    chunk = b"\x03\x07\x07\x07\x07" + b"\xfd\x01" * 3  # a 4-byte literal of a run
    data = textured(chunk, 4, 1)
    assert found(data) == [("AVA307", "/patches/0/texture", CHUNK0, len(chunk))]
    (problem,) = rle_not_canonical.check(Context(loads(data)))
    assert (problem.data["size"], problem.data["canonical"]) == (11, 8)


def test_canonical_and_equally_short_packings_do_not_fire():
    assert found(dumps(samples.with_textures(BASE, {0: samples.mixed(30, 17)}))) == []
    # "a a b": the literal 02 61 61 62 is canonical (R14 tie-break), the run and literal ff 61 00 62
    # are just as short and so not reported.
    row = b"\xff\x61\x00\x62"
    assert rle.encode_row(b"aab") == b"\x02aab"
    assert found(textured(row * 4, 3, 1)) == []


def test_only_valid_decodable_stored_textures_are_looked_at():
    noop_and_long = b"\x80" + b"\x00\x07\x00\x07" * 4  # valid but for the no-op (AVA302)
    assert found(textured(noop_and_long, 2, 1), ("AVA302", "AVA307")) == [
        ("AVA302", "/patches/0/texture", CHUNK0, 1)
    ]
    assert found(textured(b"\x00\x07\x00\x07" * 4, 2, 1)) == [("AVA307", "/patches/0/texture", CHUNK0, 16)]
    assert found(textured(b"\x00\x07\x00\x07" * 4, 0, 2)) == []  # AVA305
    small = Settings(frozenset({"AVA307"}), options=Options(max_texture_pixels=1))
    assert check_bytes(textured(b"\x00\x07\x00\x07" * 4, 2, 1), small) == []  # AVA306: not decoded
    model = loads(textured(b"\x00\x07\x00\x07" * 4, 2, 1))
    model.patches.textures[0] = model.patches.textures[0].repacked()  # pixels, no stored chunk
    assert list(rle_not_canonical.check(Context(model))) == []


def test_the_fix_repacks_to_the_canonical_bytes_and_keeps_the_pixels():
    pixels = samples.mixed(20, 12)
    chunk = literals(pixels)
    data = textured(chunk, 20, 12)
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA307"})))
    assert diagnostic.fix is not None and diagnostic.fix.applicability is Applicability.SAFE
    model = loads(data)
    ctx = Context(model)
    result = rle_not_canonical.fix(model, [p for p in rle_not_canonical.check(ctx) if p.fixable], ctx)
    assert dumps(model) == data
    again = loads(dumps(result))
    assert again.patches.textures[0].chunk == rle.encode_rows(rle.pixels_to_planes(pixels))
    assert np.array_equal(again.patches.textures[0].pixels, pixels)
    assert again.patches.textures[1].chunk == model.patches.textures[1].chunk
    assert found(dumps(again), ("AVA301", "AVA302", "AVA303", "AVA304", "AVA307")) == []


@settings(max_examples=60)
@given(
    arrays(np.uint8, st.tuples(st.integers(1, 3), st.integers(1, 140), st.just(4)), elements=st.sampled_from([0, 1, 9]))
)
def test_an_all_literal_packing_fires_exactly_when_a_shorter_one_exists(pixels):
    height, width, _ = pixels.shape
    chunk = literals(pixels)
    canonical = rle.encode_rows(rle.pixels_to_planes(pixels))
    data = textured(chunk, width, height)
    assert found(data) == (
        [("AVA307", "/patches/0/texture", CHUNK0, len(chunk))] if len(chunk) > len(canonical) else []
    )
