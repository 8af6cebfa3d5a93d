"""The decoder, case by case: each anomaly's code, pointer and offset; deep bone trees; wide textures."""

from __future__ import annotations

import struct
import tracemalloc

import numpy as np
import pytest

import avalint
from avalint.format import samples
from avalint.format.codec import rle
from avalint.format.model import Bone, Model, Texture
from avalint.format.pointer import locate


def found(data: bytes, **options) -> list[tuple[str, str, int | None]]:
    return [(a.code, a.pointer, a.offset) for a in avalint.loads(data, **options).anomalies]


def put_i32(data: bytes, offset: int, value: int) -> bytes:
    out = bytearray(data)
    struct.pack_into("<i", out, offset, value)
    return bytes(out)


def cube() -> tuple[bytes, Model]:
    data = avalint.dumps(samples.cube())
    return data, avalint.loads(data)


def skeleton() -> tuple[bytes, Model]:
    model = samples.cube()
    model.bones = [
        Bone(b"root", None, vertices=[0, 1, 2, 3]),
        Bone(b"arm", 0, vertices=[4, 5]),
        Bone(b"leg", 0, vertices=[6, 7]),
    ]
    data = avalint.dumps(model)
    return data, avalint.loads(data)


def textured(chunk: bytes, width: int = 4, height: int = 1) -> tuple[bytes, Model]:
    """The cube whose patch 2 carries ``chunk`` as stored RLE data."""
    model = samples.cube()
    model.patches.textures[2] = Texture(width, height, chunk)
    data = avalint.dumps(model)
    return data, avalint.loads(data)


def chunk_start(model: Model, patch: int) -> int:
    assert model.layout is not None
    return model.layout.texture_size_offsets[patch] + 4


# -- clean files ---------------------------------------------------------------------------------


def test_a_clean_file_has_no_anomalies_and_a_complete_layout():
    data, model = skeleton()
    assert model.anomalies == [] and model.complete
    layout = model.layout
    assert (layout.vertex_count_offset, layout.vertices_offset) == (9, 13)
    assert layout.patch_count_offset == 13 + 8 * 12
    assert layout.patch_offsets.tolist() == [113 + 232 * i for i in range(6)]
    assert layout.reserved_offset == 113 + 6 * 232
    assert [b.offset for b in layout.bones] == [1509, 1509 + 8 + 5 + 40 + 16, 1509 + 69 + 8 + 4 + 40 + 8]
    assert layout.end_id_offset == len(data) - 4 and layout.trailing_offset is None
    assert [b.parent for b in model.bones] == [None, 0, 0]
    assert [b.stored_flags for b in model.bones] == [(1, 0), (0, 1), (0, 0)]


def test_patch_records_are_read_around_textures():
    model = samples.with_textures(samples.grid(3, 3), {0: samples.noise(3, 2), 4: samples.gradient(5, 1)})
    data = avalint.dumps(model)
    decoded = avalint.loads(data)
    assert decoded == model and decoded.anomalies == []
    offsets = decoded.layout.patch_offsets.tolist()
    first = decoded.layout.patch_count_offset + 4
    chunk0, chunk4 = (len(model.patches.textures[i].chunk) for i in (0, 4))
    assert offsets[:2] == [first, first + 232 + 4 + chunk0]
    assert offsets[5] == first + 5 * 232 + 8 + chunk0 + chunk4
    assert decoded.layout.texture_size_offsets == {0: first + 232, 4: offsets[4] + 232}


# -- header and structure (AVA101–AVA106) ---------------------------------------------------------


def test_bad_magic_is_recorded_and_decoding_goes_on():
    data, _ = cube()
    model = avalint.loads(b"X" + data[1:])
    assert found(b"X" + data[1:]) == [("AVA101", "/header/magic", 0)]
    assert len(model.patches) == 6 and model.magic == b"X"


def test_unsupported_version_is_recorded_and_decoding_goes_on():
    data, _ = cube()
    assert found(put_i32(data, 5, 7)) == [("AVA102", "/header/version", 5)]
    assert avalint.loads(put_i32(data, 5, 7)).version == 7


@pytest.mark.parametrize(
    "cut,pointer,offset,missing",
    [
        (0, "/header/magic", 0, 1),
        (3, "/header/id", 1, 2),
        (7, "/header/version", 5, 2),
        (11, "/vertices", 9, 2),
        (13 + 96 + 1, "/patches", 109, 3),
        (113 + 6 * 232 + 3, "/reserved", 1505, 1),
        (1509 + 2, "/end_id", 1509, 2),
    ],
)
def test_a_cut_fixed_field_is_ava103_with_the_missing_bytes(cut, pointer, offset, missing):
    data, _ = cube()
    model = avalint.loads(data[:cut])
    (anomaly,) = model.anomalies
    assert (anomaly.code, anomaly.pointer, anomaly.offset) == ("AVA103", pointer, offset)
    assert anomaly.details["missing"] == missing
    assert not model.complete


def test_a_patch_cut_after_a_texture_is_ava103_naming_the_field():
    model = samples.with_textures(samples.cube(), {0: samples.noise(16, 4)})
    data = avalint.dumps(model)
    decoded = avalint.loads(data)
    p5 = int(decoded.layout.patch_offsets[5])
    for inside, field, start in [
        (0, "corners/0", 0), (6, "corners/1", 4), (20, "controls/p2", 16), (159, "controls/p15", 148),
        (170, "attributes/color_r", 168), (190, "attributes/transp_b", 188), (225, "texture/width", 224),
        (231, "texture/height", 228),
    ]:
        cut = avalint.loads(data[: p5 + inside])
        assert [(a.code, a.pointer, a.offset) for a in cut.anomalies] == [
            ("AVA103", f"/patches/5/{field}", p5 + start)
        ], inside
        assert len(cut.patches) == 5  # the patches before the cut are kept


def test_a_cut_texture_size_field_is_ava103():
    model = samples.grid(1, 1)
    model.patches.textures[0] = Texture(4, 1, b"\xfd\x07" * 4)
    data = avalint.dumps(model)
    size = avalint.loads(data).layout.texture_size_offsets[0]
    assert found(data[: size + 1]) == [("AVA103", "/patches/0/texture/size", size)]


@pytest.mark.parametrize("inside,field,start", [
    # Bone 1 is "arm": its name and NUL take 4 bytes, so its transform starts 12 bytes in.
    (2, "progeny", 0), (5, "sibling", 4), (8 + 2, "name", 8), (12 + 1, "translate/x", 12),
    (12 + 14, "rotate/x", 12 + 12), (12 + 33, "roll/z", 12 + 32), (12 + 37, "vertices", 12 + 36),
])
def test_a_cut_bone_is_ava103_naming_the_field(inside, field, start):
    data, model = skeleton()
    bone = model.layout.bones[1]
    assert found(data[: bone.offset + inside]) == [("AVA103", f"/bones/1/{field}", bone.offset + start)]


@pytest.mark.parametrize("value", [-1, -(2**31)])
def test_a_negative_vertex_count_is_ava104(value):
    data, _ = cube()
    assert found(put_i32(data, 9, value)) == [("AVA104", "/vertices", 9)]


def test_a_vertex_count_beyond_the_file_is_ava104_and_allocates_nothing_from_it():
    data, _ = cube()
    hostile = put_i32(data, 9, 2**31 - 1)
    tracemalloc.start()
    try:
        model = avalint.loads(hostile)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 64 * len(hostile) + (1 << 20)
    (anomaly,) = model.decoder_anomalies
    assert (anomaly.code, anomaly.pointer, anomaly.offset) == ("AVA104", "/vertices", 9)
    assert anomaly.details["missing"] == 12 * (2**31 - 1) - (len(data) - 13)
    assert len(model.vertices) == 0  # decoding stops at the count: nothing is read from a bad one


# 7 records need 7 x 232 bytes; 6 records, the reserved field and the end id are there.
@pytest.mark.parametrize("value,missing", [(7, 232 - 8), (-1, None)])
def test_a_bad_patch_count_is_ava104(value, missing):
    data, _ = cube()
    model = avalint.loads(put_i32(data, 109, value))
    (anomaly,) = model.decoder_anomalies
    assert (anomaly.code, anomaly.pointer, anomaly.offset) == ("AVA104", "/patches", 109)
    assert anomaly.details.get("missing") == missing  # a negative count is not a cut: nothing is missing


@pytest.mark.parametrize("value", [-1, 10**6])
def test_a_bad_texture_size_is_ava104(value):
    data, model = textured(b"\xfd\x07" * 4)
    size = model.layout.texture_size_offsets[2]
    assert found(put_i32(data, size, value)) == [("AVA104", "/patches/2/texture/size", size)]


@pytest.mark.parametrize("value", [-5, 1000])
def test_a_bad_bone_vertex_count_is_ava104(value):
    data, model = skeleton()
    count = model.layout.bones[2].count_offset
    assert found(put_i32(data, count, value)) == [("AVA104", "/bones/2/vertices", count)]


def test_end_id_mismatch_is_ava105():
    data, _ = cube()
    assert found(data[:-4] + b"AVA2") == [("AVA105", "/end_id", len(data) - 4)]


def test_trailing_bytes_are_ava106_and_kept():
    data, _ = skeleton()
    model = avalint.loads(data + b"xyz")
    assert found(data + b"xyz") == [("AVA106", "/trailing", len(data))]
    assert model.trailing == b"xyz" and avalint.dumps(model) == data + b"xyz"
    assert locate(model, "/trailing") == (len(data), 3)


def test_bytes_after_an_empty_bone_tree_are_trailing_data():
    """R13a: the tree would stop, and the header id stands after the reserved field: no bones, a tail."""
    data, _ = cube()
    assert found(data + b"xyz") == [("AVA106", "/trailing", len(data))]


# -- textures (AVA301–AVA306) -------------------------------------------------------------------------


def test_an_overrun_is_ava301_at_its_packet():
    # 4 x 1: red is a run of 6 (2 past the row end), then green, blue, alpha canonical.
    chunk = b"\xfb\x01" + b"\xfd\x02" + b"\xfd\x03" + b"\xfd\x04"
    data, model = textured(chunk)
    assert found(data) == [("AVA301", "/patches/2/texture/rows/0/red", chunk_start(model, 2))]
    (anomaly,) = model.anomalies
    assert anomaly.details["excess"] == 2 and anomaly.details["stream_exact"] is False
    assert model.patches[2].texture.pixels.tolist() == [[[1, 2, 3, 4]] * 4]  # clipped at the row end


def test_a_stream_packed_overrun_is_decoded_as_one_stream():
    planes = np.array([[9, 9, 9, 9], [9, 9, 9, 9], [1, 2, 3, 4], [5, 5, 5, 5]], np.uint8)
    chunk = rle.encode_row(planes.reshape(-1).tobytes())  # one packet covers red and green
    data, model = textured(chunk)
    overruns = [a for a in model.anomalies if a.code == "AVA301"]
    assert overruns and all(a.details["stream_exact"] for a in overruns)
    assert (overruns[0].pointer, overruns[0].offset) == ("/patches/2/texture/rows/0/red", chunk_start(model, 2))
    assert np.array_equal(model.patches[2].texture.pixels, rle.planes_to_pixels(planes, 4, 1))


def test_a_noop_is_ava302_at_its_byte():
    chunk = b"\xfd\x01" + b"\x80" + b"\xfd\x02" + b"\xfd\x03" + b"\xfd\x04"
    data, model = textured(chunk)
    assert found(data) == [("AVA302", "/patches/2/texture", chunk_start(model, 2) + 2)]
    assert model.patches[2].texture.pixels.tolist() == [[[1, 2, 3, 4]] * 4]


def test_truncated_data_is_ava303_at_the_row_it_ends_in():
    chunk = b"\xfd\x01" + b"\xfd\x02" + b"\x03\x05\x06"  # blue's literal of 4 has only 2 bytes
    data, model = textured(chunk)
    assert found(data) == [("AVA303", "/patches/2/texture/rows/0/blue", chunk_start(model, 2) + 4)]
    (anomaly,) = model.anomalies
    assert anomaly.details["missing"] == 8  # blue and alpha
    assert model.patches[2].texture.pixels[0, :, 2:].tolist() == [[0, 0]] * 4


def test_slack_is_ava304_after_the_last_row():
    chunk = b"\xfd\x01" + b"\xfd\x02" + b"\xfd\x03" + b"\xfd\x04" + b"\x00\x00\x00"
    data, model = textured(chunk)
    assert found(data) == [("AVA304", "/patches/2/texture", chunk_start(model, 2) + 8)]
    assert model.anomalies[0].length == 3


@pytest.mark.parametrize("width,height", [(-4, 1), (4, -1), (0, 3), (3, 0), (-(2**31), 5)])
def test_malformed_dimensions_are_ava305_and_the_chunk_is_skipped(width, height):
    data, model = textured(b"\xfd\x07" * 4, width, height)
    width_offset = int(model.layout.patch_offsets[2]) + 224
    assert found(data) == [("AVA305", "/patches/2/texture/width", width_offset)]
    assert len(model.patches) == 6 and avalint.dumps(model) == data


def test_a_texture_over_max_texture_pixels_is_ava306_and_not_decoded():
    data, model = textured(b"\xfd\x07" * 4, 4097, 4097)
    width_offset = int(model.layout.patch_offsets[2]) + 224
    assert found(data) == [("AVA306", "/patches/2/texture/width", width_offset)]
    assert model.patches[2].texture.scan is None
    # The limit is the caller's: a 4 x 1 texture is over a limit of 3 pixels.
    small, _ = textured(b"\xfd\x07" * 4)
    assert found(small, max_texture_pixels=3) == [("AVA306", "/patches/2/texture/width", width_offset)]


# -- bones (AVA501, R13) -------------------------------------------------------------------------------


@pytest.mark.parametrize("flag,shift,value", [("progeny", 0, 2), ("progeny", 0, -1), ("sibling", 4, 7)])
def test_a_flag_other_than_0_or_1_is_ava501_and_read_as_1(flag, shift, value):
    data, model = skeleton()
    bone = 0 if flag == "progeny" else 1  # the root has a child; the arm has a sibling
    offset = model.layout.bones[bone].offset + shift
    decoded = avalint.loads(put_i32(data, offset, value))
    assert [(a.code, a.pointer, a.offset) for a in decoded.anomalies] == [("AVA501", f"/bones/{bone}/{flag}", offset)]
    assert [b.parent for b in decoded.bones] == [None, 0, 0]
    assert avalint.dumps(decoded) == put_i32(data, offset, value)


def chain(depth: int) -> bytes:
    """A chain of ``depth`` bones, each the only child of the one before, laid out by hand."""
    record = struct.pack("<ii", 1, 0) + b"b\0" + bytes(36) + struct.pack("<i", 0)
    last = struct.pack("<ii", 0, 0) + b"b\0" + bytes(36) + struct.pack("<i", 0)
    return b"BAVA1" + struct.pack("<iii", 1, 0, 0) + bytes(4) + record * (depth - 1) + last + b"AVA1"


@pytest.mark.slow
def test_a_100000_deep_bone_chain_decodes():
    data = chain(100_000)
    model = avalint.loads(data)
    assert model.anomalies == []
    assert len(model.bones) == 100_000
    parents = [bone.parent for bone in model.bones]
    assert parents[0] is None and parents[1:] == list(range(99_999))
    assert model.layout.end_id_offset == len(data) - 4
    assert avalint.dumps(model) == data


def test_siblings_and_children_in_pre_order():
    """R13: a bone's children (and their descendants) come before its next sibling."""
    bones = [
        Bone(b"a", None), Bone(b"a1", 0), Bone(b"a1x", 1), Bone(b"a2", 0), Bone(b"b", None), Bone(b"b1", 4),
    ]
    data = avalint.dumps(Model(bones=bones))
    model = avalint.loads(data)
    assert [(b.name, b.parent) for b in model.bones] == [(b.name, b.parent) for b in bones]
    assert [b.stored_flags for b in model.bones] == [(1, 1), (1, 1), (0, 0), (0, 0), (1, 0), (0, 0)]


# -- textures wider than a packet -------------------------------------------------------------------------


@pytest.mark.parametrize("width", [129, 256, 300, 1000])
def test_textures_wider_than_128_pixels(width):
    pixels = samples.mixed(width, 3, seed=width)
    pixels[0, :, 3] = 255  # a row-long run: 128 + 128 + ... never crossing the row
    model = samples.with_textures(samples.grid(1, 1), {0: pixels})
    data = avalint.dumps(model)
    decoded = avalint.loads(data)
    texture = decoded.patches[0].texture
    assert decoded.anomalies == []
    assert (texture.width, texture.height) == (width, 3)
    assert np.array_equal(texture.pixels, pixels)
    assert texture.chunk == rle.encode_rows(rle.pixels_to_planes(pixels))
    # Each channel row has its own packets: the alpha row of pixel row 0 is whole runs of 255.
    start, length = locate(decoded, "/patches/0/texture/rows/0/alpha")
    runs = data[start:start + length]
    assert runs[0::2] == bytes([0x81] * (width // 128)) + (bytes([257 - width % 128]) if width % 128 > 1 else
                                                           b"\x00" if width % 128 else b"")
    assert avalint.dumps(decoded) == data


def test_a_wide_row_overrun_by_one_byte():
    # 129 x 1: red is a run of 128 then a run of 2 (1 past the end); the rest canonical.
    red = b"\x81\x05" + b"\xff\x05"
    rest = b"".join(rle.encode_row(bytes([v]) * 129) for v in (6, 7, 8))
    data, model = textured(red + rest, 129, 1)
    assert found(data) == [("AVA301", "/patches/2/texture/rows/0/red", chunk_start(model, 2) + 2)]
    assert model.anomalies[0].details["excess"] == 1
