"""AVA303 rle-truncated: the data ends before every channel row is complete (R10)."""

import numpy as np
import pytest

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.core.diagnostics import Applicability
from avalint.format import samples
from avalint.format.codec import rle
from avalint.format.model import Model, Texture
from avalint.rules import rle_truncated

BASE = samples.grid(2, 1)
CHUNK0 = 9 + 4 + 12 * len(BASE.vertices) + 4 + 232 + 4  # R1/R8: where patch 0's RLE data starts
PIXELS = np.array([[[0x10, 0x30, 0x50, 0x70], [0x20, 0x40, 0x60, 0x80]]], np.uint8)  # 2 x 1
CANONICAL = b"\x01\x10\x20\x01\x30\x40\x01\x50\x60\x01\x70\x80"


def textured(chunk, width=2, height=1):
    patches = BASE.patches.copy()
    patches.textures[0] = Texture(width, height, chunk)
    return dumps(Model(vertices=BASE.vertices, patches=patches))


def found(data, codes=("AVA303",)):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset(codes)))]


def missing(data):
    (problem,) = rle_truncated.check(Context(loads(data)))
    return problem.data["missing"]


@pytest.mark.parametrize(
    "cut, pointer, start, length, lost",
    [
        (9, "/patches/0/texture/rows/0/alpha", 9, None, 2),  # ends at a row start
        (10, "/patches/0/texture/rows/0/alpha", 9, 1, 2),  # inside the literal's control byte only
        (11, "/patches/0/texture/rows/0/alpha", 9, 2, 2),  # one literal byte of two
        (0, "/patches/0/texture/rows/0/red", 0, None, 8),  # no data at all
        (5, "/patches/0/texture/rows/0/green", 3, 2, 6),
    ],
)
def test_data_ending_early_fires_at_the_row_it_ends_in(cut, pointer, start, length, lost):
    data = textured(CANONICAL[:cut])
    assert found(data) == [("AVA303", pointer, CHUNK0 + start, length)]
    assert missing(data) == lost


def test_a_run_without_its_value_byte_is_truncated():
    chunk = b"\xffa" * 4 + b"\xffb" * 3 + b"\xff"  # 2 x 2: the last run has no value byte
    data = textured(chunk, 2, 2)
    assert found(data) == [("AVA303", "/patches/0/texture/rows/1/alpha", CHUNK0 + 14, 1)]
    assert missing(data) == 2


def test_a_complete_chunk_does_not_fire():
    assert found(textured(CANONICAL)) == []
    assert found(textured(CANONICAL + b"\x00")) == []  # slack is AVA304, not truncation


def test_the_fix_pads_the_missing_pixels_with_zero():
    data = textured(CANONICAL[:7], 2, 1)  # red, green, then half of blue
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA303"})))
    assert diagnostic.fix is not None and diagnostic.fix.applicability is Applicability.UNSAFE
    model = loads(data)
    ctx = Context(model)
    result = rle_truncated.fix(model, [p for p in rle_truncated.check(ctx) if p.fixable], ctx)
    assert dumps(model) == data
    again = loads(dumps(result))
    expected = PIXELS.copy()
    expected[..., 2:] = 0  # blue and alpha were never read: the literal was cut inside
    assert np.array_equal(again.patches.textures[0].pixels, expected)
    assert again.patches.textures[0].chunk == rle.encode_rows(rle.pixels_to_planes(expected))
    assert found(dumps(again), ("AVA301", "AVA302", "AVA303", "AVA304", "AVA307")) == []


def test_rows_cut_short_by_overruns_of_an_exact_stream_are_repaired_from_the_stream():
    pixels = np.full((2, 6, 4), 9, np.uint8)
    pixels[1] = 200
    chunk = rle.encode_row(rle.pixels_to_planes(pixels).tobytes())  # one stream: packets cross rows
    data = textured(chunk, 6, 2)
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA303"})))
    assert diagnostic.code == "AVA303" and diagnostic.fix is not None
    model = loads(data)
    ctx = Context(model)
    assert model.patches.textures[0].scan.stream_exact
    # The texture's pixels are the stream reading, so even this fix keeps every pixel.
    result = rle_truncated.fix(model, [p for p in rle_truncated.check(ctx) if p.fixable], ctx)
    assert np.array_equal(loads(dumps(result)).patches.textures[0].pixels, pixels)


def test_a_chunk_that_could_never_fill_its_texture_has_no_fix_and_no_pixels():
    """R12: 2 bytes can yield at most 128; a 4096 x 4096 claim is never decoded or padded."""
    import tracemalloc

    import pytest

    import avalint
    from avalint.analysis.engine import check_bytes
    from avalint.format import samples
    from avalint.format.model import Texture, TextureError

    model = samples.grid(1, 1)
    model.patches.textures[0] = Texture(4096, 4096, b"\x81\x00")
    data = avalint.dumps(model)
    tracemalloc.start()
    try:
        findings = check_bytes(data)
        result = avalint.fix(data, unsafe=True)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert [(d.code, d.pointer, d.fix) for d in findings] == [("AVA303", "/patches/0/texture/rows/0/red", None)]
    assert result.data == data and [d.code for d in result.remaining] == ["AVA303"]
    assert peak < 16 * 2**20  # the 64 MiB of pixels were never allocated
    with pytest.raises(TextureError, match="R12"):
        _ = avalint.loads(data).patches.textures[0].pixels
