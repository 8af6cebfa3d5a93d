"""AVA301 rle-overrun: a packet runs past its channel row (R10, R11)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.core.diagnostics import Applicability
from avalint.format import samples
from avalint.format.codec import rle
from avalint.format.model import Model, Texture
from avalint.rules import rle_overrun

BASE = samples.grid(2, 1)
CHUNK0 = 9 + 4 + 12 * len(BASE.vertices) + 4 + 232 + 4  # R1/R8: where patch 0's RLE data starts
SECOND = samples.gradient(3, 3)  # patch 1 keeps a valid, canonical texture throughout
TEXTURE_CODES = frozenset({"AVA301", "AVA302", "AVA303", "AVA304", "AVA307"})


def textured(chunk, width, height):
    patches = BASE.patches.copy()
    patches.textures[0] = Texture(width, height, chunk)
    patches.textures[1] = Texture.from_pixels(SECOND)
    return dumps(Model(vertices=BASE.vertices, patches=patches))


def stream_packed(pixels):
    """The chunk a packer writes when it packs all channel rows as one stream (packets cross rows)."""
    return rle.encode_row(rle.pixels_to_planes(pixels).tobytes())


def diagnostics(data, codes=("AVA301",)):
    return check_bytes(data, Settings(frozenset(codes)))


def found(data, codes=("AVA301",)):
    return [(d.code, d.pointer, d.offset, d.length) for d in diagnostics(data, codes)]


def fixed(data):
    model = loads(data)
    ctx = Context(model)
    problems = [p for p in rle_overrun.check(ctx) if p.fixable]
    result = rle_overrun.fix(model, problems, ctx)
    assert dumps(model) == data  # the input is left untouched
    return loads(dumps(result))


# 2 x 2: eight channel rows of 2 bytes. Row 5 (green of pixel row 1) is a run of 3.
OVERRUN = b"".join([b"\x01ab"] * 5 + [b"\xfex"] + [b"\x01ab"] * 2)


def test_a_packet_past_its_row_fires_at_the_row_and_the_packet():
    assert found(textured(OVERRUN, 2, 2)) == [("AVA301", "/patches/0/texture/rows/1/green", CHUNK0 + 15, 2)]


def test_without_an_exact_stream_reading_there_is_no_fix():
    data = textured(OVERRUN, 2, 2)
    assert rle.decode_stream(OVERRUN, 2, 2) is None  # 17 bytes for 16
    (diagnostic,) = diagnostics(data)
    assert diagnostic.fix is None
    model = loads(data)
    ctx = Context(model)
    (problem,) = rle_overrun.check(ctx)
    assert not problem.fixable
    # Even when handed the unfixable problem, the fix leaves the texture as stored.
    result = rle_overrun.fix(model, [problem], ctx)
    assert dumps(result) == data


def test_a_literal_past_its_row_spans_the_whole_literal():
    chunk = b"\x02abc" + b"\x01ab" * 7  # red row of pixel row 0: a 3-byte literal in a 2-byte row
    assert found(textured(chunk, 2, 2)) == [("AVA301", "/patches/0/texture/rows/0/red", CHUNK0, 4)]


def test_one_finding_per_overrunning_row():
    chunk = b"".join([b"\xfdx", b"\x01ab", b"\x01ab", b"\xfcy"] * 2)  # red and alpha of both pixel rows
    pointers = [pointer for _, pointer, _, _ in found(textured(chunk, 2, 2))]
    assert pointers == [f"/patches/0/texture/rows/{y}/{c}" for y in (0, 1) for c in ("red", "alpha")]


def test_packets_that_end_on_the_row_end_do_not_fire():
    runs = b"\xffx" * 8  # a run of exactly the width in every row
    literals = b"\x01ab" * 8  # a literal of exactly the width
    split = b"\x00a\x00b" * 8  # two packets a row
    wide = b"\x81z\x81z\x01ab" * 4  # 130 = 128 + 2: a maximal run, another, then a literal
    for chunk, width in ((runs, 2), (literals, 2), (split, 2), (wide, 258)):
        assert found(textured(chunk, width, 2)) == []
    assert found(textured(rle.encode_rows(rle.pixels_to_planes(samples.mixed(40, 9))), 40, 9)) == []


def test_an_exact_stream_is_fixed_safely_and_keeps_every_pixel():
    pixels = np.zeros((3, 5, 4), np.uint8)
    pixels[...] = (200, 30, 30, 255)  # green and blue rows run together in the stream
    chunk = stream_packed(pixels)
    data = textured(chunk, 5, 3)
    found_here = diagnostics(data)
    assert found_here and all(d.fix is not None and d.fix.applicability is Applicability.SAFE for d in found_here)
    assert all(d.pointer.startswith("/patches/0/texture/rows/") for d in found_here)
    stream = rle.planes_to_pixels(rle.decode_stream(chunk, 5, 3), 5, 3)
    assert np.array_equal(stream, pixels)
    result = fixed(data)
    assert np.array_equal(result.patches.textures[0].pixels, stream)
    assert np.array_equal(result.patches.textures[1].pixels, SECOND)
    assert found(dumps(result), TEXTURE_CODES) == []


@settings(max_examples=60)
@given(
    arrays(np.uint8, st.tuples(st.integers(1, 4), st.integers(1, 9), st.just(4)), elements=st.sampled_from([0, 7, 255]))
)
def test_any_stream_packed_texture_is_repaired_exactly(pixels):
    height, width, _ = pixels.shape
    chunk = stream_packed(pixels)
    data = textured(chunk, width, height)
    found_here = diagnostics(data)
    if not found_here:
        return  # no packet crossed a row: nothing to repair
    assert all(d.fix is not None for d in found_here)  # the stream is exact by construction
    result = fixed(data)
    assert np.array_equal(result.patches.textures[0].pixels, pixels)
    assert found(dumps(result), TEXTURE_CODES) == []


def test_a_stream_one_byte_short_of_exact_is_not_fixable():
    pixels = np.full((2, 6, 4), 9, np.uint8)  # one run across all rows
    chunk = stream_packed(pixels)
    assert chunk == b"\xd1\x09"  # a run of 48
    short = b"\xd2\x09"  # a run of 47
    assert rle.decode_stream(short, 6, 2) is None
    assert diagnostics(textured(chunk, 6, 2))[0].fix is not None
    assert {d.fix for d in diagnostics(textured(short, 6, 2))} == {None}


def test_the_fix_leaves_a_texture_that_an_earlier_fix_repacked():
    """Handed a model whose texture was re-packed since the check (no stored chunk, so no scan), the fix
    has nothing left to do there, and does not fail on the missing scan."""
    pixels = samples.gradient(4, 4)
    data = textured(stream_packed(pixels), 4, 4)
    model = loads(data)
    ctx = Context(model)
    problems = [p for p in rle_overrun.check(ctx) if p.fixable]
    assert problems
    model.patches.textures[0] = model.patches.textures[0].repacked()
    assert model.patches.textures[0].scan is None
    result = rle_overrun.fix(model, problems, ctx)
    assert np.array_equal(result.patches.textures[0].pixels, pixels)
