"""AVA304 rle-slack: bytes left in the chunk after the last channel row (R10)."""

import numpy as np
import pytest

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.core.diagnostics import Applicability
from avalint.format import samples
from avalint.format.model import Model, Texture
from avalint.rules import rle_slack

BASE = samples.grid(2, 1)
CHUNK0 = 9 + 4 + 12 * len(BASE.vertices) + 4 + 232 + 4  # R1/R8: where patch 0's RLE data starts
ONE_PIXEL = b"\x00\x10\x00\x20\x00\x30\x00\x40"  # 1 x 1: (0x10, 0x20, 0x30, 0x40)


def textured(chunk, width=1, height=1):
    patches = BASE.patches.copy()
    patches.textures[0] = Texture(width, height, chunk)
    patches.textures[1] = Texture(1, 1, ONE_PIXEL)
    return dumps(Model(vertices=BASE.vertices, patches=patches))


def found(data, codes=("AVA304",)):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset(codes)))]


@pytest.mark.parametrize("slack", [b"\xff\x00", b"\x00", b"\x80", ONE_PIXEL])
def test_bytes_after_the_last_row_fire(slack):
    data = textured(ONE_PIXEL + slack)
    assert found(data) == [("AVA304", "/patches/0/texture", CHUNK0 + len(ONE_PIXEL), len(slack))]
    (problem,) = rle_slack.check(Context(loads(data)))
    assert problem.data["slack"] == len(slack)


def test_a_chunk_used_up_exactly_does_not_fire():
    assert found(textured(ONE_PIXEL)) == []
    assert found(textured(ONE_PIXEL[:-1])) == []  # truncated, AVA303


def test_the_fix_drops_the_slack_and_keeps_the_pixels():
    data = textured(ONE_PIXEL + b"\x05abcdef")
    (diagnostic,) = check_bytes(data, Settings(frozenset({"AVA304"})))
    assert diagnostic.fix is not None and diagnostic.fix.applicability is Applicability.UNSAFE
    model = loads(data)
    ctx = Context(model)
    result = rle_slack.fix(model, [p for p in rle_slack.check(ctx) if p.fixable], ctx)
    assert dumps(model) == data
    again = loads(dumps(result))
    assert len(dumps(again)) == len(data) - 7
    assert np.array_equal(again.patches.textures[0].pixels, np.array([[[0x10, 0x20, 0x30, 0x40]]], np.uint8))
    assert again.patches.textures[1].chunk == ONE_PIXEL
    assert found(dumps(again), ("AVA301", "AVA302", "AVA303", "AVA304", "AVA307")) == []
