"""AVA302 rle-noop: the -128 no-op control byte is used (R11)."""

import numpy as np
import pytest

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.core.diagnostics import Applicability
from avalint.format import samples
from avalint.format.codec import rle
from avalint.format.model import Model, Texture
from avalint.rules import rle_noop

BASE = samples.grid(2, 1)
CHUNK0 = 9 + 4 + 12 * len(BASE.vertices) + 4 + 232 + 4  # R1/R8: where patch 0's RLE data starts
PIXELS = np.array([[[0x10, 0x30, 0x50, 0x70], [0x20, 0x40, 0x60, 0x80]]], np.uint8)  # 2 x 1
CANONICAL = b"\x01\x10\x20\x01\x30\x40\x01\x50\x60\x01\x70\x80"  # its four channel rows


def textured(chunk, width=2, height=1, index=0):
    patches = BASE.patches.copy()
    patches.textures[index] = Texture(width, height, chunk)
    return dumps(Model(vertices=BASE.vertices, patches=patches))


def found(data, codes=("AVA302",)):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset(codes)))]


def test_the_canonical_chunk_is_what_this_test_thinks():
    assert rle.encode_rows(rle.pixels_to_planes(PIXELS)) == CANONICAL


@pytest.mark.parametrize(
    "chunk, first, count",
    [
        (b"\x80" + CANONICAL, 0, 1),  # before the first packet
        (CANONICAL[:3] + b"\x80\x80" + CANONICAL[3:], 3, 2),  # two at a row start
        (b"\x00\x10\x80\x00\x20" + CANONICAL[3:], 2, 1),  # between two packets of one row
    ],
)
def test_a_noop_fires_once_per_texture_at_the_first(chunk, first, count):
    data = textured(chunk)
    assert found(data) == [("AVA302", "/patches/0/texture", CHUNK0 + first, 1)]
    (problem,) = rle_noop.check(Context(loads(data)))
    assert problem.data["count"] == count
    assert np.array_equal(loads(data).patches.textures[0].pixels, PIXELS)  # R11: skipped


def test_one_finding_per_texture_with_noops():
    patches = BASE.patches.copy()
    patches.textures[0] = Texture(2, 1, b"\x80" + CANONICAL)
    patches.textures[1] = Texture(2, 1, CANONICAL[:6] + b"\x80" + CANONICAL[6:])
    data = dumps(Model(vertices=BASE.vertices, patches=patches))
    chunk1 = CHUNK0 + len(CANONICAL) + 1 + 232 + 4
    assert found(data) == [
        ("AVA302", "/patches/0/texture", CHUNK0, 1),
        ("AVA302", "/patches/1/texture", chunk1 + 6, 1),
    ]


def test_0x80_as_data_or_as_a_run_is_not_a_noop():
    as_data = b"\x01\x80\x80" * 4  # a literal of two 0x80 bytes in every row
    assert found(textured(as_data)) == []
    assert found(textured(b"\xff\x80" * 4)) == []  # a run of 0x80
    assert found(textured(b"\x81\x01" * 4, 128)) == []  # -127: a run of 128, the neighbour of -128


def test_a_noop_in_the_slack_is_slack_not_a_noop():
    data = textured(CANONICAL + b"\x80")
    assert found(data, ("AVA302", "AVA304")) == [("AVA304", "/patches/0/texture", CHUNK0 + len(CANONICAL), 1)]


def test_the_fix_repacks_without_changing_a_pixel():
    data = textured(CANONICAL[:3] + b"\x80" + CANONICAL[3:] + b"")
    diagnostics = check_bytes(data, Settings(frozenset({"AVA302"})))
    assert diagnostics[0].fix is not None and diagnostics[0].fix.applicability is Applicability.SAFE
    model = loads(data)
    ctx = Context(model)
    result = rle_noop.fix(model, [p for p in rle_noop.check(ctx) if p.fixable], ctx)
    assert dumps(model) == data
    again = loads(dumps(result))
    assert again.patches.textures[0].chunk == CANONICAL
    assert np.array_equal(again.patches.textures[0].pixels, PIXELS)
    assert found(dumps(again), ("AVA301", "AVA302", "AVA303", "AVA304", "AVA307")) == []
