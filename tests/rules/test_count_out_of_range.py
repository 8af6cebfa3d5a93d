"""AVA104 count-out-of-range: a count or size that is negative or needs more bytes than remain."""

import struct

import pytest

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.rules import count_out_of_range

MODEL = samples.with_textures(samples.grid(1, 1), {0: samples.gradient(4, 4)})
MODEL.bones = samples.bones_covering(len(MODEL.vertices), 1)
VALID = dumps(MODEL)
VERTEX_COUNT = 9
PATCH_COUNT = 9 + 4 + 12 * len(MODEL.vertices)
SIZE = PATCH_COUNT + 4 + 232
CHUNK = len(MODEL.patches.textures[0].chunk)
BONE0 = SIZE + 4 + CHUNK + 4
BONE_COUNT = BONE0 + 8 + len(b"bone_0\0") + 36


def patched(offset, value):
    data = bytearray(VALID)
    struct.pack_into("<i", data, offset, value)
    return bytes(data)


def found(data, codes=("AVA104",)):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset(codes)))]


def test_the_offsets_used_here_are_those_of_the_valid_file():
    assert struct.unpack_from("<i", VALID, VERTEX_COUNT)[0] == 4
    assert struct.unpack_from("<i", VALID, PATCH_COUNT)[0] == 1
    assert struct.unpack_from("<i", VALID, SIZE)[0] == CHUNK
    assert struct.unpack_from("<i", VALID, BONE_COUNT)[0] == 4


@pytest.mark.parametrize(
    "offset, value, pointer",
    [
        (VERTEX_COUNT, -1, "/vertices"),
        (VERTEX_COUNT, -(2**31), "/vertices"),
        (VERTEX_COUNT, 2**31 - 1, "/vertices"),
        (VERTEX_COUNT, 1000, "/vertices"),
        (PATCH_COUNT, -3, "/patches"),
        (PATCH_COUNT, 2, "/patches"),  # 2 × 232 bytes do not remain
        (SIZE, -1, "/patches/0/texture/size"),
        (SIZE, len(VALID), "/patches/0/texture/size"),
        (BONE_COUNT, -5, "/bones/0/vertices"),
        (BONE_COUNT, 10**6, "/bones/0/vertices"),
    ],
)
def test_a_count_out_of_range_fires_once_and_stops_decoding(offset, value, pointer):
    data = patched(offset, value)
    # Only the bad count: decoding stops there, so nothing after it is reported.
    everything = check_bytes(data, Settings(frozenset({"AVA103", "AVA104", "AVA105", "AVA106"})))
    assert [(d.code, d.pointer, d.offset, d.length) for d in everything] == [("AVA104", pointer, offset, 4)]
    model = loads(data)
    assert not model.complete
    (problem,) = count_out_of_range.check(Context(model))
    assert problem.data["value"] == value


def test_decoding_stops_at_a_count_that_cannot_fit():
    # Nothing is allocated from the count (SPEC §7), and nothing after it is read:
    # the bytes that follow a wrong count are not vertices or patches.
    model = loads(patched(VERTEX_COUNT, 2**31 - 1))
    assert len(model.vertices) == 0 and len(model.patches) == 0
    assert [a.code for a in model.decoder_anomalies] == ["AVA104"]


def test_counts_that_exactly_fit_do_not_fire():
    assert found(VALID) == []
    # A vertex count using up every byte that is left is in range; what is missing after it is AVA103.
    rest = len(VALID) - VERTEX_COUNT - 4
    data = patched(VERTEX_COUNT, rest // 12)[: VERTEX_COUNT + 4 + 12 * (rest // 12)]
    assert found(data, ("AVA103", "AVA104")) == [("AVA103", "/patches", len(data), None)]
    # A zero size is in range (the texture is then truncated, AVA303, which is another rule).
    assert found(patched(SIZE, 0)[: SIZE + 4] + VALID[SIZE + 4 + CHUNK:], ("AVA103", "AVA104")) == []


def test_no_fix_is_offered():
    assert count_out_of_range.RULE.fix_applicability is None
    (diagnostic,) = check_bytes(patched(VERTEX_COUNT, -1), Settings(frozenset({"AVA104"})))
    assert diagnostic.fix is None
