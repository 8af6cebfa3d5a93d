"""Round trips: ``loads(dumps(m)) == m`` for generated models, ``dumps(loads(b)) == b`` for generated files.

Floats are drawn as raw bit patterns (NaN payloads, signed zeros, subnormals);
files are written by an independent writer below, with non-canonical but valid
PackBits packing, stored bone flags other than 0/1 and bytes after the end id.
"""

from __future__ import annotations

import struct
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import avalint
from avalint.format import samples
from avalint.format.codec import rle
from avalint.format.encode import bone_flags
from avalint.format.model import Bone, Model, Patches, Texture

ROUND_TRIP = settings(max_examples=100, deadline=None)
INT32 = st.integers(-(2**31), 2**31 - 1)
NONZERO_INT32 = INT32.filter(lambda v: v != 0)
FOUR_BYTES = st.binary(min_size=4, max_size=4)
NAMES = st.binary(max_size=8).map(lambda b: b.replace(b"\0", b"\x01"))


def f32(draw, shape) -> np.ndarray:
    """float32 of any bit pattern."""
    count = int(np.prod(shape))
    raw = draw(st.binary(min_size=4 * count, max_size=4 * count))
    return np.frombuffer(raw, "<f4").astype(np.float32).reshape(shape)


def pixel_arrays(max_width: int = 140, max_height: int = 3):
    """RGBA pixels from a small alphabet (so runs happen), sometimes wider than a packet."""
    shapes = st.tuples(st.integers(1, max_height), st.integers(1, max_width))
    return shapes.flatmap(
        lambda hw: hnp.arrays(np.uint8, (hw[0], hw[1], 4), elements=st.sampled_from([0, 7, 7, 200, 255]))
    )


@st.composite
def textures(draw) -> Texture:
    kind = draw(st.sampled_from(["pixels", "chunk", "malformed", "too large"]))
    if kind == "pixels":
        return Texture.from_pixels(draw(pixel_arrays()))
    chunk = draw(st.binary(max_size=48))
    if kind == "chunk":  # any bytes: overruns, no-ops, truncation and slack are kept verbatim
        return Texture(draw(st.integers(1, 6)), draw(st.integers(1, 3)), chunk)
    if kind == "malformed":  # AVA305: negative, or exactly one zero
        width, height = draw(
            st.sampled_from([(-1, 2), (3, -4), (0, 5), (6, 0), (-(2**31), -(2**31))])
        )
        return Texture(width, height, chunk)
    return Texture(5000, 5000, chunk)  # AVA306: over max-texture-pixels, never decoded


@st.composite
def bone_trees(draw, vertex_count: int) -> list[Bone]:
    """Bones in pre-order (R13): each parent is on the path from a root to the bone before."""
    count = draw(st.integers(0, 7))
    parents: list[int | None] = []
    path: list[int] = []
    for index in range(count):
        depth = draw(st.integers(0, len(path)))
        parent = None if depth == 0 else path[depth - 1]
        del path[depth:]
        path.append(index)
        parents.append(parent)
    bones = []
    for parent in parents:
        vertices = draw(st.lists(st.one_of(st.integers(0, max(vertex_count - 1, 0)), INT32), max_size=4))
        bones.append(
            Bone(draw(NAMES), parent, f32(draw, (3,)), f32(draw, (3,)), f32(draw, (3,)), np.array(vertices, np.int32))
        )
    # Stored flags as a decoded file would hold them: non-zero exactly where the tree says.
    for bone, wanted in zip(bones, bone_flags(bones), strict=False):
        if draw(st.booleans()):
            progeny, sibling = (draw(NONZERO_INT32) if w else 0 for w in wanted)
            bone.stored_flags = (progeny, sibling)
    return bones


@st.composite
def models(draw, with_textures: bool = True, with_bones: bool = True) -> Model:
    vertex_count = draw(st.integers(0, 6))
    patch_count = draw(st.integers(0, 4))
    corners = draw(hnp.arrays(np.int32, (patch_count, 4), elements=st.one_of(st.integers(0, 5), INT32)))
    patches = Patches(corners, f32(draw, (patch_count, 12, 3)), f32(draw, (patch_count, 16)))
    if with_textures and patch_count:
        for index in draw(st.sets(st.integers(0, patch_count - 1))):
            patches.textures[index] = draw(textures())
    bones = draw(bone_trees(vertex_count)) if with_bones else []
    return Model(
        vertices=f32(draw, (vertex_count, 3)),
        patches=patches,
        bones=bones,
        header_id=draw(FOUR_BYTES),
        version=draw(st.one_of(st.just(1), INT32)),
        magic=draw(st.one_of(st.just(b"B"), st.binary(min_size=1, max_size=1))),
        reserved=draw(FOUR_BYTES),
        end_id=draw(st.one_of(st.none(), FOUR_BYTES)),
        # R13: without bones, bytes after the end id would read as a bone tree.
        trailing=draw(st.binary(max_size=6)) if bones else b"",
    )


def decoded_fully(model: Model) -> bool:
    """Decoding went to the end (AVA101/AVA102 do not stop it; AVA103/AVA104 do)."""
    return not any(a.code in ("AVA103", "AVA104") for a in model.decoder_anomalies)


def assert_round_trip(model: Model) -> None:
    data = avalint.dumps(model)
    decoded = avalint.loads(data)
    assert decoded_fully(decoded), decoded.decoder_anomalies
    assert decoded == model
    assert avalint.dumps(decoded) == data


@ROUND_TRIP
@given(models(with_textures=False, with_bones=False))
@example(Model())
@example(samples.grid(3, 2))
def test_models_without_textures_or_bones(model):
    assert_round_trip(model)


@ROUND_TRIP
@given(models(with_bones=False))
@example(samples.with_textures(samples.cube(), {0: samples.mixed(300, 4), 3: samples.gradient(129, 2)}))
def test_models_with_textures(model):
    assert_round_trip(model)


@ROUND_TRIP
@given(models(with_textures=False))
@example(Model(vertices=samples.CUBE_VERTICES, bones=samples.bones_covering(8, 5, chain=True)))
def test_models_with_bones(model):
    assert_round_trip(model)


@ROUND_TRIP
@given(models())
def test_models_with_everything(model):
    assert_round_trip(model)


def test_the_equality_used_above_can_fail():
    """A round trip of a changed model is not equal to the original (the property is not vacuous)."""
    model = samples.with_textures(samples.cube(), {1: samples.noise(4, 2)})
    model.bones = samples.bones_covering(8, 3)
    decoded = avalint.loads(avalint.dumps(model))
    assert decoded == model
    changed = [
        Model(vertices=model.vertices + np.float32(1e-7), patches=model.patches, bones=model.bones),
        Model(vertices=model.vertices, patches=model.patches.take(np.arange(5)), bones=model.bones),
        Model(vertices=model.vertices, patches=samples.with_textures(model, {1: samples.noise(4, 2, seed=9)}).patches,
              bones=model.bones),
        Model(vertices=model.vertices, patches=model.patches, bones=model.bones[:2]),
        Model(vertices=model.vertices, patches=model.patches, bones=model.bones, trailing=b"x"),
        Model(vertices=model.vertices, patches=model.patches, bones=model.bones, end_id=b"AVA2"),
    ]
    for other in changed:
        assert decoded != other
    flagged = [replace(bone) for bone in model.bones]
    flagged[0].stored_flags = (5, 0)
    assert decoded != Model(vertices=model.vertices, patches=model.patches, bones=flagged)


# -- files written by an independent writer ----------------------------------------------------


@st.composite
def channel_row_packing(draw, row: bytes) -> bytes:
    """A valid PackBits packing of one channel row (R10, R11), not necessarily the shortest:
    runs split anywhere, equal bytes sometimes sent as literals, never crossing the row."""
    out = bytearray()
    position = 0
    while position < len(row):
        run = 1
        while position + run < len(row) and row[position + run] == row[position] and run < 128:
            run += 1
        if run >= 2 and draw(st.booleans()):
            count = draw(st.integers(2, run))
            out += bytes([257 - count, row[position]])
        else:
            count = draw(st.integers(1, min(128, len(row) - position)))
            out += bytes([count - 1]) + row[position:position + count]
        position += count
    return bytes(out)


@st.composite
def texture_chunks(draw) -> tuple[int, int, bytes]:
    kind = draw(st.sampled_from(["packed", "packed", "any bytes", "malformed"]))
    if kind == "packed":
        pixels = draw(pixel_arrays())
        planes = rle.pixels_to_planes(pixels)
        chunk = b"".join(draw(channel_row_packing(bytes(row))) for row in planes)
        return pixels.shape[1], pixels.shape[0], chunk
    if kind == "any bytes":
        return draw(st.integers(1, 5)), draw(st.integers(1, 3)), draw(st.binary(max_size=40))
    width, height = draw(st.sampled_from([(-3, 1), (0, 2), (2, 0), (-1, -1)]))
    return width, height, draw(st.binary(max_size=12))


@st.composite
def files(draw) -> bytes:
    """AVA v1 bytes laid out by hand from SPEC §1, for files that decode fully."""
    header_id = draw(FOUR_BYTES)
    out = [b"B", header_id, struct.pack("<i", draw(st.one_of(st.just(1), INT32)))]
    vertex_count = draw(st.integers(0, 5))
    out += [struct.pack("<i", vertex_count), draw(st.binary(min_size=12 * vertex_count, max_size=12 * vertex_count))]
    patch_count = draw(st.integers(0, 4))
    out.append(struct.pack("<i", patch_count))
    for _ in range(patch_count):
        out.append(draw(st.binary(min_size=224, max_size=224)))  # corners, controls, attributes
        if draw(st.booleans()):
            out.append(struct.pack("<ii", 0, 0))  # R8: no texture, no size field
        else:
            width, height, chunk = draw(texture_chunks())
            out += [struct.pack("<iii", width, height, len(chunk)), chunk]
    out.append(draw(FOUR_BYTES))  # reserved
    bones = draw(bone_trees(vertex_count))
    for bone, (child, sibling) in zip(bones, bone_flags(bones), strict=False):
        # R13: a set flag may be stored as any non-zero value (AVA501).
        flags = [draw(NONZERO_INT32) if wanted and draw(st.booleans()) else int(wanted) for wanted in (child, sibling)]
        out += [struct.pack("<ii", *flags), bone.name + b"\0", draw(st.binary(min_size=36, max_size=36))]
        out += [struct.pack("<i", len(bone.vertices)), bone.vertices.astype("<i4").tobytes()]
    out.append(draw(st.one_of(st.just(header_id), FOUR_BYTES)))
    if bones:
        out.append(draw(st.binary(max_size=6)))  # AVA106: kept verbatim
    return b"".join(out)


def stored_flag_file() -> bytes:
    model = samples.cube()
    model.bones = samples.bones_covering(8, 3)
    model.bones[0].stored_flags = (-7, 2)
    return avalint.dumps(model)


@ROUND_TRIP
@given(files())
@example(stored_flag_file())
def test_files_write_back_byte_for_byte(data):
    model = avalint.loads(data)
    assert decoded_fully(model), model.decoder_anomalies
    assert avalint.dumps(model) == data
    assert avalint.loads(avalint.dumps(model)) == model


@pytest.mark.slow
@ROUND_TRIP
@given(st.data())
def test_non_canonical_packing_is_kept_and_reads_as_the_same_pixels(data):
    pixels = data.draw(pixel_arrays(max_width=300))
    planes = rle.pixels_to_planes(pixels)
    chunk = b"".join(data.draw(channel_row_packing(bytes(row))) for row in planes)
    model = samples.grid(1, 1)
    model.patches.textures[0] = Texture(pixels.shape[1], pixels.shape[0], chunk)
    file = avalint.dumps(model)
    decoded = avalint.loads(file)
    texture = decoded.patches[0].texture
    assert texture.chunk == chunk
    assert texture.scan.ok
    assert np.array_equal(texture.pixels, pixels)
    assert avalint.dumps(decoded) == file
    # Replaced by its canonical packing (R14), it is no longer than what was stored.
    canonical = avalint.loads(avalint.dumps(Model(
        vertices=decoded.vertices, patches=Patches(
            decoded.patches.corners, decoded.patches.controls, decoded.patches.attributes, {0: texture.repacked()}
        ),
    )))
    assert np.array_equal(canonical.patches[0].texture.pixels, pixels)
    assert len(canonical.patches[0].texture.chunk) <= len(chunk)
    assert canonical.patches[0].texture.chunk == rle.encode_rows(planes)
